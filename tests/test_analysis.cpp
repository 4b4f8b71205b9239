// The region analyses through the schema: the list setting kind (SettingKind::numbers), the
// [analysis] settings (sweeps/run/analysis.h), the valid range of a simulated state, `simulate
// --state`, and analyses inside sweeps (journal, resume, shards, threads). Sources of the
// expected values: the settings rows themselves (ranges, counts, units), `roasweep roa` of the
// same parameters, and the engine's own results (engine/region.h, which tests/test_region_*.cpp
// check against analytic regions).
#include "engine/error.h"
#include "outputs/h5.h"
#include "outputs/results_file.h"
#include "sweeps/api/api.h"
#include "sweeps/schema/settings.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "results_diff.h"
#include "test_analysis_support.h"
#include "test_support.h"

namespace roasweep {

namespace {

using testing::error_of;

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

// ---------------------------------------------------------------- roasweep slice --
using testing::roasweep_cmd;

using testing::run_command;

namespace fs = std::filesystem;

// ------------------------------------------------------------- analyses in sweeps --

// A sweep over the slew rate whose points compute an [analysis]: the one run on two
// threads, the same sweep as two shards on one thread merged, and a run stopped by an
// injected journal failure after 2 points then resumed, are equal dataset for dataset
// (the analyses are deterministic per point: counter-based samples, rays by index).
class AnalysisSweeps : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("roasweep-analysis-" + std::to_string(::getpid()) + "-" + GetParam());
    fs::create_directories(dir_);
    // Only the settings the analysis uses (the others would be refused: they do not apply).
    const std::string kind = GetParam();
    const std::string keys = kind == "slice"              ? "rays = 12\n"
                             : kind == "min_displacement" ? "min_displacement_directions = 8\n"
                             : kind == "basin_fraction"   ? "basin_samples = 96\nbasin_low = [-3, -30, -3, -30]\n"
                                                            "basin_high = [3, 30, 3, 30]\n"
                                                          : "grid_coarse = 4\ngrid_levels = 2\n";
    std::ofstream(p("sweep.toml")) << "[model]\nmedium = \"soybean_oil\"\n[controller]\nbeta = 3.16e-6\n"
                                      "[analysis]\nanalysis = \"" << kind << "\"\n" << keys <<
                                      "[sweep]\nmode = \"grid\"\n[[sweep.axis]]\nkey = \"slew_rate\"\n"
                                      "values = [40, 80, 120, 160]\n";
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string p(const std::string& n) const { return (dir_ / n).string(); }
  fs::path dir_;
};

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

// Source: seed 003's model (10b), valid for 0 < i. The plain LQR law drives the coil current
// below 0 on runs inside ROA' (measured: -0.41 A from -2.85 mm at rho = 1e-6): those runs
// carry the valid-range mark, so the point is flagged extrapolated as pm_levitation's force
// outside its data is; the FL law stops at its current floor, which says it is the
// project's choice.
TEST(ValidRange, Ce152LqrCurrentBelowZeroIsMarkedExtrapolated) {
  const nlohmann::json lqr = json_of("roa --model ce152 --controller lqr --rho 1e-6");
  EXPECT_TRUE(lqr["x_H_inside_extrapolated"].get<bool>());
  EXPECT_NE(lqr["status"].get<std::string>().find("extrapolated"), std::string::npos) << lqr["status"];
  EXPECT_NE(lqr["valid_range"].get<std::string>().find("i > 0"), std::string::npos);
  const nlohmann::json fl = json_of("roa --model ce152 --controller fl");
  EXPECT_NE(fl["valid_range"].get<std::string>().find("the project's choice"), std::string::npos) << fl["valid_range"];
}

// Source: the state names of the model (the table --plane uses). A misspelt name is one
// line naming the model's states.
TEST(SimulateState, NamesAreTheModelsStates) {
  const auto r = run_command(roasweep_cmd("simulate --medium vacuum --beta 1e-6 --state vx=1"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("did you mean 'v_x'"), std::string::npos) << r.err;
  const auto both = run_command(roasweep_cmd("simulate --medium vacuum --beta 1e-6 --state x=1 --x0 1"));
  EXPECT_EQ(both.status, 2);
  // --x0 1 and --state x=1 are the same start on the line.
  const nlohmann::json a = nlohmann::json::parse(run_command(roasweep_cmd("simulate --medium vacuum --beta 1e-6 --x0 1 --json")).out);
  const nlohmann::json b = nlohmann::json::parse(
      run_command(roasweep_cmd("simulate --medium vacuum --beta 1e-6 --state x=1 --json")).out);
  EXPECT_EQ(a["final_state"], b["final_state"]);
  EXPECT_EQ(a["initial_state"], b["initial_state"]);
}

TEST_P(AnalysisSweeps, ThreadsShardsAndResumeGiveTheSameDatasets) {
  const std::string cfg = p("sweep.toml");
  auto r = run_command(roasweep_cmd("run " + cfg + " --quiet --threads 2 -o " + p("single.h5")));
  ASSERT_LE(r.status, 1) << r.err;  // 1: points flagged (region_limited)
  const ResultsFile f = read_results(p("single.h5"));
  ASSERT_TRUE(std::any_of(f.results.begin(), f.results.end(),
                          [](const ResultDataset& x) { return x.name == "analysis_simulations"; }));
  for (int i = 0; i < 2; ++i) {
    r = run_command(roasweep_cmd("run " + cfg + " --quiet --threads 1 --shard " + std::to_string(i) + "/2 -o " +
                                 p("s" + std::to_string(i) + ".h5")));
    ASSERT_LE(r.status, 1) << r.err;  // 1: points flagged (region_limited)
  }
  r = run_command(roasweep_cmd("merge " + p("merged.h5") + " " + p("s1.h5") + " " + p("s0.h5")));
  ASSERT_EQ(r.status, 0) << r.err;
  auto d = differences(p("single.h5"), p("merged.h5"));
  EXPECT_TRUE(d.empty()) << d.size() << " differences, first: " << d.front();

  r = run_command("ROASWEEP_FAULT=journal_append:3:EIO " +
                  roasweep_cmd("run " + cfg + " --quiet --threads 1 -o " + p("resumed.h5")));
  ASSERT_NE(r.status, 0) << r.err;
  ASSERT_FALSE(fs::exists(p("resumed.h5")));
  r = run_command(roasweep_cmd("run " + cfg + " --quiet --threads 2 --resume -o " + p("resumed.h5")));
  ASSERT_LE(r.status, 1) << r.err;  // 1: points flagged (region_limited)
  d = differences(p("single.h5"), p("resumed.h5"));
  EXPECT_TRUE(d.empty()) << d.size() << " differences, first: " << d.front();

  // regress compares the analysis columns at their stated tolerances: none drift here.
  r = run_command(roasweep_cmd("regress " + p("single.h5") + " " + p("resumed.h5")));
  EXPECT_EQ(r.status, 0) << r.out;
}

INSTANTIATE_TEST_SUITE_P(EveryAnalysis, AnalysisSweeps,
                         ::testing::Values("slice", "grid", "min_displacement", "basin_fraction"));

// Source: the slice command on the same point computes the same analysis serially per
// job on all threads: a sweep point's summary equals it (the basin fraction of samples
// 0..N-1 does not depend on the split).
TEST(AnalysisSweepPoint, BasinFractionEqualsTheSliceCommandsOfTheSamePoint) {
  const fs::path dir = fs::temp_directory_path() / ("roasweep-basin-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string cfg = (dir / "b.toml").string(), out = (dir / "b.h5").string();
  std::ofstream(cfg) << "[model]\nmedium = \"soybean_oil\"\n[controller]\nbeta = 3.16e-6\n"
                        "[analysis]\nanalysis = \"basin_fraction\"\nbasin_samples = 200\n"
                        "basin_low = [-3, -30, -3, -30]\nbasin_high = [3, 30, 3, 30]\n"
                        "[sweep]\nmode = \"grid\"\n[[sweep.axis]]\nkey = \"slew_rate\"\nvalues = [40]\n";
  const auto r = run_command(roasweep_cmd("run " + cfg + " --quiet -o " + out));
  ASSERT_EQ(r.status, 0) << r.err;
  const ResultsFile f = read_results(out);
  const auto frac = std::find_if(f.results.begin(), f.results.end(),
                                 [](const ResultDataset& x) { return x.name == "basin_fraction"; });
  ASSERT_NE(frac, f.results.end());
  const nlohmann::json s = json_of(
      "slice --medium soybean_oil --beta 3.16e-6 --slew-rate 40 --analysis basin_fraction --basin-samples 200 "
      "--basin-low=-3,-30,-3,-30 --basin-high 3,30,3,30 --threads 2");
  EXPECT_EQ(frac->values.at(0), s["basin"]["fraction"].get<double>());
  EXPECT_EQ(s["basin"]["samples"], 200);
  // The Wilson interval brackets the fraction (analytic property).
  EXPECT_LE(s["basin"]["ci_low"].get<double>(), s["basin"]["fraction"].get<double>());
  EXPECT_GE(s["basin"]["ci_high"].get<double>(), s["basin"]["fraction"].get<double>());
  EXPECT_EQ(s["basin_ci_low"], s["basin"]["ci_low"]);
  EXPECT_EQ(s["basin_ci_high"], s["basin"]["ci_high"]);
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace roasweep
