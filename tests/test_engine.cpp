// Engine numerics on constructed closed loops and on the seed 000 loop: every Outcome,
// solver reuse, the ROA' line search (plain vs hinted, interval check), polynomial fits and
// root finding.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <type_traits>

#include "engine/autodiff.h"
#include "engine/text.h"
#include "engine/integrator.h"
#include "engine/polyfit.h"
#include "engine/roa_search.h"
#include "engine/roots.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

namespace {

std::shared_ptr<const pm::PmClosedLoop> pm_loop(double beta = 1e-6, pm::Params p = {}) {
  const pm::Plant plant = pm_plant(p);
  return std::make_shared<pm::PmClosedLoop>(plant,
                                            pm::lqr_gains(plant.a1, plant.sigma, plant.p, beta).K);
}

// ẋ = λx along a line with initial state (d, sign): converges to 0 when sign(d-dependent)
// selects a decaying mode. `pattern` returns +1 (decay) or −1 (growth) for a displacement,
// so the converging set along the line can be made a non-interval on purpose.
class PatternLoop final : public ClosedLoop {
 public:
  explicit PatternLoop(double (*pattern)(double)) : pattern_(pattern) {
    events_ = {EventSpec{"|x| > 1", EventSpec::Action::stop, Outcome::diverged, +1}};
  }
  int dim() const override { return 2; }
  void rhs(const double* x, double* dx) const override {
    dx[0] = -x[1] * 5.0 * x[0];
    dx[1] = 0.0;
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override { g[0] = std::abs(x[0]) - 1.0; }
  bool converged(const double* x) const override { return std::abs(x[0]) < 1e-4; }
  std::string describe_convergence() const override { return "|x| < 1e-4"; }
  void initial_state(double d, double* x) const override {
    x[0] = d;
    x[1] = pattern_(d);
  }
  double stiffness_hint() const override { return 5.0; }

 private:
  double (*pattern_)(double);
  std::vector<EventSpec> events_;
};

double interval_pattern(double d) { return std::abs(d) < 0.3 ? 1.0 : -1.0; }
double gap_pattern(double d) {
  const double a = std::abs(d);
  return (a < 0.3 || (a > 0.45 && a < 0.5)) ? 1.0 : -1.0;
}

}  // namespace

TEST(Outcomes, ConvergedCapturedEscaped) {
  const auto loop = pm_loop();
  Integrator integ;
  IntegratorOptions o;
  EXPECT_EQ(integ.run_displacement(*loop, 0.5e-3, o).outcome, Outcome::converged);
  // 3 mm towards the magnet (x < 0): the ball is pulled up into it (ROA' ≈ [−1.3, 1.5] mm).
  const RunResult cap = integ.run_displacement(*loop, -3e-3, o);
  EXPECT_EQ(cap.outcome, Outcome::captured) << cap.event;
  // 3 mm away from it: the ball falls away.
  const RunResult esc = integ.run_displacement(*loop, 3e-3, o);
  EXPECT_EQ(esc.outcome, Outcome::escaped) << esc.event;
}

TEST(Outcomes, UndecidedAtHorizon) {
  const auto loop = pm_loop();
  Integrator integ;
  IntegratorOptions o;
  o.horizon_s = 0.02;  // far shorter than the ≈0.5 s settling time
  EXPECT_EQ(integ.run_displacement(*loop, 1e-3, o).outcome, Outcome::undecided);
}

TEST(Outcomes, SolverFailureCarriesCvodeMessage) {
  const auto loop = pm_loop();
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  o.max_steps = 3;
  const RunResult r = integ.run_displacement(*loop, 1e-3, o);
  EXPECT_EQ(r.outcome, Outcome::solver_failure);
  EXPECT_NE(r.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.message;
}

TEST(Outcomes, DivergedByEvent) {
  PatternLoop loop(&interval_pattern);
  Integrator integ;
  IntegratorOptions o;
  const RunResult r = integ.run_displacement(loop, 0.5, o);  // grows as e^{5t}
  EXPECT_EQ(r.outcome, Outcome::diverged);
  EXPECT_NEAR(r.t_end, std::log(2.0) / 5.0, 1e-4);  // |x| = 1 at t = ln 2 / 5
}

TEST(Integrator, ReusesCvodeMemoryAcrossRuns) {
  const auto a = pm_loop(1e-6);
  const auto b = pm_loop(1e-5);
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::bdf;
  for (int i = 0; i < 10; ++i) integ.run_displacement(i % 2 ? *a : *b, 1e-4 * (i + 1), o);
  EXPECT_EQ(integ.creations(), 1);  // created once, CVodeReInit afterwards
}

TEST(RoaSearch, FindsAnalyticBoundaryOfConstructedLoop) {
  PatternLoop loop(&interval_pattern);
  Integrator integ;
  IntegratorOptions o;
  RoaOptions ro;
  ro.tol = 1e-4;
  ro.scan_step = 0.05;
  ro.scan_max = 2.0;
  const RoaResult r = find_roa(loop, integ, o, ro);
  EXPECT_NEAR(r.low.boundary, 0.3, ro.tol);  // pattern switches at |d| = 0.3
  EXPECT_NEAR(r.high.boundary, 0.3, ro.tol);
  ASSERT_TRUE(r.high.interval.has_value());
  EXPECT_TRUE(*r.high.interval);
}

TEST(RoaSearch, ReportsNonInterval) {
  PatternLoop loop(&gap_pattern);
  Integrator integ;
  IntegratorOptions o;
  RoaOptions ro;
  ro.tol = 1e-4;
  ro.scan_step = 0.02;
  ro.scan_max = 2.0;
  const RoaResult r = find_roa(loop, integ, o, ro);
  EXPECT_NEAR(r.high.boundary, 0.3, ro.tol);
  ASSERT_TRUE(r.high.interval.has_value());
  EXPECT_FALSE(*r.high.interval);  // 0.46, 0.48 converge beyond the boundary
  EXPECT_GT(r.high.first_gap, 0.45);
  EXPECT_LT(r.high.first_gap, 0.5);
}

// Fast path (hinted bracket) against the plain scan, seed 000 loops in vacuum and soybean
// oil, hints off by ±20 %.
TEST(RoaSearch, HintedSearchAgreesWithPlainScan) {
  for (double visc : {0.0, 0.025}) {
    pm::Params p;
    p.viscosity_pa_s = visc;
    const auto loop = pm_loop(3e-6, p);
    Integrator integ;
    IntegratorOptions o;
    RoaOptions ro;
    ro.check_interval = false;
    const RoaResult plain = find_roa(*loop, integ, o, ro);
    for (double f : {0.8, 1.0, 1.2}) {
      const RoaHint h{plain.low.boundary * f, plain.high.boundary * f};
      const RoaResult fast = find_roa(*loop, integ, o, ro, &h);
      EXPECT_NEAR(fast.low.boundary, plain.low.boundary, ro.tol) << "visc " << visc << " f " << f;
      EXPECT_NEAR(fast.high.boundary, plain.high.boundary, ro.tol) << "visc " << visc << " f " << f;
    }
  }
}

TEST(PolyFit, RecoversExactPolynomialOnWideScaledRange) {
  // p(w) = 3 − 2w + 0.5w² − 0.01w³ sampled on [100, 300]: an unscaled fit would be hopeless.
  std::vector<double> w, y;
  auto p = [](double x) { return 3 - 2 * x + 0.5 * x * x - 0.01 * x * x * x; };
  for (int i = 0; i <= 40; ++i) {
    w.push_back(100 + 5.0 * i);
    y.push_back(p(w.back()));
  }
  const ScaledPolynomial f = ScaledPolynomial::fit(w, y, 3);
  for (double x : {100.0, 170.5, 300.0}) {
    EXPECT_NEAR(f(x), p(x), 1e-9 * std::abs(p(x)));
    EXPECT_NEAR(f.eval(x, 1), -2 + x - 0.03 * x * x, 1e-9 * std::abs(-2 + x - 0.03 * x * x));
    double d[4];
    f.eval_derivs(x, d, 4);
    EXPECT_NEAR(d[2], 1 - 0.06 * x, 1e-8 * std::abs(1 - 0.06 * x) + 1e-9);
    EXPECT_NEAR(d[3], -0.06, 1e-9);
  }
}

// engine/autodiff.h on f(s) = (s0 s1, s0 / s1, sqrt(s0) + 3 − s1, |−s1|): the Jacobian by
// hand (d/ds of each component) at s = (4, −2); AD evaluates the same products, so each
// entry equals the hand formula to within one rounding.
TEST(AutoDiff, ExactJacobianMatchesTheDerivativesByHand) {
  const auto f = [](const auto* s, auto* ds) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(s[0])>>;
    using std::sqrt;
    ds[0] = s[0] * s[1];
    ds[1] = s[0] / s[1];
    ds[2] = sqrt(s[0]) + 3.0 - s[1];
    const T m = -s[1];
    ds[3] = m < 0.0 ? T(-m) : m;
  };
  const double s[4] = {4.0, -2.0, 0.0, 0.0};
  double J[16];
  exact_jacobian<4>(f, s, J);
  const double x = s[0], y = s[1];
  const double want[4][4] = {{y, x, 0, 0},
                             {1 / y, -x / (y * y), 0, 0},
                             {0.5 / std::sqrt(x), -1, 0, 0},
                             {0, -1, 0, 0}};  // −y = 2 > 0, so |−y| = −y, d/dy = −1
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(J[i + 4 * j], want[i][j], 1e-15 * std::abs(want[i][j])) << i << "," << j;
  // value() strips the derivatives and is the identity on doubles.
  EXPECT_EQ(value(ad_variable<2>(1.5, 1)), 1.5);
  EXPECT_EQ(ad_variable<2>(1.5, 1).derivatives()(1), 1.0);
  EXPECT_EQ(value(2.5), 2.5);
}

// fmt_num prints what std::ostream prints at the same precision (C++ [facet.num.put.virtuals]:
// the %g conversion with the stream's precision), and 17 digits read back exactly.
TEST(Format, MatchesTheStreamAndRoundTrips) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {0.0, 1.0 / 3.0, -2.5e-7, 35.32933227, 1e21, 123456789.0, inf, -inf,
                   std::numeric_limits<double>::quiet_NaN(), 4.9e-324}) {
    for (int digits : {6, 10}) {
      std::ostringstream os;
      os.precision(digits);
      os << v;
      EXPECT_EQ(fmt_num(v, ("%." + std::to_string(digits) + "g").c_str()), os.str()) << v << " " << digits;
    }
  }
  EXPECT_EQ(fmt_num(1.0 / 3.0, "%g"), "0.333333");
  const double x = 0.1 + 0.2;
  EXPECT_EQ(std::strtod(fmt_num(x, "%.17g").c_str(), nullptr), x);
}

// largest_holding on the predicate c <= 2.5 over [1e-24, 1e4]: 60 halvings of the log range
// (ln 1e28 = 64.5) leave a bracket of 64.5 / 2^60 in ln c, so the result is 2.5 to within
// 1e-16 relative, from below; the two ends of the range are returned as documented.
TEST(Roots, LargestHoldingFindsTheThresholdFromBelow) {
  long calls = 0;
  const double c = largest_holding([&](double x) { ++calls; return x <= 2.5; }, 1e-24, 1e4, 60);
  EXPECT_LE(c, 2.5);
  EXPECT_NEAR(c, 2.5, 4 * 2.5e-16);
  EXPECT_EQ(calls, 62);
  EXPECT_EQ(largest_holding([](double) { return true; }, 1e-24, 1e4, 60), std::exp(std::log(1e4)));
  EXPECT_EQ(largest_holding([](double) { return false; }, 1e-24, 1e4, 60), -1.0);
}

TEST(Roots, BrentFindsCubeRoot) {
  const double r = brent_root([](double x) { return x * x * x - 2.0; }, 0.0, 2.0, 1e-14);
  EXPECT_NEAR(r, std::cbrt(2.0), 1e-13);
  EXPECT_FALSE(first_root_in([](double x) { return x * x + 1; }, -1, 1, 10, 1e-12).has_value());
}

TEST(Outcomes, SolverFailureFromCvodeItself) {
  const auto loop = pm_loop();
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  o.rtol = 1e-30;  // below unit roundoff: CVODE refuses ("too much accuracy requested")
  o.atol = 1e-40;
  const RunResult r = integ.run_displacement(*loop, 1e-3, o);
  EXPECT_EQ(r.outcome, Outcome::solver_failure);
  EXPECT_NE(r.message.find("CV_"), std::string::npos) << r.message;
  // The integrator stays usable afterwards.
  EXPECT_EQ(integ.run_displacement(*loop, 0.5e-3, IntegratorOptions{}).outcome, Outcome::converged);
}

// A failing CVODE set-up call is one solver_failure with the call's name, CVODE's flag and
// its message, not an exception (CVodeSVtolerances refuses rtol < 0, CVodeSetMaxStep a
// negative step bound: CVODE's documented CV_ILL_INPUT cases); the Integrator recovers.
TEST(Outcomes, FailingCvodeSetupCallIsOneSolverFailure) {
  const auto loop = pm_loop();
  Integrator integ;
  IntegratorOptions adams;
  adams.method = Method::adams;
  ASSERT_EQ(integ.run_displacement(*loop, 0.5e-3, adams).outcome, Outcome::converged);
  IntegratorOptions bad_rtol = adams;
  bad_rtol.rtol = -1.0;
  RunResult r;
  EXPECT_NO_THROW(r = integ.run_displacement(*loop, 1e-3, bad_rtol));  // re-initialisation
  EXPECT_EQ(r.outcome, Outcome::solver_failure);
  EXPECT_NE(r.message.find("CVodeSVtolerances"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("CV_ILL_INPUT"), std::string::npos) << r.message;
  Integrator fresh;
  IntegratorOptions bad_step = adams;
  bad_step.max_step_s = -1.0;
  EXPECT_NO_THROW(r = fresh.run_displacement(*loop, 1e-3, bad_step));  // creation
  EXPECT_EQ(r.outcome, Outcome::solver_failure);
  EXPECT_NE(r.message.find("CVodeSetMaxStep"), std::string::npos) << r.message;
  // Both recover. An ROA' search refuses the bad options before its first run
  // (IntegratorOptions::IsValid) instead of counting a solver_failure per run.
  EXPECT_EQ(integ.run_displacement(*loop, 0.5e-3, adams).outcome, Outcome::converged);
  EXPECT_EQ(fresh.run_displacement(*loop, 0.5e-3, adams).outcome, Outcome::converged);
  RoaOptions ro;
  ro.check_interval = false;
  EXPECT_EQ(roasweep::testing::error_of([&] { find_roa(*loop, integ, bad_rtol, ro); }),
            "IntegratorOptions::rtol = -1 is out of range; allowed [1e-14, 0.1]");
}
