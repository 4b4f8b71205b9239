// Issue 10 through the schema: the list setting kind (SettingKind::numbers), the [analysis]
// settings (sweeps/analysis.h), `roasweep slice`, and analyses inside sweeps (journal,
// resume, shards, threads). Sources of the expected values: the settings rows themselves
// (ranges, counts, units), `roasweep roa` of the same parameters (the +x / -x rays of the
// (x, v_x) slice are ROA'), and the engine's own results (engine/region.h, which
// tests/test_region.cpp checks against analytic regions).
// Project headers first: glibc's <signal.h> (pulled in by gtest) defines the macro
// si_value, which would clash with a parameter name in models/model.h.
#include "engine/error.h"
#include "sweeps/settings.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace roasweep {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A list setting as the analysis rows declare them: two values in mm, each in [0, 10].
Setting list_setting() {
  Setting s;
  s.section = "analysis";
  s.name = "box";
  s.kind = SettingKind::numbers;
  s.unit = "mm, mm/s";
  s.si_per_unit = 1e-3;
  s.range = Range{0, 10};
  s.count = 2;
  return s;
}

TEST(ListSettings, CommaSeparatedTextIsConvertedToSiValueByValue) {
  const Setting s = list_setting();
  const SettingValue v = parse_setting_text(s, "1, 2.5", "--box");
  ASSERT_EQ(v.numbers.size(), 2u);
  EXPECT_EQ(v.numbers[0], 1e-3);
  EXPECT_EQ(v.numbers[1], 2.5 * 1e-3);
  // The same through the TOML path (an array of numbers already parsed).
  EXPECT_EQ(check_setting_numbers(s, {1, 2.5}, "f.toml:3: [analysis] box").numbers, v.numbers);
  // Its one key is the name: a list of mixed units has no unit-qualified key.
  EXPECT_EQ(s.qualified_key(), "box");
}

TEST(ListSettings, WrongCountRangeAndEmptyElementsAreOneLineErrors) {
  const Setting s = list_setting();
  EXPECT_EQ(error_of([&] { parse_setting_text(s, "1, 2, 3", "--box"); }),
            "--box: 3 numbers given; allowed exactly 2 (mm, mm/s)");
  EXPECT_EQ(error_of([&] { parse_setting_text(s, "1, 11", "--box"); }),
            "--box value 2 = 11 is out of range; allowed [0, 10]");
  EXPECT_EQ(error_of([&] { parse_setting_text(s, "1,,2", "--box"); }),
            "--box = '1,,2': value 2 is empty; give comma-separated numbers");
  EXPECT_EQ(error_of([&] { parse_setting_text(s, "1, x", "--box"); }),
            "--box value 2 = 'x' is not a finite number");
  EXPECT_EQ(error_of([&] { check_setting_numbers(s, {}, "f.toml:3: [analysis] box"); }),
            "f.toml:3: [analysis] box: 0 numbers given; allowed exactly 2 (mm, mm/s)");
}

}  // namespace
}  // namespace roasweep
