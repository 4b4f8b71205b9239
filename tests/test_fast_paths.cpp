// Every fast path of the integrator and the ROA' search against its plain path, on seed
// 000 (models/pm_levitation). Expected values are the plain path's own results: a fast
// path must give the same Outcome away from the boundary and the same ROA' to within the
// bisection tolerance (tol = 0.01 mm, RoaOptions default).
#include "engine/integrator.h"
#include "engine/polyfit.h"
#include "engine/roa_search.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>

// Counts heap allocations of this test binary (to check "the rhs must not allocate").
#include "counting_new.h"

namespace roasweep {
namespace {

using roasweep::testing::pm_loop;

RoaOptions roa_opts() {
  RoaOptions r;
  r.check_interval = false;  // the interval check is the same code on both paths
  return r;
}

void expect_same_roa(const RoaResult& plain, const RoaResult& fast, double tol) {
  EXPECT_NEAR(fast.low.boundary, plain.low.boundary, tol);
  EXPECT_NEAR(fast.high.boundary, plain.high.boundary, tol);
}

// x0 (m) well inside or well outside ROA' (plain path: [-1.336, 1.508] mm in vacuum at
// beta = 1e-6), one of each outcome kind that occurs.
const double kVacuumX0[] = {-3e-3, -1.6e-3, -1.2e-3, -0.5e-3, 0.3e-3, 1e-3, 1.4e-3, 1.7e-3, 3e-3};

TEST(FastPaths, AdamsAndBdfGiveTheSameOutcomesAndRoa) {
  for (const char* medium : {"vacuum", "soybean_oil"}) {
    SCOPED_TRACE(medium);
    const auto loop = pm_loop(medium, 1e-6);
    Integrator a, b;
    IntegratorOptions oa, ob;
    oa.method = Method::adams;
    ob.method = Method::bdf;
    if (std::string(medium) == "vacuum") {
      for (double x0 : kVacuumX0) {
        EXPECT_EQ(a.run_displacement(*loop, x0, oa).outcome, b.run_displacement(*loop, x0, ob).outcome)
            << "x0 = " << x0;
      }
    }
    const RoaOptions ro = roa_opts();
    expect_same_roa(find_roa(*loop, b, ob, ro), find_roa(*loop, a, oa, ro), ro.tol);
  }
}

TEST(FastPaths, AutomaticMethodChoosesBdfOnlyForStiffLoops) {
  IntegratorOptions o;
  EXPECT_EQ(Integrator::choose_method(*pm_loop("vacuum", 1e-6), o), Method::dopri5);
  o.nonstiff_method = Method::adams;
  EXPECT_EQ(Integrator::choose_method(*pm_loop("vacuum", 1e-6), o), Method::adams);
  EXPECT_EQ(Integrator::choose_method(*pm_loop("corn_syrup", 1e-6), o), Method::bdf);
}

TEST(FastPaths, FixedPointAndNewtonAdamsAgree) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator a, b;
  IntegratorOptions newton, fp;
  newton.method = fp.method = Method::adams;
  fp.adams_fixed_point = true;
  for (double x0 : kVacuumX0) {
    EXPECT_EQ(a.run_displacement(*loop, x0, fp).outcome, b.run_displacement(*loop, x0, newton).outcome)
        << "x0 = " << x0;
  }
  const RoaOptions ro = roa_opts();
  expect_same_roa(find_roa(*loop, b, newton, ro), find_roa(*loop, a, fp, ro), ro.tol);
}

TEST(FastPaths, VectorOpsAndOrderCapDoNotChangeResults) {
  const auto loop = pm_loop("vacuum", 1e-6);
  IntegratorOptions plain;
  plain.method = Method::adams;  // CVODE's fast paths
  plain.fused_vector_ops = false;
  plain.small_vector_ops = false;
  plain.max_order = 0;  // CVODE's maximum (Adams 12)
  IntegratorOptions fast;  // defaults: fused ops, small-vector loops, order cap 5
  fast.method = Method::adams;
  ASSERT_TRUE(fast.fused_vector_ops && fast.small_vector_ops);
  Integrator a, b;
  for (double x0 : kVacuumX0) {
    const RunResult rp = a.run_displacement(*loop, x0, plain);
    const RunResult rf = b.run_displacement(*loop, x0, fast);
    EXPECT_EQ(rf.outcome, rp.outcome) << "x0 = " << x0;
  }
  // Full 5 s trajectory from 1 mm: both decay to the equilibrium (|x| far below atol).
  IntegratorOptions p5 = plain, f5 = fast;
  p5.horizon_s = f5.horizon_s = 5.0;
  p5.early_stop = f5.early_stop = false;
  const RunResult rp = a.run_displacement(*loop, 1e-3, p5);
  const RunResult rf = b.run_displacement(*loop, 1e-3, f5);
  EXPECT_EQ(rp.outcome, Outcome::converged);
  EXPECT_EQ(rf.outcome, Outcome::converged);
  EXPECT_NEAR(rf.x_end[0], rp.x_end[0], 1e-9);
  const RoaOptions ro = roa_opts();
  expect_same_roa(find_roa(*loop, a, plain, ro), find_roa(*loop, b, fast, ro), ro.tol);
  // The small-vector loops alone (same order, same fused setting): same arithmetic.
  IntegratorOptions lib_ops = fast;
  lib_ops.small_vector_ops = false;
  expect_same_roa(find_roa(*loop, a, lib_ops, ro), find_roa(*loop, b, fast, ro), ro.tol);
  const RunResult rl = a.run_displacement(*loop, 1e-3, lib_ops);
  const RunResult rs = b.run_displacement(*loop, 1e-3, fast);
  EXPECT_EQ(rl.outcome, rs.outcome);
  EXPECT_NEAR(rl.t_end, rs.t_end, 1e-6);
}

TEST(FastPaths, EarlyStopGivesTheSameOutcomeAsTheFullHorizon) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator integ;
  IntegratorOptions early, full;
  full.early_stop = false;
  for (double x0 : kVacuumX0) {
    const RunResult re = integ.run_displacement(*loop, x0, early);
    const RunResult rf = integ.run_displacement(*loop, x0, full);
    EXPECT_EQ(re.outcome, rf.outcome) << "x0 = " << x0;
    if (re.outcome == Outcome::converged) {
      EXPECT_LT(re.steps, rf.steps);
    }
  }
}

TEST(FastPaths, HintedRoaSearchAgreesWithThePlainScan) {
  for (const char* medium : {"vacuum", "soybean_oil"}) {
    SCOPED_TRACE(medium);
    const auto loop = pm_loop(medium, 1e-6);
    Integrator integ;
    const IntegratorOptions io;
    const RoaOptions ro = roa_opts();
    const RoaResult plain = find_roa(*loop, integ, io, ro);
    // Hints below and above the boundary (as from a neighbouring beta or sweep point).
    for (double f : {0.7, 0.97, 1.05, 1.6}) {
      const RoaHint hint{f * plain.low.boundary, f * plain.high.boundary};
      const RoaResult fast = find_roa(*loop, integ, io, ro, &hint);
      expect_same_roa(plain, fast, ro.tol);
      if (f > 0.9 && f < 1.1) {
        EXPECT_LT(fast.simulations(), plain.simulations()) << f;
      }
    }
  }
}

TEST(FastPaths, ModelCallbacksDoNotAllocate) {
  const auto loop = pm_loop("vacuum", 1e-6);
  double x[4] = {1e-3, 1e-3, 2e-4, 5e-3}, dx[4], J[16], g[8];
  ASSERT_LE(loop->events().size(), 8u);
  const long before = g_news.load();
  for (int i = 0; i < 100; ++i) {
    loop->rhs(x, dx);
    loop->jacobian(x, J);
    loop->event_functions(x, g);
    (void)loop->converged(x);
  }
  EXPECT_EQ(g_news.load() - before, 0);
}

TEST(FastPaths, IntegratorIsReusedAcrossRunsAndAllocatesLittlePerRun) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator integ;
  IntegratorOptions io;
  io.method = Method::adams;  // CVODE memory (the DOPRI5 path has none to create)
  integ.run_displacement(*loop, 1e-3, io);
  const long before = g_news.load();
  for (int i = 0; i < 20; ++i) integ.run_displacement(*loop, (0.5 + 0.05 * i) * 1e-3, io);
  EXPECT_EQ(integ.creations(), 1);
  // Per run: the returned result's own storage only (x_end, and a long event name);
  // the run into a reused RunResult allocates nothing (tests/test_alloc.cpp).
  EXPECT_LE(g_news.load() - before, 20 * 3);
}

}  // namespace
}  // namespace roasweep

namespace roasweep {
namespace {

// The Integrator is reused across runs (CVodeReInit): no state may leak from one run or
// one search into the next (BM_RoaSearch repeats the search on one Integrator).
TEST(FastPaths, RepeatedSearchesOnOneIntegratorGiveTheSameRoa) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator integ;
  const IntegratorOptions io;
  const RoaOptions ro;  // with the interval check
  const RoaResult first = find_roa(*loop, integ, io, ro);
  EXPECT_NEAR(first.low.boundary, 1.336e-3, 2e-5);
  for (int i = 0; i < 3; ++i) {
    const RoaResult again = find_roa(*loop, integ, io, ro);
    EXPECT_EQ(again.low.boundary, first.low.boundary) << i;
    EXPECT_EQ(again.high.boundary, first.high.boundary) << i;
    EXPECT_EQ(again.simulations(), first.simulations()) << i;
  }
}

}  // namespace
}  // namespace roasweep

namespace roasweep {
namespace {

// The Horner pass used by the magnet model gives p^(k) independently of how many
// derivatives it is asked for, bit for bit (d[k] sees the same operations for every count
// > k), and each equals the direct evaluation eval(x, k) (falling factorials on the
// monomials, another formula) to within 1e-13 relative (measured: at most 2.6e-15); a count
// outside [1, 8] is refused.
TEST(FastPaths, HornerPassIsCountIndependentAndMatchesEval) {
  const std::vector<double> w = {0.015, 0.02, 0.025, 0.03, 0.035, 0.04, 0.045, 0.05};
  std::vector<double> y;
  for (double x : w) y.push_back(1.0 / (x * x + 0.3 * x * x * x));
  const ScaledPolynomial p = ScaledPolynomial::fit(w, y, 5);
  for (double x : {0.012, 0.0353, 0.049}) {
    double a[6], c[4], one[1];
    p.eval_derivs(x, a, 6);
    p.eval_derivs_fixed<4>(x, c);
    p.eval_derivs(x, one, 1);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(a[k], c[k]) << k;
    EXPECT_EQ(a[0], one[0]);
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(a[k], p.eval(x, k), 1e-13 * std::abs(p.eval(x, k))) << k;
  }
  double out[9];
  EXPECT_THROW(p.eval_derivs(0.03, out, 9), std::invalid_argument);
  EXPECT_THROW(p.eval_derivs(0.03, out, 0), std::invalid_argument);
}

}  // namespace
}  // namespace roasweep

namespace roasweep {
namespace {

// The small dense LU does SUNLinSol_Dense's operations in the same order: the same runs,
// bit for bit, in a non-stiff (Adams) and a stiff (BDF) medium.
TEST(FastPaths, SmallDenseLuMatchesSundialsDenseSolver) {
  for (const char* medium : {"vacuum", "corn_syrup"}) {
    SCOPED_TRACE(medium);
    const auto loop = pm_loop(medium, 1e-6);
    IntegratorOptions lib, fast;
    lib.nonstiff_method = fast.nonstiff_method = Method::adams;  // CVODE in vacuum too
    lib.small_dense_lu = false;
    ASSERT_TRUE(fast.small_dense_lu);
    Integrator a, b;
    for (double x0 : {-3e-3, -1e-3, 0.5e-3, 1.4e-3, 3e-3}) {
      const RunResult rl = a.run_displacement(*loop, x0, lib);
      const RunResult rf = b.run_displacement(*loop, x0, fast);
      EXPECT_EQ(rf.outcome, rl.outcome) << x0;
      EXPECT_EQ(rf.steps, rl.steps) << x0;
      EXPECT_EQ(rf.t_end, rl.t_end) << x0;
      for (int i = 0; i < 4; ++i) EXPECT_EQ(rf.x_end[i], rl.x_end[i]) << x0 << " " << i;
    }
  }
}

}  // namespace
}  // namespace roasweep
