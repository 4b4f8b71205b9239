// `roasweep slice` and Python's slice (sweeps/cli/slice_views.h, sweeps/schema/region_schema.h):
// its text, JSON and region-file views of every analysis. Sources of the expected values:
// `roasweep roa` of the same parameters (the +x / -x rays of the (x, v_x) slice are ROA'), and
// the engine's own results (engine/region.h, which tests/test_region_*.cpp check against
// analytic regions).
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

// ---------------------------------------------------------------- roasweep slice --
using testing::roasweep_cmd;

using testing::run_command;

namespace fs = std::filesystem;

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

// Source: the slice's own rays. The minimum over the sphere of the state is at most the
// smallest ray of any plane through the equilibrium with the same reference magnitudes; on
// soybean oil the (x, y) plane's 135 degree ray is below the sample's minimum, and the local
// searches reach below it.
TEST(SliceCli, SmallestLostDisplacementIsNotAboveAnySlicesSmallestRay) {
  const std::string point = "--medium soybean_oil --beta 3.16e-6";
  const nlohmann::json xy = json_of("slice " + point + " --plane x,y --rays 8 --threads 2");
  double smallest = INFINITY;
  for (const auto& r : xy["slice"]["radius"]) smallest = std::min(smallest, r.get<double>());
  const nlohmann::json m = json_of("slice " + point + " --analysis min_displacement --threads 2");
  const auto& md = m["min_displacement"];
  EXPECT_LE(md["min_radius"].get<double>(), smallest + 0.01) << md.dump();
  EXPECT_LE(md["min_radius"].get<double>(), md["sampled_min_radius"].get<double>());
  EXPECT_EQ(md["min_radius_kind"], "upper_bound");
  // The minimiser replays: its last converging start converges, the start beyond does not.
  const auto conv = run_command(roasweep_cmd("simulate " + point + " " + md["replay_converges"].get<std::string>() +
                                             " --json"));
  ASSERT_EQ(conv.status, 0) << conv.err;
  EXPECT_EQ(nlohmann::json::parse(conv.out)["outcome"], "converged");
  const auto lost = run_command(roasweep_cmd("simulate " + point + " " + md["replay_lost"].get<std::string>() +
                                             " --json"));
  ASSERT_EQ(lost.status, 0) << lost.err;
  EXPECT_NE(nlohmann::json::parse(lost.out)["outcome"], "converged");
  EXPECT_EQ(nlohmann::json::parse(lost.out)["outcome"], md["outcome"]);
}

// Source: the rays' flags. With a scan limit of 3 reference magnitudes, soybean oil's
// (x, v_x) rays towards the long diagonal tongue converge up to it: they are limited, the
// area is a lower bound and the point carries region_limited.
TEST(SliceCli, LimitedRaysMakeTheAreaALowerBound) {
  const nlohmann::json s = json_of("slice --medium soybean_oil --beta 3.16e-6 --rays 8 --ray-scan-max 3 --threads 2");
  long limited = 0;
  for (const auto& f : s["slice"]["limited"]) limited += f.get<int>();
  EXPECT_GT(limited, 0);
  EXPECT_EQ(s["slice_rays_limited"], limited);
  EXPECT_EQ(s["slice"]["area_kind"], "lower_bound");
  EXPECT_EQ(s["slice_area_kind"], "lower_bound");
  EXPECT_NE(s["status"].get<std::string>().find("region_limited"), std::string::npos) << s["status"];
}

// Source: ROA' of the same point. The default grid box comes from the point and contains
// ROA' along x with the 1.25 margin; the default basin box is ROA' x 1.25 along x.
TEST(SliceCli, DefaultBoxesCoverRoa) {
  const std::string point = "--medium soybean_oil --beta 3.16e-6";
  const nlohmann::json g = json_of("slice " + point + " --grid --grid-coarse 4 --grid-levels 1 --threads 2");
  const double xl = g["x_L_mm"].get<double>(), xh = g["x_H_mm"].get<double>();
  EXPECT_TRUE(g["grid"]["box_from_point"].get<bool>());
  EXPECT_LE(g["grid"]["box"][0].get<double>(), -1.25 * xl + 0.02);
  EXPECT_GE(g["grid"]["box"][1].get<double>(), 1.25 * xh - 0.02);
  EXPECT_EQ(g["grid"]["area_kind"], g["grid"]["clipped_vertices"].get<long>() ? "lower_bound" : "boundary");
  const nlohmann::json b = json_of("slice " + point + " --analysis basin_fraction --basin-samples 64 --threads 2");
  EXPECT_TRUE(b["basin"]["box_from_point"].get<bool>());
  EXPECT_NEAR(b["basin"]["low"]["x_mm"].get<double>(), -1.25 * b["x_L_mm"].get<double>(), 1e-9);
  EXPECT_NEAR(b["basin"]["high"]["x_mm"].get<double>(), 1.25 * b["x_H_mm"].get<double>(), 1e-9);
  EXPECT_FALSE(b["basin"]["box_clips_roa"].get<bool>());
  EXPECT_LT(b["basin"]["fraction"].get<double>(), 1.0);  // not the trivial fraction of a box inside ROA'
}

// Source: the file itself. The region file's `settings` attribute is a command line that
// re-runs the same analysis: run it again and every ray comes out the same.
TEST(SliceCli, RegionFileSettingsReplayTheRun) {
  const fs::path dir = fs::temp_directory_path() / ("roasweep-replay-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string a = (dir / "a.h5").string(), b = (dir / "b.h5").string();
  const auto r = run_command(roasweep_cmd("slice --medium vacuum --beta 1e-6 --grid --grid-coarse 4 --grid-levels 1 "
                                          "--grid-box=-2,2,-20,20 --threads 2 -o " + a));
  ASSERT_LE(r.status, 1) << r.err;
  const std::string settings = h5::read_attr_string(h5::open_file_read(a), "settings");
  ASSERT_EQ(settings.rfind("roasweep slice --model pm_levitation", 0), 0u) << settings;
  EXPECT_EQ(settings.find("--grid grid"), std::string::npos) << settings;
  const auto r2 = run_command(roasweep_cmd(settings.substr(std::string("roasweep ").size()) + " --threads 2 -o " + b));
  ASSERT_LE(r2.status, 1) << r2.err << "\n" << settings;
  h5::Handle fa = h5::open_file_read(a), fb = h5::open_file_read(b);
  EXPECT_EQ(h5::read_attr_string(fb, "settings"), settings);
  EXPECT_EQ(h5::read_numbers(fa, "grid/point_outcome"), h5::read_numbers(fb, "grid/point_outcome"));
  EXPECT_EQ(h5::read_numbers(fa, "grid/point_a"), h5::read_numbers(fb, "grid/point_a"));
  EXPECT_EQ(h5::read_attr_number(h5::open_group(fa, "grid"), "a_lo"), -2e-3);
  std::error_code ec;
  fs::remove_all(dir, ec);
}

// Source: `slice --json` of the same settings. The library entry point behind Python's
// roa(analysis=...) returns the same details (rays, the minimiser).
TEST(SliceApi, RoaJsonWithAnAnalysisIsSliceJson) {
  const nlohmann::json api = nlohmann::json::parse(roa_json(
      {{"model", "pm_levitation"}, {"medium", "vacuum"}, {"beta", "1e-6"}, {"analysis", "slice"}, {"rays", "8"}}));
  const nlohmann::json cli = json_of("slice --medium vacuum --beta 1e-6 --rays 8");
  EXPECT_EQ(api["slice"]["radius"], cli["slice"]["radius"]);
  EXPECT_EQ(api["slice"]["limited"], cli["slice"]["limited"]);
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

// A setting the run does not use is an error (exit 2) naming where it applies; the check is
// the settings table's (Setting::analyses, Setting::simulate), the same for flags and configs.
TEST(SliceCli, InapplicableSettingsAreErrorsNamingWhereTheyApply) {
  auto r = run_command(roasweep_cmd("roa --rays 8"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--rays applies only to analysis slice, not to analysis roa"), std::string::npos) << r.err;
  r = run_command(roasweep_cmd("slice --analysis basin_fraction --rays 8"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--rays applies only to analysis slice, not to analysis basin_fraction"), std::string::npos)
      << r.err;
  r = run_command(roasweep_cmd("slice --grid --min-displacement-directions 8"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--min-displacement-directions applies only to analysis min_displacement"), std::string::npos)
      << r.err;
  r = run_command(roasweep_cmd("simulate --x0 1 --analysis slice --plane x,y"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--analysis does not apply to simulate"), std::string::npos) << r.err;
  r = run_command(roasweep_cmd("simulate --x0 1 --plane x,y"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--plane does not apply to simulate (one trajectory, no [analysis]); it applies to slice and "
                       "run with analysis slice or grid"),
            std::string::npos)
      << r.err;
  // simulate's --help does not offer them.
  r = run_command(roasweep_cmd("simulate --help"));
  EXPECT_EQ(r.out.find("--plane"), std::string::npos);
  // A config: analysis = "slice" with basin_samples, named by file and line.
  const fs::path dir = fs::temp_directory_path() / ("roasweep-inapplicable-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string cfg = (dir / "c.toml").string();
  std::ofstream(cfg) << "[analysis]\nanalysis = \"slice\"\nbasin_samples = 10\n"
                        "[sweep]\n[[sweep.axis]]\nkey = \"slew_rate\"\nvalues = [40]\n";
  r = run_command(roasweep_cmd("run " + cfg + " --dry-run"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(cfg + ":3: [analysis] basin_samples applies only to analysis basin_fraction, not to analysis "
                             "slice"),
            std::string::npos)
      << r.err;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

// --scales may leave a component undisplaced for min_displacement: no plane is checked.
TEST(SliceCli, ScalesAreNotCheckedAgainstAPlaneMinDisplacementDoesNotHave) {
  const auto r = run_command(roasweep_cmd("slice --analysis min_displacement --scales 0,10,1,10 "
                                          "--min-displacement-directions 4 --beta 3.16e-6 --medium soybean_oil"));
  EXPECT_LE(r.status, 1) << r.err;
  const auto g = run_command(roasweep_cmd("slice --scales 0,10,1,10 --rays 4"));  // the (x, v_x) plane: x is 0
  EXPECT_EQ(g.status, 2);
  EXPECT_NE(g.err.find("reference magnitude of the plane's component 'x' is 0"), std::string::npos) << g.err;
}

// One name per quantity across models: the ball's velocity is v_x everywhere; em's and
// ce152's v is an alias of it.
TEST(SliceCli, StateNamesAreOnePerQuantityWithVAsAnAlias) {
  for (const char* model : {"ce152", "em1d"}) {
    auto r = run_command(roasweep_cmd(std::string("slice --model ") + model + " --plane v_x,x --rays 4 --json"));
    ASSERT_LE(r.status, 1) << model << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["plane"], "v_x,x") << model;
    r = run_command(roasweep_cmd(std::string("slice --model ") + model + " --plane x,v --rays 4 --json"));
    ASSERT_LE(r.status, 1) << model << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["plane"], "x,v_x") << model << ": the alias is reported by its name";
  }
  const auto s = run_command(roasweep_cmd("schema --table states --model ce152"));
  EXPECT_NE(s.out.find("| `v_x` | m/s | mm/s | `v` |"), std::string::npos) << s.out;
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

}  // namespace
}  // namespace roasweep
