// Seed 002's lead-compensated loop (models/em_lead.h) that em1d and em2d share: its Jacobian, its
// certified neighbourhood, the drive's voltage limits, its ROA', and the em models' registry
// entries. Expected values: seed 002 (../shared/seeds/002_fbcd85653570d0db.txt) where printed,
// else the independent computation each test states.
#include "models/em1d.h"
#include "models/em2d.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "engine/error.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "test_em_support.h"

using namespace roasweep;

// --------------------------------------------------------------- nonlinear loops --

// Exact (AutoDiff) Jacobian against central differences away from the equilibrium.
TEST(EmLeadLoop, JacobianMatchesFiniteDifferences) {
  const auto sys = build(em2d::horizontal_spec(), default_params(em2d::horizontal_spec()));
  const auto loop = sys->close(0);
  const double s[4] = {0.0123, -0.05, 0.7, 1e-6};
  double J[16];
  loop->jacobian(s, J);
  for (int j = 0; j < 4; ++j) {
    const double h = 1e-7 * std::max(1e-3, std::abs(s[j]));
    double sp[4], sm[4], fp[4], fm[4];
    std::copy(s, s + 4, sp);
    std::copy(s, s + 4, sm);
    sp[j] += h;
    sm[j] -= h;
    loop->rhs(sp, fp);
    loop->rhs(sm, fm);
    for (int i = 0; i < 4; ++i) {
      const double fd = (fp[i] - fm[i]) / (2 * h);
      EXPECT_NEAR(J[i + 4 * j], fd, 1e-5 * (1 + std::abs(fd))) << i << "," << j;
    }
  }
}

// The certified neighbourhood: the equilibrium is in it, 1 mm off is not, and along random
// directions on its boundary the Lyapunov function decreases along the NONLINEAR rhs.
TEST(EmLeadLoop, CertifiedNeighbourhoodIsDecreasing) {
  for (const ModelSpec* spec : {&em1d::spec(), &em2d::vertical_spec(), &em2d::horizontal_spec()}) {
    const auto sys = build(*spec, default_params(*spec));
    const auto loop = std::dynamic_pointer_cast<const em::LeadLoop>(sys->close(0));
    ASSERT_TRUE(loop);
    double s0[4];
    loop->initial_state(0.0, s0);
    EXPECT_TRUE(loop->converged(s0)) << spec->name;
    double s1[4];
    loop->initial_state(1e-3, s1);
    EXPECT_FALSE(loop->converged(s1)) << spec->name;
    EXPECT_GT(loop->lyapunov_level(), 0.0) << spec->name;
    // Boundary points: scale random directions onto the level set by bisection on converged().
    std::srand(7);
    const double sc[4] = {1e-3, 1e-1, 1e-1, 1e-5};
    for (int k = 0; k < 50; ++k) {
      double dir[4];
      for (double& d : dir) d = 2.0 * std::rand() / RAND_MAX - 1.0;
      auto at = [&](double t, double* s) {
        for (int i = 0; i < 4; ++i) s[i] = s0[i] + t * dir[i] * sc[i];
      };
      double lo = 0, hi = 1;
      double s[4];
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        at(mid, s);
        (loop->converged(s) ? lo : hi) = mid;
      }
      at(lo, s);
      EXPECT_NEAR(loop->lyapunov_value(s), loop->lyapunov_level(), 1e-9 * loop->lyapunov_level());
      EXPECT_LT(loop->lyapunov_derivative(s), 0.0) << spec->name << " direction " << k;
    }
  }
}

// The ROA' search of the lead-loop comparisons: a 0.25 mm scan to 25 mm, 0.02 mm
// tolerance, no interval check.
namespace {
RoaOptions lead_search() {
  RoaOptions ro;
  ro.scan_step = 2.5e-4;
  ro.scan_max = 25e-3;
  ro.tol = 2e-5;
  ro.check_interval = false;
  return ro;
}
}  // namespace

// em1d with the 4690/√2 compensator and em2d-vertical with 4690 are the same loop in x:
// their ROA' must agree (to the bisection tolerance; different current scales change the
// certified set slightly, so 2 tolerances).
TEST(EmLeadLoop, Em1dAndVerticalHaveTheSameRoa) {
  Integrator integ;
  IntegratorOptions io;
  const RoaOptions ro = lead_search();
  const auto s1 = build(em1d::spec(), default_params(em1d::spec()));
  const auto s2 = build(em2d::vertical_spec(), default_params(em2d::vertical_spec()));
  const RoaResult r1 = find_roa(*s1->close(0), integ, io, ro);
  const RoaResult r2 = find_roa(*s2->close(0), integ, io, ro);
  EXPECT_GT(r1.low.boundary, 1e-3);
  EXPECT_GT(r1.high.boundary, 1e-3);
  EXPECT_NEAR(r1.low.boundary, r2.low.boundary, 2 * ro.tol);
  EXPECT_NEAR(r1.high.boundary, r2.high.boundary, 2 * ro.tol);
  EXPECT_EQ(r1.counts[Outcome::solver_failure], 0);
}

// Drive limits, measured behaviour (docs/models.md): without a lower voltage limit the lead
// compensator drives the current through zero when the ball starts too close (−2.5 mm), and
// since the force goes with i² the reversed current pulls the ball into the magnet. With
// v_min = 0 V the current cannot reverse and x_L grows; the saturation corners are restart
// events.
TEST(EmLeadLoop, LowerVoltageLimitPreventsCurrentReversal) {
  Integrator integ;
  IntegratorOptions io;
  const RoaOptions ro = lead_search();
  ParamValues v = default_params(em2d::vertical_spec());
  const auto free = build(em2d::vertical_spec(), v);
  double i_min = 1e9;
  SampleObserver obs;
  obs.dt = 1e-4;
  obs.on_sample = [&](double, const double* s) { i_min = std::min(i_min, s[2]); };
  const RunResult run = integ.run_displacement(*free->close(0), -2.5e-3, io, &obs);
  EXPECT_EQ(run.outcome, Outcome::captured);
  EXPECT_LT(i_min, 0.0);
  v.set_number("v_min", 0.0);
  v.set_number("v_max", 12.0);
  const auto sat = build(em2d::vertical_spec(), v);
  EXPECT_EQ(sat->close(0)->events().size(), 4u);
  const RunResult run2 = integ.run_displacement(*sat->close(0), -2.5e-3, io);
  EXPECT_EQ(run2.outcome, Outcome::converged);
  EXPECT_GT(run2.restarts, 0);
  const RoaResult rf = find_roa(*free->close(0), integ, io, ro);
  const RoaResult rs = find_roa(*sat->close(0), integ, io, ro);
  EXPECT_GT(rs.low.boundary, rf.low.boundary + 1e-3);
}

// Regression values (MEASURED at the commit that added them, recorded in docs/models.md,
// not from the seed): ROA' of the three models with their defaults, tolerance 2 × the
// bisection tolerance of 0.01 mm. Update both places together if the model changes.
TEST(EmLeadLoop, RoaRegression) {
  struct Case {
    const ModelSpec* spec;
    double x_L, x_H;
  };
  const Case cases[] = {{&em1d::spec(), 2.294e-3, 1.719e-3},
                        {&em2d::vertical_spec(), 2.294e-3, 1.719e-3},
                        {&em2d::horizontal_spec(), 1.231e-3, 1.856e-3}};
  Integrator integ;
  IntegratorOptions io;
  for (const Case& c : cases) {
    RoaOptions ro;
    ro.scan_step = c.spec->default_scan_step;
    ro.scan_max = c.spec->default_scan_max;
    ro.tol = c.spec->default_tol;
    const auto sys = build(*c.spec, default_params(*c.spec));
    const RoaResult r = find_roa(*sys->close(0), integ, io, ro);
    EXPECT_NEAR(r.low.boundary, c.x_L, 2 * ro.tol) << c.spec->name;
    EXPECT_NEAR(r.high.boundary, c.x_H, 2 * ro.tol) << c.spec->name;
    ASSERT_TRUE(r.low.interval && r.high.interval);
    EXPECT_TRUE(*r.low.interval && *r.high.interval) << c.spec->name;
  }
}

// A lead gain too low to stabilise the linearisation: no certificate, nothing converges,
// ROA' = 0 (a sweep over the gain crosses this boundary without errors).
TEST(EmLeadLoop, UnstableLinearisationHasNoCertificate) {
  ParamValues v = default_params(em2d::vertical_spec());
  v.set_number("lead_gain", 100.0);
  const auto sys = build(em2d::vertical_spec(), v);
  const auto loop = std::dynamic_pointer_cast<const em::LeadLoop>(sys->close(0));
  ASSERT_TRUE(loop);
  EXPECT_GT(eigenvalues(loop->closed_loop_matrix()).real().maxCoeff(), 0.0);
  double s0[4];
  loop->initial_state(0.0, s0);
  EXPECT_FALSE(loop->converged(s0));
  EXPECT_NE(loop->describe_convergence().find("none"), std::string::npos);
  Integrator integ;
  RoaOptions ro;
  ro.scan_step = 1e-3;
  ro.scan_max = 5e-3;
  ro.check_interval = false;
  const RoaResult r = find_roa(*loop, integ, IntegratorOptions{}, ro);
  EXPECT_EQ(r.counts[Outcome::converged], 0);
  EXPECT_LT(r.payoff(), 1e-3);
}

// ------------------------------------------------------------------------ input errors --
TEST(EmModels, RejectsSetPointsWithoutEquilibrium) {
  ParamValues v = default_params(em2d::horizontal_spec());
  v.set_number("set_point", 0.045);  // beyond coil 2 (b = 40 mm)
  EXPECT_THROW(build(em2d::horizontal_spec(), v), InputError);
  ParamValues w = default_params(em1d::spec());
  w.set_number("set_point", 0.5e-3);  // inside the capture gap
  EXPECT_THROW(build(em1d::spec(), w), InputError);
  ParamValues d = default_params(em1d::spec());
  d.set_number("v_max", 1.0);  // below v_e = 1.211 V
  EXPECT_THROW(build(em1d::spec(), d), InputError);
}

TEST(EmModels, Registered) {
  for (const char* n : {"em1d", "em2d-vertical", "em2d-horizontal"})
    EXPECT_EQ(find_model(n).name, n);
}
