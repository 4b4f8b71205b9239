// Controller design of each model (sweeps/run/design_point.h; docs/design.md): the pm_levitation,
// lead-compensator and CE152 designs compared with the model's own tuning on the same point
// (never worse), and the replay with a second, independent evaluation.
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

TEST(DesignPmTest, DesignSpaceContainsTheBetaFamily) {
  // The face q = 0 of the box is the seed's cost (8): the same gains as lqr_gains(β).
  static const FileDataSource data;
  const Configured c = pm_config({{"medium", "soybean_oil"}});
  const auto sys = pm().build(c.params, data);
  for (double beta : {1e-9, 3.16e-6, 1e-3}) {
    const auto space = sys->design_space(beta);
    ASSERT_TRUE(space);
    std::vector<double> z = space->start;
    z[0] = std::log10(beta);
    const std::vector<double> k = sys->design_gains(z), k0 = sys->gains(std::pow(10.0, z[0]));
    EXPECT_EQ(k, k0);
  }
  // An unstabilising gain vector is refused with the eigenvalues named.
  EXPECT_THROW(sys->close_gains({-1, 0, 0, 0}), InputError);
  EXPECT_THROW(sys->close_gains({1, 2, 3}), InputError);
}

TEST(DesignPmTest, NeverWorseThanBetaStarAndReplaysExactly) {
  static const FileDataSource data;
  for (const char* medium : {"vacuum", "soybean_oil"}) {
    SCOPED_TRACE(medium);
    const Configured c = pm_config({{"medium", medium}});
    DesignOptions d;
    d.global_points = 16;
    d.min_step = 0.03;
    const DesignReport r = design_point(pm(), c.params, data, c.solve, d);
    ASSERT_TRUE(r.tuned.feasible);
    EXPECT_GE(r.design.roa.payoff(), r.tuned.roa.payoff());
    EXPECT_TRUE(r.design.feasible);
    EXPECT_LE(r.design.settling_s, c.solve.tuning.settling_max_s);
    EXPECT_EQ(r.design.gains, r.gains);
    // Replay: the gains as printed (17 digits), read back through the settings schema, give
    // the design's ROA' bit for bit.
    const Configured back = pm_config({{"medium", medium}, {"gains", gains_text(r.gains)}});
    ASSERT_EQ(back.solve.gains, r.gains);
    Integrator integ;
    const PointResult p = solve_point(pm(), back.params, data, back.solve, integ);
    EXPECT_EQ(p.roa.low.boundary, r.design.roa.low.boundary);
    EXPECT_EQ(p.roa.high.boundary, r.design.roa.high.boundary);
    EXPECT_EQ(p.settling_s, r.design.settling_s);
    EXPECT_EQ(p.status, r.design.status);
    EXPECT_EQ(p.counts.total(), r.design.counts.total());
    // The β* controller given as gains is β*'s ROA' (the tuning's final search, replayed).
    const Configured tb = pm_config({{"medium", medium}, {"gains", gains_text(r.tuned.gains)}});
    const PointResult q = solve_point(pm(), tb.params, data, tb.solve, integ);
    EXPECT_EQ(q.roa.low.boundary, r.tuned.roa.low.boundary);
    EXPECT_EQ(q.roa.high.boundary, r.tuned.roa.high.boundary);
  }
}

TEST(DesignEmTest, LeadDesignNeverWorseThanThePrintedCompensatorAndReplays) {
  // em1d with the seed's 0-12 V drive limits: the lead's k, z, p within a decade of the
  // reconstructed compensator (docs/models.md); the start is that compensator.
  static const FileDataSource data;
  const ModelSpec& em = find_model("em1d");
  const Configured c = configure_from_text(em, {{"v_min", "0"}, {"v_max", "12"}});
  DesignOptions d;
  d.global_points = 16;
  d.min_step = 0.03;
  const DesignReport r = design_point(em, c.params, data, c.solve, d);
  EXPECT_EQ(r.space.names.size(), 3u);
  EXPECT_EQ(r.tuned.gains, em.build(c.params, data)->gains(0));
  EXPECT_GE(r.design.roa.payoff(), r.tuned.roa.payoff());
  const Configured back = configure_from_text(em, {{"v_min", "0"}, {"v_max", "12"}, {"gains", gains_text(r.gains)}});
  Integrator integ;
  const PointResult p = solve_point(em, back.params, data, back.solve, integ);
  EXPECT_EQ(p.roa.low.boundary, r.design.roa.low.boundary);
  EXPECT_EQ(p.roa.high.boundary, r.design.roa.high.boundary);
  EXPECT_THROW(em.build(c.params, data)->close_gains({1.0, 1.0, 1.0}), InputError);  // k far too small: unstable
}

TEST(DesignCe152Test, WeightSpaceContainsTheRhoFamilyNeverWorseAndReplays) {
  // Seed 003's cost dx^2 + rho du^2 is the face q = 0 of the weight box: the same gains as the
  // model's own LQR at rho, bit for bit. The design from rho* is never worse than rho* and
  // replays through [controller] gains; an unstabilising gain vector is refused.
  static const FileDataSource data;
  const ModelSpec& ce = find_model("ce152");
  const Configured c = configure_from_text(ce, {});
  const auto sys = ce.build(c.params, data);
  for (double rho : {1e-9, 1e-6, 1e-3}) {
    const auto space = sys->design_space(rho);
    ASSERT_TRUE(space);
    std::vector<double> z = space->start;
    z[0] = std::log10(rho);
    EXPECT_EQ(sys->design_gains(z), sys->gains(std::pow(10.0, z[0])));
  }
  EXPECT_THROW(sys->close_gains({0, 0, 0}), InputError);  // open loop: the levitated ball is unstable
  EXPECT_THROW(sys->close_gains({1, 2}), InputError);
  DesignOptions d;
  d.global_points = 16;
  d.min_step = 0.03;
  const DesignReport r = design_point(ce, c.params, data, c.solve, d);
  ASSERT_TRUE(r.tuned.feasible);
  EXPECT_GE(r.design.roa.payoff(), r.tuned.roa.payoff());
  EXPECT_LE(r.design.settling_s, c.solve.tuning.settling_max_s);
  const Configured back = configure_from_text(ce, {{"gains", gains_text(r.gains)}});
  Integrator integ;
  const PointResult p = solve_point(ce, back.params, data, back.solve, integ);
  EXPECT_EQ(p.roa.low.boundary, r.design.roa.low.boundary);
  EXPECT_EQ(p.roa.high.boundary, r.design.roa.high.boundary);
  EXPECT_EQ(p.status, r.design.status);
}

TEST(DesignPmTest, GainsAndTuningTogetherAreRefused) {
  EXPECT_THROW(pm_config({{"gains", "1,2,3,4"}, {"beta", "1e-6"}}), InputError);
  EXPECT_THROW(pm_config({{"gains", "1,2,3"}}), InputError);
}

}  // namespace
}  // namespace roasweep
