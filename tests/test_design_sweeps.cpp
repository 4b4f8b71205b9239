// Designed points in sweeps (sweeps/run/design_point.h, sweeps/run/runner.h): their gains, replay
// and tolerance check, and the design settings checked together.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/design.h"
#include "engine/error.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "sweeps/cli/design_cli.h"
#include "sweeps/run/design_point.h"
#include "sweeps/run/require.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/run/analysis_run.h"
#include "sweeps/api/api.h"
#include "sweeps/schema/config.h"
#include "engine/text.h"
#include "sweeps/run/runner.h"
#include "sweeps/schema/settings.h"
#include "test_design_support.h"
#include "test_support.h"

namespace roasweep {
namespace {

TEST(DesignSweepTest, DesignedPointsCarryTheirGainsReplayAndPassTheToleranceCheck) {
  // A sweep with [controller] tuning = "design": every point's record holds the designed
  // gains (replayed here through [controller] gains: the same ROA' bit for bit), the tuned
  // controller's P (equal to an independent β-optimised solve_point), P >= tuned P, and the
  // check (rtol, atol and the bisection tolerance / 100) within the tolerance. Soybean oil at
  // T_s = 0.5 s is a point where the design beats β* (docs/design.md).
  static const FileDataSource data;
  const std::string toml = R"([model]
name = "pm_levitation"
slew_rate = 81.62
[controller]
tuning = "design"
settling_max = 0.5
design_global_points = 16
[sweep]
mode = "grid"
[[sweep.axis]]
key = "medium"
values = ["vacuum", "soybean_oil"]
)";
  const SweepConfig cfg = parse_config(toml, "design_sweep.toml");
  ASSERT_TRUE(cfg.settings.design);
  EXPECT_EQ(cfg.settings.design_options.global_points, 16);
  const ResultSchema schema = result_schema(*cfg.spec, cfg.settings);
  Integrator integ;
  const double tol = cfg.settings.roa.tol;
  for (std::size_t i = 0; i < cfg.points.size(); ++i) {
    SCOPED_TRACE(i);
    const JournalRecord rec = solve_sweep_point(cfg, schema, i, data, integ);
    ASSERT_EQ(rec.number("status", -1), kStatusOk);
    const double xl = rec.number("x_L", NAN), xh = rec.number("x_H", NAN);
    EXPECT_GE(std::min(xl, xh), rec.number("tuned_P", NAN));
    EXPECT_EQ(rec.number("P_gain", NAN), std::min(xl, xh) - rec.number("tuned_P", NAN));
    EXPECT_EQ(rec.number("check_agrees", 0), 1.0);
    EXPECT_LE(std::fabs(rec.number("check_x_L", NAN) - xl), 1.01 * tol);
    EXPECT_LE(std::fabs(rec.number("check_x_H", NAN) - xh), 1.01 * tol);
    // Replay from the record's gain columns.
    SolveSettings st = cfg.settings;
    st.design = false;
    for (const std::string& g : cfg.spec->gain_names) st.gains.push_back(rec.number("gain_" + g, NAN));
    const PointResult p = solve_point(*cfg.spec, cfg.points[i].params, data, st, integ);
    EXPECT_EQ(p.roa.low.boundary, xl);
    EXPECT_EQ(p.roa.high.boundary, xh);
    EXPECT_EQ(p.settling_s, rec.number("settling_time", NAN));
    // The tuned controller: the β search on its own.
    SolveSettings bt = cfg.settings;
    bt.design = false;
    const PointResult b = solve_point(*cfg.spec, cfg.points[i].params, data, bt, integ);
    EXPECT_EQ(b.roa.payoff(), rec.number("tuned_P", NAN));
    EXPECT_EQ(b.tuning, rec.number("tuned_beta", NAN));
    if (i == 1) {  // soybean oil, T_s = 0.5 s: the design gains
      EXPECT_GT(rec.number("P_gain", 0), tol);
    }
  }
}

TEST(DesignSweepTest, DesignSettingsAreCheckedTogether) {
  EXPECT_TRUE(pm_config({{"tuning", "design"}}).solve.design);
  EXPECT_FALSE(pm_config({}).solve.design);
  EXPECT_THROW(pm_config({{"tuning", "designed"}}), InputError);
  EXPECT_THROW(pm_config({{"tuning", "design"}, {"gains", "1,2,3,4"}}), InputError);
  EXPECT_THROW(pm_config({{"design_max_evaluations", "100"}}), InputError);  // needs tuning = design
  EXPECT_EQ(pm_config({{"tuning", "design"}, {"design_max_evaluations", "100"}}).solve.design_options.max_evaluations,
            100);
  // The commands that do not design per point refuse it rather than ignore it.
  SolveSettings st = pm_config({{"tuning", "design"}}).solve;
  EXPECT_THROW(refuse_design_tuning(st, "slice", "use --gains"), InputError);
  st.design = false;
  EXPECT_NO_THROW(refuse_design_tuning(st, "slice", "use --gains"));
}

}  // namespace
}  // namespace roasweep
