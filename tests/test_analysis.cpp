// The analyses beyond the ROA' line through the schema: the list setting kind (SettingKind::numbers), the [analysis]
// settings (sweeps/analysis.h), `roasweep slice`, and analyses inside sweeps (journal,
// resume, shards, threads). Sources of the expected values: the settings rows themselves
// (ranges, counts, units), `roasweep roa` of the same parameters (the +x / -x rays of the
// (x, v_x) slice are ROA'), and the engine's own results (engine/region.h, which
// tests/test_region.cpp checks against analytic regions).
#include "engine/error.h"
#include "outputs/results_file.h"
#include "sweeps/settings.h"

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

// ---------------------------------------------------------------- roasweep slice --

using testing::roasweep_cmd;
using testing::run_command;
namespace fs = std::filesystem;

nlohmann::json json_of(const std::string& args) {
  const auto r = run_command(roasweep_cmd(args + " --json"));
  EXPECT_LE(r.status, 1) << args << "\n" << r.err;  // 1: a result that carries a status flag
  return nlohmann::json::parse(r.out);
}

// Source: `roasweep roa` of the same point (an independent path: the line search of
// engine/roa_search.cpp). The rays 0 and rays/2 of an (x, v_x) slice are the ROA' line, so
// their radii are x_H and x_L to the two tolerances (ray_tol 0.01 reference magnitudes =
// 0.01 mm at the default 1 mm scale of x, and the ROA' tol 0.01 mm); the slice's header
// is the roa result itself (the same tuning and ROA').
// Corn syrup is the case where runs are undecided at the 10 s horizon: the rays classify
// them as the line search does (extended), or the -x ray would stop at 10.4 mm.
class SliceCommand : public ::testing::TestWithParam<const char*> {};

TEST_P(SliceCommand, AxisRaysOfTheXvPlaneAreRoaLineOfTheSamePoint) {
  const std::string point = GetParam();
  const nlohmann::json roa = json_of("roa " + point);
  const nlohmann::json s = json_of("slice " + point + " --plane x,v_x --rays 16");
  EXPECT_EQ(s["x_L_mm"], roa["x_L_mm"]);
  EXPECT_EQ(s["x_H_mm"], roa["x_H_mm"]);
  EXPECT_EQ(s["analysis"], "slice");
  EXPECT_EQ(s["slice"]["rays"], 16);
  const double tol = 0.01 + 0.01 + 1e-9;
  EXPECT_NEAR(s["slice"]["ray_plus_x_mm"].get<double>(), roa["x_H_mm"].get<double>(), tol);
  EXPECT_NEAR(s["slice"]["ray_minus_x_mm"].get<double>(), roa["x_L_mm"].get<double>(), tol);
  // The smallest ray radius can only be at or below the shorter side of the line.
  EXPECT_LE(s["slice_min_radius"].get<double>(), roa["P_mm"].get<double>() + tol);
  // The certified inner interval (a proof) lies inside the simulated one.
  EXPECT_LT(s["slice"]["certified_high_mm"].get<double>(), roa["x_H_mm"].get<double>());
  EXPECT_LT(s["slice"]["certified_low_mm"].get<double>(), roa["x_L_mm"].get<double>());
}

INSTANTIATE_TEST_SUITE_P(Media, SliceCommand,
                         ::testing::Values("--medium soybean_oil --beta 3.16e-6", "--medium corn_syrup --beta 1.05e-9"));

// Source: the engine's MinDisplacement includes the directions +-e_x, so its minimum is at
// most the ROA' line's shorter side (in reference magnitudes: 1 mm for x).
TEST(SliceCli, SmallestLostDisplacementIsNotLargerThanTheLine) {
  const nlohmann::json s =
      json_of("slice --medium vacuum --beta 1e-6 --analysis min_displacement --min-displacement-directions 16");
  EXPECT_EQ(s["min_displacement"]["directions"], 16 + 8);  // 8 axis directions first
  EXPECT_LE(s["min_displacement"]["min_radius"].get<double>(), s["P_mm"].get<double>() + 0.01 + 1e-9);
  EXPECT_GT(s["min_displacement"]["min_radius"].get<double>(), 0.0);
}

// Source: the rays' own Outcomes. With a 0.2 s horizon (3.2 s extended) corn syrup's slow
// runs end undecided: the rays they decide are counted and the point is flagged
// horizon_limited, never passed off as a boundary of the closed loop.
TEST(SliceCli, UndecidedAnalysisRunsFlagThePoint) {
  const nlohmann::json s = json_of("slice --medium corn_syrup --beta 1.05e-9 --rays 8 --horizon 0.2");
  long undecided_rays = 0;
  for (const auto& o : s["slice"]["outcome"]) undecided_rays += o == "undecided";
  EXPECT_GT(undecided_rays, 0);
  EXPECT_GE(s["analysis_undecided"].get<long>(), undecided_rays);
  EXPECT_EQ(s["analysis_undecided"].get<long>(), s["slice"]["outcomes"]["undecided"].get<long>());
  EXPECT_NE(s["status"].get<std::string>().find("horizon_limited"), std::string::npos) << s["status"];
  // The default horizon decides every ray of the same slice: no flag from the analysis.
  const nlohmann::json d = json_of("slice --medium corn_syrup --beta 1.05e-9 --rays 8");
  EXPECT_EQ(d["analysis_undecided"], 0);
  EXPECT_EQ(d["status"].get<std::string>().find("horizon_limited"), std::string::npos) << d["status"];
}

TEST(SliceCli, BadPlaneNamesTheStatesAndExitsTwo) {
  auto r = run_command(roasweep_cmd("slice --plane x,vx"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("'vx' is not a state of the model (did you mean 'v_x'?); the states are x, v_x, y, v_y"),
            std::string::npos)
      << r.err;
  r = run_command(roasweep_cmd("slice --plane x,x"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("'x' is given twice"), std::string::npos) << r.err;
}

// The region file of `slice -o`, summarised by `info`: its format, every group, and per-ray
// Outcome counts that add up to the rays (source: the slice's own text output).
TEST(SliceCli, InfoSummarisesARegionFile) {
  const fs::path dir = fs::temp_directory_path() / ("roasweep-region-info-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "r.h5").string();
  auto r = run_command(roasweep_cmd("slice --medium soybean_oil --beta 3.16e-6 --rays 12 -o " + out));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("output            " + out), std::string::npos) << r.out;
  r = run_command(roasweep_cmd("info " + out));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* s : {"roasweep-region version 1", "program         roasweep slice", "/slice:", "/state:",
                        "radius ", "outcome_counts"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << " not in:\n" << r.out;
  const auto at = r.out.find("\n  outcome ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string row = r.out.substr(at, r.out.find('\n', at + 1) - at);
  long rays = 0;
  for (const char* o : {"converged ", "captured ", "escaped ", "diverged ", "undecided "})
    if (const auto k = row.find(o); k != std::string::npos) rays += std::stol(row.substr(k + std::strlen(o)));
  EXPECT_EQ(rays, 12) << row;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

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
    std::ofstream(p("sweep.toml")) << "[model]\nmedium = \"soybean_oil\"\n[controller]\nbeta = 3.16e-6\n"
                                      "[analysis]\nanalysis = \"" << GetParam() << "\"\nrays = 12\n"
                                      "min_displacement_directions = 8\nbasin_samples = 96\n"
                                      "basin_low = [-3, -30, -3, -30]\nbasin_high = [3, 30, 3, 30]\n"
                                      "grid_coarse = 4\ngrid_levels = 2\n"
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

TEST_P(AnalysisSweeps, ThreadsShardsAndResumeGiveTheSameDatasets) {
  const std::string cfg = p("sweep.toml");
  auto r = run_command(roasweep_cmd("run " + cfg + " --quiet --threads 2 -o " + p("single.h5")));
  ASSERT_EQ(r.status, 0) << r.err;
  const ResultsFile f = read_results(p("single.h5"));
  ASSERT_TRUE(std::any_of(f.results.begin(), f.results.end(),
                          [](const ResultDataset& x) { return x.name == "analysis_simulations"; }));
  for (int i = 0; i < 2; ++i) {
    r = run_command(roasweep_cmd("run " + cfg + " --quiet --threads 1 --shard " + std::to_string(i) + "/2 -o " +
                                 p("s" + std::to_string(i) + ".h5")));
    ASSERT_EQ(r.status, 0) << r.err;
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
  ASSERT_EQ(r.status, 0) << r.err;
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
  EXPECT_LE(s["basin"]["wilson_low"].get<double>(), s["basin"]["fraction"].get<double>());
  EXPECT_GE(s["basin"]["wilson_high"].get<double>(), s["basin"]["fraction"].get<double>());
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace roasweep
