// Trustworthy ROA' at the engine level: boundary provenance (decided-by, extrapolation,
// horizon_limited), the extension of undecided runs, the sensitivity re-bisection and the
// settling-norm readings, on test loops with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "engine/roots.h"
#include "engine/tuning.h"
#include "models/em1d.h"
#include "models/em_lead.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

namespace {

// ẋ = x³ − x along the line x0 = d: the origin attracts exactly (−1, 1) and every |d| > 1
// blows up (real instability). Analytic solution: x(t)² = 1/(1 + (1/d² − 1) e^{2t}).
// Converged: |x| < 1/2 (invariant: ẋ points inward for |x| < 1). Diverged: |x| > bound.
class CubicEscapeLoop final : public ClosedLoop {
 public:
  explicit CubicEscapeLoop(double bound = 2.0) : bound_(bound) {
    events_ = {EventSpec{"|x| > bound", EventSpec::Action::stop, Outcome::diverged, +1, -1}};
  }
  int dim() const override { return 1; }
  void rhs(const double* x, double* dx) const override { dx[0] = x[0] * x[0] * x[0] - x[0]; }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override {
    g[0] = std::abs(x[0]) - bound_;
  }
  bool converged(const double* x) const override { return std::abs(x[0]) < 0.5; }
  std::string describe_convergence() const override { return "|x| < 1/2"; }
  void initial_state(double d, double* x) const override { x[0] = d; }
  double stiffness_hint() const override { return 1.0; }

 private:
  double bound_;
  std::vector<EventSpec> events_;
};

RoaOptions cubic_roa_options() {
  RoaOptions ro;
  ro.extend_undecided = false;  // the horizon decides (the tests that extend say so)
  ro.tol = 1e-4;
  ro.scan_step = 0.07;  // not a divisor of 1: d = 1 itself (the unstable equilibrium, a
                        // run that stays there until the horizon) is never simulated
  ro.scan_max = 3.0;
  return ro;
}

// The displacement below which a run of the cubic loop reaches |x| = 1/2 within T:
// (1/d² − 1) e^{2T} = 3 (from the analytic solution).
double cubic_converges_within(double T) { return 1.0 / std::sqrt(1.0 + 3.0 * std::exp(-2.0 * T)); }

// ------------------------------------------------------------------- settling readings --

// ẋ1 = −(x1 − 1), ẋ2 = −2(x2 − 5) + 2(x1 − 1) with equilibrium (1, 5), line along x1:
// from (1 + d, 5): x1 − 1 = d e^{−t}, x2 − 5 = 2d(e^{−t} − e^{−2t}).
class TwoStateLoop final : public ClosedLoop {
 public:
  int dim() const override { return 2; }
  void rhs(const double* x, double* dx) const override {
    dx[0] = -(x[0] - 1.0);
    dx[1] = -2.0 * (x[1] - 5.0) + 2.0 * (x[0] - 1.0);
  }
  std::span<const EventSpec> events() const override { return {}; }
  void event_functions(const double*, double*) const override {}
  bool converged(const double* x) const override {
    return std::hypot(x[0] - 1.0, x[1] - 5.0) < 1e-3;
  }
  std::string describe_convergence() const override { return "|x - x_e| < 1e-3"; }
  void initial_state(double d, double* x) const override {
    x[0] = 1.0 + d;
    x[1] = 5.0;
  }
  void equilibrium_state(double* x) const override {
    x[0] = 1.0;
    x[1] = 5.0;
  }
  double stiffness_hint() const override { return 2.0; }
};

}  // namespace

// ------------------------------------------------------------------ boundary evidence --

// Source: the analytic ROA (−1, 1) of ẋ = x³ − x. With a 10 s horizon every d < 1 − 1e−9
// converges in time and every d > 1 + 2e−9 reaches the bound, so the boundary is decided by
// the instability (diverged), within the tolerance of 1.
TEST(BoundaryEvidence, RealInstabilityDecidesTheBoundary) {
  CubicEscapeLoop loop;
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  o.rtol = 1e-10;  // d is within 1e-4 of the unstable point x = 1, where an error grows
  o.atol = 1e-13;  // as e^{2t} ≈ 1e4 before the bound is reached: tight tolerances
  const RoaOptions ro = cubic_roa_options();
  const RoaResult r = find_roa(loop, integ, o, ro);
  for (const RoaSide* s : {&r.low, &r.high}) {
    EXPECT_NEAR(s->boundary, 1.0, ro.tol);
    ASSERT_TRUE(s->decided.has_value());
    EXPECT_EQ(s->decided->outcome, Outcome::diverged);
    EXPECT_GT(s->decided->displacement, s->boundary);
    EXPECT_LE(s->decided->displacement, s->boundary + ro.tol);
    // Time to reach |x| = 2 from d: ½ ln(0.75/(1 − 1/d²)), finite and below the horizon.
    const double d = s->decided->displacement;
    EXPECT_NEAR(s->decided->t_end_s, 0.5 * std::log(0.75 / (1.0 - 1.0 / (d * d))), 1e-2);
    EXPECT_FALSE(s->horizon_limited);
    EXPECT_FALSE(s->decided->left_valid_range);  // the loop has no valid-range marks
    EXPECT_FALSE(s->inside_left_valid_range);
  }
}

// Source: analytic. With a 1 s horizon, d converges in time only below
// 1/sqrt(1 + 3e^{−2}) = 0.8435 and diverges in time only above 1.055: the boundary is
// 0.8435, decided by undecided runs, i.e. by the horizon. Extending undecided runs
// (4×, 16× → 16 s) restores the instability's boundary 1 (up to 1 − 3e−14... to tol).
TEST(BoundaryEvidence, HorizonLimitedWhenUndecidedRunsDecide) {
  CubicEscapeLoop loop;
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  o.horizon_s = 1.0;
  RoaOptions ro = cubic_roa_options();
  const RoaResult r = find_roa(loop, integ, o, ro);
  EXPECT_NEAR(r.high.boundary, cubic_converges_within(1.0), ro.tol);
  ASSERT_TRUE(r.high.decided.has_value());
  EXPECT_EQ(r.high.decided->outcome, Outcome::undecided);
  EXPECT_DOUBLE_EQ(r.high.decided->t_end_s, 1.0);
  EXPECT_TRUE(r.high.horizon_limited);
  EXPECT_TRUE(r.horizon_limited());
  EXPECT_EQ(r.high.extended, 0);

  ro.extend_undecided = true;
  const RoaResult e = find_roa(loop, integ, o, ro);
  EXPECT_NEAR(e.high.boundary, 1.0, ro.tol);
  ASSERT_TRUE(e.high.decided.has_value());
  EXPECT_EQ(e.high.decided->outcome, Outcome::diverged);
  EXPECT_FALSE(e.high.horizon_limited);
  EXPECT_GT(e.high.extended, 0);
  EXPECT_DOUBLE_EQ(e.high.decided->horizon_s, 16.0);  // the cap: 4² × 1 s
  EXPECT_EQ(e.simulations(), e.counts.total());       // one Outcome per initial state
  EXPECT_LE(e.high.extended, e.high.simulations);     // an extended run is one of the side's runs
}

// An extended run equals a plain run with the longer horizon (it starts again from x0).
TEST(BoundaryEvidence, ExtendedRunEqualsRunWithTheLongerHorizon) {
  CubicEscapeLoop loop;
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  o.horizon_s = 1.0;
  RoaOptions ro = cubic_roa_options();
  ro.extend_undecided = true;
  ro.extend_max = 1;  // 4 s
  const RoaResult e = find_roa(loop, integ, o, ro);
  IntegratorOptions o4 = o;
  o4.horizon_s = 4.0;
  RoaOptions plain = cubic_roa_options();
  const RoaResult r4 = find_roa(loop, integ, o4, plain);
  EXPECT_DOUBLE_EQ(e.high.boundary, r4.high.boundary);
  EXPECT_NEAR(r4.high.boundary, cubic_converges_within(4.0), ro.tol);
}

// ----------------------------------------------------------------------- sensitivity --

// Source: analytic (as above). A boundary decided by a real instability does not move when
// the horizon doubles, the tolerances shrink 100-fold or the divergence bound (a model
// threshold) moves by ±20 %: spread 0 to the tolerance.
TEST(Sensitivity, SpreadIsZeroForARealInstability) {
  CubicEscapeLoop loop;
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  const RoaOptions ro = cubic_roa_options();
  const RoaResult nominal = find_roa(loop, integ, o, ro);
  std::vector<Perturbation> ps = solver_perturbations(o);
  ps.push_back({"bound x0.8", std::make_shared<CubicEscapeLoop>(1.6), o});
  ps.push_back({"bound x1.2", std::make_shared<CubicEscapeLoop>(2.4), o});
  const RoaSensitivity s = roa_sensitivity(loop, nominal, integ, o, ro, ps);
  ASSERT_EQ(s.perturbations.size(), 4u);
  EXPECT_EQ(s.perturbations[0].name, "horizon x2");
  EXPECT_EQ(s.perturbations[1].name, "tolerances /100");
  EXPECT_LE(s.low_spread, ro.tol);
  EXPECT_LE(s.high_spread, ro.tol);
  EXPECT_FALSE(s.assumption_sensitive);
  for (const PerturbedRoa& p : s.perturbations) {
    EXPECT_NEAR(p.high.boundary, 1.0, ro.tol) << p.name;
    ASSERT_TRUE(p.high.decided.has_value()) << p.name;
    EXPECT_EQ(p.high.decided->outcome, Outcome::diverged) << p.name;
  }
}

// Source: analytic. With a 1 s horizon the boundary 0.8435 belongs to the horizon; doubling
// it moves the boundary to 1/sqrt(1 + 3e^{−4}) = 0.9738: spread 0.130, flagged.
TEST(Sensitivity, HorizonDecidedBoundaryIsFlagged) {
  CubicEscapeLoop loop;
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  o.horizon_s = 1.0;
  const RoaOptions ro = cubic_roa_options();
  const RoaResult nominal = find_roa(loop, integ, o, ro);
  const RoaSensitivity s = roa_sensitivity(loop, nominal, integ, o, ro, solver_perturbations(o));
  const double expected = cubic_converges_within(2.0) - cubic_converges_within(1.0);
  EXPECT_NEAR(s.high_spread, expected, 2 * ro.tol);
  EXPECT_NEAR(s.low_spread, expected, 2 * ro.tol);
  EXPECT_TRUE(s.high_sensitive);
  EXPECT_TRUE(s.assumption_sensitive);
  EXPECT_NEAR(s.perturbations[0].high.boundary, cubic_converges_within(2.0), ro.tol);
}

// Source: the analytic solution above. position: |x1 − 1| = d e^{−t} falls below 2 % at
// t = ln 50 = 3.912 s. state_si: ‖x − x_e‖ = d sqrt(e^{−2t} + 4(e^{−t} − e^{−2t})²) falls
// below 0.02 d at the root of that expression (Brent).
TEST(SettlingNorm, BothReadingsMatchTheAnalyticSolution) {
  TwoStateLoop loop;
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  o.rtol = 1e-9;
  o.atol = 1e-12;
  SettlingOptions so;
  so.x0 = 0.1;
  so.horizon_s = 10.0;
  so.norm = SettlingNorm::position;
  EXPECT_NEAR(settling_time(loop, integ, o, so), std::log(50.0), 1.5e-3);
  so.norm = SettlingNorm::state_si;
  const double t_si = brent_root(
      [](double t) {
        const double a = std::exp(-t), b = std::exp(-2 * t);
        return std::sqrt(b + 4.0 * (a - b) * (a - b)) - 0.02;
      },
      3.0, 8.0, 1e-10);
  EXPECT_NEAR(settling_time(loop, integ, o, so), t_si, 1.5e-3);
  EXPECT_GT(t_si, std::log(50.0) + 0.5);  // the readings differ here by more than the sampling
  EXPECT_EQ(SettlingOptions{}.norm, SettlingNorm::state_si);  // one default for all models
}

// On a line state only the position is displaced, so the full-state deviation starts equal
// to the position's and is never smaller: T(state_si) ≥ T(position), for every model.
TEST(SettlingNorm, FullStateReadingIsNeverShorterOnEveryModel) {
  static FileDataSource data;
  for (const char* name : {"pm_levitation", "em1d", "em2d-vertical", "ce152"}) {
    const ModelSpec& spec = find_model(name);
    const auto sys = spec.build(default_params(spec), data);
    const double tuning = spec.tuning ? spec.tuning->default_fixed : 0.0;
    const auto loop = sys->close(tuning);
    Integrator integ;
    IntegratorOptions o;
    SettlingOptions so;
    so.norm = SettlingNorm::position;
    const double tp = settling_time(*loop, integ, o, so);
    so.norm = SettlingNorm::state_si;
    const double ts = settling_time(*loop, integ, o, so);
    ASSERT_TRUE(std::isfinite(tp)) << name;
    EXPECT_GE(ts, tp) << name;
  }
}
