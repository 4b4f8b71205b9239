// Sweep configuration files: validation errors and axes expansion (sweeps/schema/config.h).
// Expected values come from the schema in docs/sweeps.md and the pm_levitation parameter rows
// ranges in models/pm_levitation.cpp (radius (0, 100] mm, slew rate (0, 100000] mm/s);
// axis values are compared exactly where the schema promises exact endpoints, else to
// 1e-12 relative (double rounding of start + step*i and of exp/log).
#include "engine/error.h"
#include "sweeps/schema/config.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>


namespace roasweep {
namespace {

// Expects parse_config (and, if it passes, the build check) to throw an InputError whose
// message contains every one of `parts`.
void expect_error(const std::string& text, std::initializer_list<std::string> parts) {
  try {
    SweepConfig cfg = parse_config(text, "cfg.toml");
    FileDataSource data;
    check_points_buildable(cfg, data);
    FAIL() << "no error for:\n" << text;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

const std::string kAxis = "[sweep]\n[[sweep.axis]]\nkey = \"slew_rate_mm_per_s\"\nvalues = [50, 100]\n";

TEST(ConfigValidation, UnknownKeyNamesFileLineAndAllowedKeys) {
  expect_error("[model]\nradius_mm = 0.5\nradius_um = 3\n" + kAxis,
               {"cfg.toml:3:", "[model] radius_um", "unknown key", "did you mean 'radius'", "slew_rate"});
}

TEST(ConfigValidation, UnknownSectionIsAnError) {
  expect_error("[modle]\nx = 1\n" + kAxis, {"cfg.toml:1:", "modle", "unknown key"});
}

TEST(ConfigValidation, WrongTypeNamesExpectedAndGivenType) {
  expect_error("[model]\nradius_mm = \"big\"\n" + kAxis,
               {"cfg.toml:2:", "[model] radius_mm", "wrong type: expected a number, got a string"});
  expect_error("[simulation]\nmax_steps = 1.5\n" + kAxis,
               {"cfg.toml:2:", "max_steps", "expected an integer"});
}

TEST(ConfigValidation, NegativeRadiusGivesTheParameterRange) {
  // Range from models/pm_levitation.cpp: radius in (0, 100] mm.
  expect_error("[model]\nradius_mm = -0.5\n" + kAxis,
               {"cfg.toml:2:", "radius_mm", "-0.5 is out of range; allowed (0, 100] mm"});
  expect_error("[sweep]\n[[sweep.axis]]\nkey = \"radius_mm\"\nvalues = [0.5, -1]\n",
               {"cfg.toml:4:", "radius_mm", "-1 is out of range; allowed (0, 100] mm"});
}

TEST(ConfigValidation, EmptyAxisIsAnError) {
  expect_error("[sweep]\n[[sweep.axis]]\nkey = \"radius_mm\"\nvalues = []\n",
               {"cfg.toml:4:", "empty axis"});
  expect_error("[sweep]\n[[sweep.axis]]\nkey = \"radius_mm\"\nstart = 0.1\nstop = 1\ncount = 0\n",
               {"cfg.toml:6:", "empty axis"});
  expect_error("[sweep]\nmode = \"grid\"\n", {"cfg.toml:1:", "no axes"});
}

TEST(ConfigValidation, UnknownMediumNamesAxisLineAndKnownMedia) {
  expect_error("[sweep]\n[[sweep.axis]]\nkey = \"medium\"\nvalues = [\"vacuum\", \"honey\"]\n",
               {"cfg.toml:2:", "medium", "'honey'", "unknown medium", "soybean_oil"});
  // The line of the medium key itself (line 2; line 1 is the section header).
  expect_error("[model]\nmedium = \"honey\"\n" + kAxis, {"cfg.toml:2:", "unknown medium 'honey'"});
}

TEST(ConfigValidation, OtherChecks) {
  expect_error("[sweep]\nmode = \"cross\"\n[[sweep.axis]]\nkey = \"radius_mm\"\nvalues = [1]\n",
               {"cfg.toml:2:", "mode", "grid, zip"});
  expect_error("[sweep]\nmode = \"zip\"\n[[sweep.axis]]\nkey = \"radius_mm\"\nvalues = [1, 2]\n"
               "[[sweep.axis]]\nkey = \"slew_rate_mm_per_s\"\nvalues = [1, 2, 3]\n",
               {"cfg.toml:6:", "equal length", "3 values here, 2"});
  expect_error("[sweep]\n[[sweep.axis]]\nkey = \"radius_mm\"\nspacing = \"log\"\nstart = 0\nstop = 1\ncount = 3\n",
               {"cfg.toml:5:", "log range needs start > 0"});
  expect_error("[sweep]\n[[sweep.axis]]\nkey = \"field_data\"\nvalues = [\"a.csv\"]\n",
               {"cfg.toml:3:", "cannot be swept"});
  expect_error("[sweep]\n[[sweep.axis]]\nkey = \"beta\"\nvalues = [0]\n",
               {"cfg.toml:4:", "allowed (0, 1e+08]"});
  expect_error("[model]\nname = \"nonesuch\"\n" + kAxis, {"cfg.toml:2:", "unknown model 'nonesuch'"});
  expect_error("[roa]\ntol_mm = 0\n" + kAxis, {"cfg.toml:2:", "tol_mm", "allowed [1e-06, 1000] mm"});
  expect_error("[model\n", {"cfg.toml:1:", "TOML syntax error"});
}

TEST(AxesExpansion, GridIsRowMajorWithTheLastAxisFastest) {
  const SweepConfig c = parse_config(
      "[sweep]\nmode = \"grid\"\n[[sweep.axis]]\nkey = \"medium\"\nvalues = [\"vacuum\", \"blood\"]\n"
      "[[sweep.axis]]\nkey = \"slew_rate_mm_per_s\"\nvalues = [10, 20, 30]\n",
      "g.toml");
  ASSERT_EQ(c.points.size(), 6u);
  ASSERT_EQ(c.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(c.points[4].params.text("medium"), "blood");                 // index 4 = (1, 1)
  EXPECT_DOUBLE_EQ(c.points[4].params.number("slew_rate"), 20e-3);       // mm/s -> m/s
  EXPECT_TRUE(c.points[4].params.is_explicit("slew_rate"));
  EXPECT_EQ(c.points[2].coords, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(c.output, "g.h5");  // default: the config's name with .h5
}

TEST(AxesExpansion, ZipPairsTheAxes) {
  const SweepConfig c = parse_config(
      "[sweep]\nmode = \"zip\"\n[[sweep.axis]]\nkey = \"radius_mm\"\nvalues = [0.5, 1.0]\n"
      "[[sweep.axis]]\nkey = \"beta\"\nvalues = [1e-6, 1e-5]\n",
      "z.toml");
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.shape, (std::vector<std::size_t>{2}));
  EXPECT_DOUBLE_EQ(c.points[1].params.number("radius"), 1.0e-3);
  EXPECT_TRUE(c.points[1].fixed_tuning);
  EXPECT_EQ(c.points[1].tuning, 1e-5);
}

TEST(AxesExpansion, LinearAndLogRangesHaveExactEndpoints) {
  const auto lin = linear_range(10, 200, 40);
  ASSERT_EQ(lin.size(), 40u);
  EXPECT_EQ(lin.front(), 10.0);
  EXPECT_EQ(lin.back(), 200.0);
  EXPECT_NEAR(lin[1], 10 + 190.0 / 39, 1e-12);
  const auto lg = log_range(1e-9, 1e-3, 7);  // one value per decade
  EXPECT_EQ(lg.front(), 1e-9);
  EXPECT_EQ(lg.back(), 1e-3);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(lg[static_cast<std::size_t>(i)] / std::pow(10.0, -9 + i), 1.0, 1e-12);
  EXPECT_EQ(linear_range(3, 3, 1), std::vector<double>{3.0});

  const SweepConfig c = parse_config(
      "[sweep]\n[[sweep.axis]]\nkey = \"magnet_scale\"\nstart = 0.5\nstop = 2\ncount = 3\nspacing = \"log\"\n",
      "l.toml");
  ASSERT_EQ(c.axes[0].si.size(), 3u);
  EXPECT_NEAR(c.axes[0].si[1], 1.0, 1e-12);  // geometric mean of 0.5 and 2
}

TEST(ConfigSettings, SectionsOverrideTheDefaultsInSI) {
  const SweepConfig c = parse_config(
      "[model]\nradius_mm = 0.25\nmedium = \"olive_oil\"\n"
      "[controller]\nbeta = 2e-6\n"
      "[roa]\ntol_mm = 0.05\nscan_step_mm = 0.5\nscan_max_mm = 30\n"
      "[simulation]\nrtol = 1e-7\nhorizon_s = 5\nmethod = \"bdf\"\nmax_steps = 1000\n"
      "[output]\npath = \"out/x.h5\"\n" + kAxis,
      "s.toml");
  EXPECT_DOUBLE_EQ(c.base.number("radius"), 0.25e-3);
  EXPECT_EQ(c.base.text("medium"), "olive_oil");
  EXPECT_FALSE(c.settings.optimize);
  EXPECT_EQ(c.settings.fixed_tuning, 2e-6);
  EXPECT_DOUBLE_EQ(c.settings.roa.tol, 0.05e-3);
  EXPECT_DOUBLE_EQ(c.settings.roa.scan_step, 0.5e-3);
  EXPECT_DOUBLE_EQ(c.settings.roa.scan_max, 30e-3);
  EXPECT_EQ(c.settings.integ.rtol, 1e-7);
  EXPECT_EQ(c.settings.integ.horizon_s, 5.0);
  EXPECT_EQ(c.settings.integ.method, Method::bdf);
  EXPECT_EQ(c.settings.integ.max_steps, 1000);
  EXPECT_EQ(c.output, "out/x.h5");
}

}  // namespace
}  // namespace roasweep
