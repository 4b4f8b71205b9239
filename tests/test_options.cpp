// The options structs' constraints (engine/options.h): every member of every field table is
// refused just outside its declared range, with a message naming the struct, the member,
// the value and the range; the constraints between members; the entry points refuse invalid
// options before any simulation. Source of the expected values: the field tables themselves
// (a range is what its row says) and the seed-000 closed loop at its default parameters.
#include "engine/error.h"
#include "engine/integrator.h"
#include "engine/options.h"
#include "engine/roa_search.h"
#include "engine/tuning.h"
#include "sweeps/point.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_support.h"

namespace roasweep {
namespace {

using testing::error_of;
constexpr auto npos = std::string::npos;

// Values just outside each finite end of a range.
std::vector<double> outside(const Range& r) {
  std::vector<double> v;
  if (std::isfinite(r.min)) v.push_back(r.min_open ? r.min : r.min - std::max(1.0, std::abs(r.min)));
  if (std::isfinite(r.max)) v.push_back(r.max_open ? r.max : r.max + std::max(1.0, std::abs(r.max)));
  return v;
}

// Each member of S's table, set just outside its range (and to NaN for a real member), is
// the first violation of a default S, named "Owner::member = value ... allowed RANGE".
template <class S>
int expect_each_field_refused(const std::string& owner) {
  EXPECT_FALSE(S{}.IsValid()) << owner << ": " << S{}.IsValid()->text();
  int checked = 0;
  for (const OptionField<S>& f : S::fields()) {
    std::vector<double> bad = outside(f.range);
    if (!f.whole()) bad.push_back(std::nan(""));
    EXPECT_FALSE(bad.empty()) << owner << "::" << f.name << " has no bound";
    for (const double v : bad) {
      S s;
      f.set(s, v);
      const auto violation = s.IsValid();
      if (!violation) {
        ADD_FAILURE() << owner << "::" << f.name << " = " << v << " accepted";
        continue;
      }
      EXPECT_EQ(violation->field, f.name);
      EXPECT_EQ(violation->rule, OptionViolation::Rule::range);
      const std::string t = violation->text();
      EXPECT_EQ(t.find(owner + "::" + f.name + " = " + fmt_num(v) + " is out of range; allowed " + f.range.text(f.unit)),
                0u)
          << t;
      ++checked;
    }
  }
  return checked;
}

TEST(OptionsIsValid, RefusesEveryMemberOutsideItsRange) {
  EXPECT_EQ(expect_each_field_refused<IntegratorOptions>("IntegratorOptions"), 17);
  EXPECT_EQ(expect_each_field_refused<RoaOptions>("RoaOptions"), 21);
  EXPECT_EQ(expect_each_field_refused<SettlingOptions>("SettlingOptions"), 12);
  EXPECT_EQ(expect_each_field_refused<TuningOptions>("TuningOptions"), 15);
  EXPECT_EQ(expect_each_field_refused<SolveSettings>("SolveSettings"), 3);
}

TEST(OptionsIsValid, ConstraintsBetweenMembersNameBoth) {
  RoaOptions r;
  r.scan_step = 0.01;
  r.scan_max = 0.005;
  ASSERT_TRUE(r.IsValid());
  EXPECT_EQ(r.IsValid()->text(), "RoaOptions::scan_step = 0.01 must not exceed RoaOptions::scan_max = 0.005");
  r = RoaOptions{};
  r.scan_step = 1e-8;  // 0.05 m / 1e-8 m = 5e6 scan points per side
  ASSERT_TRUE(r.IsValid());
  EXPECT_EQ(r.IsValid()->text(),
            "RoaOptions::scan_max / RoaOptions::scan_step = 5000000 scan points per side; allowed at most 1000000 "
            "(raise RoaOptions::scan_step)");
  TuningOptions t;
  t.lo = 1e-3;
  t.hi = 1e-4;
  ASSERT_TRUE(t.IsValid());
  EXPECT_EQ(t.IsValid()->text(), "TuningOptions::lo = 0.001 must be below TuningOptions::hi = 0.0001");
  // A nested struct's member is named by its path in the enclosing one.
  t = TuningOptions{};
  t.settling.x0 = 0;
  ASSERT_TRUE(t.IsValid());
  EXPECT_EQ(t.IsValid()->text(), "TuningOptions::settling.x0 = 0 is out of range; allowed (0, 1]");
  SolveSettings s;
  s.integ.rtol = 0;
  ASSERT_TRUE(s.IsValid());
  EXPECT_EQ(s.IsValid()->field, "integ.rtol");
  EXPECT_EQ(s.IsValid()->text(), "SolveSettings::integ.rtol = 0 is out of range; allowed [1e-14, 0.1]");
  s = SolveSettings{};
  s.tuning.settling.fraction = 1;
  ASSERT_TRUE(s.IsValid());
  EXPECT_EQ(s.IsValid()->field, "tuning.settling.fraction");
}

TEST(OptionsIsValid, EntryPointsRefuseInvalidOptionsBeforeAnySimulation) {
  const auto sys = testing::pm_system(testing::pm_params());
  const auto loop = sys->close(1e-6);
  Integrator integ;
  IntegratorOptions bad_rtol;
  bad_rtol.rtol = 0;  // CVODE would fail every run: refused, named, before the first
  const std::string want = "IntegratorOptions::rtol = 0 is out of range; allowed [1e-14, 0.1]";
  EXPECT_EQ(error_of([&] { find_roa(*loop, integ, bad_rtol, RoaOptions{}); }), want);
  RoaOptions bad_tol;
  bad_tol.tol = -1e-5;
  EXPECT_EQ(error_of([&] { find_roa(*loop, integ, {}, bad_tol); }),
            "RoaOptions::tol = -1e-05 is out of range; allowed [1e-09, 1]");
  SettlingOptions bad_settling;
  bad_settling.sample_dt_s = 0;
  EXPECT_EQ(error_of([&] { settling_time(*loop, integ, {}, bad_settling); }),
            "SettlingOptions::sample_dt_s = 0 is out of range; allowed (0, 1e+06] s");
  TuningOptions bad_bounds;
  bad_bounds.lo = 1e-2;
  bad_bounds.hi = 1e-10;
  const LoopFactory make = [&](double th) { return sys->close(th); };
  const std::string bounds = "TuningOptions::lo = 0.01 must be below TuningOptions::hi = 1e-10";
  EXPECT_EQ(error_of([&] { optimize_tuning(make, integ, {}, {}, bad_bounds); }), bounds);
  EXPECT_EQ(error_of([&] { evaluate_fixed(make, 1e-6, integ, bad_rtol, {}, {}); }), want);
  RoaResult nominal;
  EXPECT_EQ(error_of([&] { roa_sensitivity(*loop, nominal, integ, bad_rtol, {}, {}); }), want);
  // The thrown type is the user's error (exit status 2 at the CLI), not an internal one.
  EXPECT_THROW(find_roa(*loop, integ, bad_rtol, RoaOptions{}), InputError);
}

}  // namespace
}  // namespace roasweep
