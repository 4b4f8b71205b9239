// Trustworthy ROA', engine and model level: boundary provenance (decided-by, extrapolation,
// horizon_limited), the extension of undecided runs, the sensitivity re-bisection, the
// settling-norm readings, and seed 000's stop criteria with a physical meaning (a ball that provably cannot return, a
// slow ball far away that does return, the servo's stroke end stops).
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

// ------------------------------------------------------------------- settling readings --

namespace {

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

// -------------------------------------------------- seed 000: stop criteria with a meaning --

namespace {

std::shared_ptr<const pm::PmClosedLoop> pm_loop(pm::Params p, double beta) {
  const pm::Plant plant = pm_plant(p);
  return std::make_shared<pm::PmClosedLoop>(plant, pm::lqr_gains(plant.a1, plant.sigma, plant.p, beta).K);
}

pm::Params medium(double viscosity_pa_s) {
  pm::Params p;
  p.viscosity_pa_s = viscosity_pa_s;
  return p;
}

constexpr double kSoybean = 0.025, kCornSyrup = 1.3806;  // Pa s (data/media.csv)

}  // namespace

// The thresholds of the escape criteria, checked against the fitted force itself: beyond
// w_S the force is below g − σS (the terminal speed exceeds S), beyond w_g below g; both
// start at the crossing (to 0.01 mm). Corn syrup: σS = 260 m/s² > g, no w_S at all.
TEST(PmStopCriteria, EscapeThresholdsBoundTheFittedForce) {
  for (double visc : {0.0, kSoybean}) {
    const auto loop = pm_loop(medium(visc), 1e-6);
    const pm::Plant& pl = loop->plant();
    const double c = pl.p.g_m_per_s2 - pl.sigma * pl.p.slew_rate_m_per_s;
    const double wS = loop->escape_speed_distance();
    ASSERT_TRUE(std::isfinite(wS)) << visc;
    for (double w = wS; w < 1.0; w *= 1.01) EXPECT_LT(pl.magnet->accel(w), c) << w;
    EXPECT_GT(pl.magnet->accel(wS - 2e-5), c);  // not certified far beyond the crossing
    const double wg = loop->reach_distance();
    for (double w = wg; w < 1.0; w *= 1.01) EXPECT_LT(pl.magnet->accel(w), pl.p.g_m_per_s2) << w;
    EXPECT_NEAR(wg, pl.d, 2e-5);  // F_m(d)/m = g
  }
  EXPECT_NEAR(pm_loop(medium(kSoybean), 1e-6)->escape_speed_distance(), 40.3456e-3, 1e-6);
  EXPECT_FALSE(std::isfinite(pm_loop(medium(kCornSyrup), 1e-9)->escape_speed_distance()));
}

// A ball that provably cannot return (soybean oil): 45 mm from the magnet (beyond
// w_S = 40.35 mm) and falling at 0.1 m/s > S. The criterion ends the run at once. The
// independent check: the same state without the criterion, integrated for 10 s, never
// comes back: w only grows and v_x stays above S, as the proof (docs/models.md) says.
TEST(PmStopCriteria, BallThatCannotReturnEndsEscaped) {
  const double beta = 1e-6;
  const auto loop = pm_loop(medium(kSoybean), beta);
  const double d = loop->plant().d;
  const double s0[4] = {45e-3 - d, 0.1, 0.0, 0.0};
  Integrator integ;
  IntegratorOptions o;
  const RunResult r = integ.run(*loop, s0, o);
  EXPECT_EQ(r.outcome, Outcome::escaped) << r.event;
  EXPECT_EQ(r.t_end, 0.0);
  EXPECT_NE(r.event.find("v_x > S"), std::string::npos) << r.event;

  pm::Params off = medium(kSoybean);
  off.physical_escape = false;
  const auto free_loop = pm_loop(off, beta);
  double w_prev = 0.0, vx_min = 1e9;
  bool monotone = true;
  SampleObserver obs;
  obs.dt = 1e-3;
  obs.on_sample = [&](double, const double* s) {
    const double w = s[0] - s[2] + d;
    monotone = monotone && w >= w_prev;
    w_prev = w;
    vx_min = std::min(vx_min, s[1]);
  };
  const RunResult f = integ.run(*free_loop, s0, o, &obs);
  EXPECT_NE(f.outcome, Outcome::converged);
  EXPECT_TRUE(monotone);
  EXPECT_GT(vx_min, loop->plant().p.slew_rate_m_per_s);
  EXPECT_GT(w_prev, 0.5);  // far away (terminal speed g/σ = 0.17 m/s) when the run ends
}

// A run from the ROA' line well beyond x_H (soybean oil, β = 1e-6: x_H = 4.19 mm; from
// 6 mm the servo is outrun) ends escaped by the criterion, within 40 ms, long before the
// ball would reach the old 150 mm cut.
TEST(PmStopCriteria, LineRunBeyondTheBoundaryEscapesByTheCriterion) {
  const auto loop = pm_loop(medium(kSoybean), 1e-6);
  Integrator integ;
  IntegratorOptions o;
  const RunResult r = integ.run_displacement(*loop, 6e-3, o);
  EXPECT_EQ(r.outcome, Outcome::escaped);
  EXPECT_GT(r.t_end, 0.0);
  EXPECT_LT(r.t_end, 0.04);
  const double w_end = r.x_end[0] - r.x_end[2] + loop->plant().d;
  EXPECT_GE(w_end, loop->escape_speed_distance() - 1e-9);
  EXPECT_GE(r.x_end[1], loop->plant().p.slew_rate_m_per_s * (1 - 1e-9));
}

// A slow ball 200 mm away that does return (corn syrup, β = 1e-9, x0 = −8 mm): the servo
// runs away from the ball to w > 200 mm while the ball moves at ≤ 3.1 mm/s (terminal
// speed g/σ = 3.08 mm/s ≪ S = 81.62 mm/s), then follows it back and the run converges.
// The old 150 mm cut called this run escaped; the run also leaves the field data range.
TEST(PmStopCriteria, SlowBallFarAwayReturns) {
  const auto loop = pm_loop(medium(kCornSyrup), 1e-9);
  const double d = loop->plant().d;
  Integrator integ;
  IntegratorOptions o;
  double w_max = 0.0, speed_max = 0.0;  // the ball's speed while w > 150 mm
  SampleObserver obs;
  obs.dt = 1e-3;
  obs.on_sample = [&](double, const double* s) {
    const double w = s[0] - s[2] + d;
    w_max = std::max(w_max, w);
    if (w > 0.15) speed_max = std::max(speed_max, std::abs(s[1]));
  };
  const RunResult r = integ.run_displacement(*loop, -8e-3, o, &obs);
  EXPECT_EQ(r.outcome, Outcome::converged) << r.event;
  EXPECT_GT(w_max, 0.2);
  EXPECT_LT(speed_max, 3.2e-3);  // g/σ = 9.806/3186 = 3.08 mm/s, and the magnet's pull
  EXPECT_TRUE(r.left_valid_range);

  pm::Params cut = medium(kCornSyrup);
  cut.escape_distance_m = 0.15;  // the old default
  const RunResult c = integ.run_displacement(*pm_loop(cut, 1e-9), -8e-3, o);
  EXPECT_EQ(c.outcome, Outcome::escaped);
  EXPECT_NE(c.event.find("distance cut"), std::string::npos) << c.event;
}

// Stroke end stops: the rod never passes ±stroke and rests (v_y = 0) while held; a ball
// out of the magnet's reach at the stroke end ends escaped. Independent check of the reach
// criterion: without it the ball only falls (x non-decreasing) for 10 s.
TEST(PmStopCriteria, StrokeEndStopsHoldTheServoAndBoundItsReach) {
  pm::Params p = medium(kSoybean);
  p.stroke_m = 1.5e-3;
  const auto loop = pm_loop(p, 1e-6);
  Integrator integ;
  IntegratorOptions o;
  double y_max = -1.0;
  long held = 0;
  SampleObserver obs;
  obs.dt = 1e-4;
  obs.on_sample = [&](double, const double* s) {
    y_max = std::max(y_max, s[2]);
    // On the stop (the model's 1 nm) and at rest (its 1e-6 S).
    if (s[2] >= p.stroke_m - 1e-9 && std::abs(s[3]) <= 1e-6 * p.slew_rate_m_per_s) ++held;
  };
  // x0 = 1 mm: unlimited, the servo would travel to 1.7 mm; here it rests on its +1.5 mm
  // stop for a while, and the ball still comes back.
  const RunResult r = integ.run_displacement(*loop, 1e-3, o, &obs);
  EXPECT_LE(y_max, p.stroke_m + 1e-9);
  EXPECT_GT(held, 100);  // > 10 ms on the stop
  EXPECT_GT(r.restarts, 0);
  EXPECT_EQ(r.outcome, Outcome::converged);

  // Stroke 1.2 mm: the ball, falling from 1 mm, passes x = stroke + (w_g − d) = 1.205 mm
  // while the magnet can come no closer: escaped (before the rod even reaches its stop).
  pm::Params short_stroke = p;
  short_stroke.stroke_m = 1.2e-3;
  const RunResult e1 = integ.run_displacement(*pm_loop(short_stroke, 1e-6), 1e-3, o);
  EXPECT_EQ(e1.outcome, Outcome::escaped);
  EXPECT_NE(e1.event.find("stroke end"), std::string::npos) << e1.event;
  EXPECT_GE(e1.x_end[0], short_stroke.stroke_m + (loop->reach_distance() - loop->plant().d) - 1e-9);

  // At rest beyond that distance: escaped at t = 0 ...
  const double s0[4] = {p.stroke_m + (loop->reach_distance() - loop->plant().d) + 0.5e-3, 0, 0, 0};
  const RunResult e = integ.run(*loop, s0, o);
  EXPECT_EQ(e.outcome, Outcome::escaped);
  EXPECT_EQ(e.t_end, 0.0);
  // ... and without the criterion the ball indeed only falls.
  p.physical_escape = false;
  double x_prev = -1.0;
  bool monotone = true;
  SampleObserver xo;
  xo.dt = 1e-3;
  xo.on_sample = [&](double, const double* s) {
    monotone = monotone && s[0] >= x_prev - 1e-12;
    x_prev = s[0];
  };
  const RunResult f = integ.run(*pm_loop(p, 1e-6), s0, o, &xo);
  EXPECT_NE(f.outcome, Outcome::converged);
  EXPECT_TRUE(monotone);
  EXPECT_GT(x_prev, s0[0] + 0.1);
}

// --------------------------------------------------- seed 000: decided-by on known cases --

// Vacuum, β = 1e-6: no drag, so the servo's slew rate is the real limit. x_L (ball
// displaced towards the magnet): the servo backs off and the ball then falls faster than
// the servo can follow (escaped); x_H: the servo chases the ball, overshoots and the ball
// is pulled into the magnet (captured, below the field data, 15 mm). Neither is
// horizon-limited and no run inside the interval leaves the field data. The boundaries are those of the seed's §IV reading
// (1.336 / 1.508 mm, README table; unchanged by the new criteria).
TEST(PmDecidedBy, VacuumIsDecidedByTheInstability) {
  const auto loop = pm_loop(medium(0.0), 1e-6);
  Integrator integ;
  IntegratorOptions o;
  const RoaOptions ro;
  const RoaResult r = find_roa(*loop, integ, o, ro);
  EXPECT_NEAR(r.low.boundary, 1.336e-3, 1e-5);
  EXPECT_NEAR(r.high.boundary, 1.508e-3, 1e-5);
  ASSERT_TRUE(r.low.decided && r.high.decided);
  EXPECT_EQ(r.low.decided->outcome, Outcome::escaped);
  EXPECT_NE(r.low.decided->event.find("v_x > S"), std::string::npos);
  EXPECT_FALSE(r.low.decided->left_valid_range);
  EXPECT_EQ(r.high.decided->outcome, Outcome::captured);
  EXPECT_TRUE(r.high.decided->left_valid_range);
  EXPECT_FALSE(r.horizon_limited());
  EXPECT_FALSE(r.low.inside_left_valid_range);
  EXPECT_FALSE(r.high.inside_left_valid_range);
  EXPECT_EQ(r.counts[Outcome::undecided], 0);
}

// Corn syrup, β = 1e-9, 10 s horizon: both boundaries are decided by undecided runs that
// left the field data (the servo runs beyond 50 mm): horizon_limited. With the undecided
// runs extended (up to 160 s) both sides are decided by capture instead, and move out.
TEST(PmDecidedBy, CornSyrupIsHorizonLimitedUntilExtended) {
  const auto loop = pm_loop(medium(kCornSyrup), 1e-9);
  Integrator integ;
  IntegratorOptions o;
  RoaOptions ro;
  ro.extend_undecided = false;
  const RoaResult r = find_roa(*loop, integ, o, ro);
  ASSERT_TRUE(r.low.decided && r.high.decided);
  EXPECT_EQ(r.low.decided->outcome, Outcome::undecided);
  EXPECT_EQ(r.high.decided->outcome, Outcome::undecided);
  EXPECT_TRUE(r.low.horizon_limited && r.high.horizon_limited);
  EXPECT_TRUE(r.low.decided->left_valid_range);
  EXPECT_TRUE(r.low.inside_left_valid_range);
  EXPECT_EQ(r.counts[Outcome::escaped], 0);  // no ball is faster than the servo here
  ro.extend_undecided = true;
  const RoaResult e = find_roa(*loop, integ, o, ro);
  ASSERT_TRUE(e.low.decided && e.high.decided);
  EXPECT_EQ(e.low.decided->outcome, Outcome::captured);
  EXPECT_EQ(e.high.decided->outcome, Outcome::captured);
  EXPECT_FALSE(e.horizon_limited());
  EXPECT_GT(e.low.boundary, r.low.boundary + 1e-3);
  EXPECT_GE(e.high.boundary, r.high.boundary);
}

// ---------------------------------------------------------- seed 000: sensitivity --

// Vacuum, β = 1e-6 (a real instability on both sides): no perturbation of the horizon,
// the tolerances, the capture distance (±20 %) or the servo travel bound (×2) moves a
// boundary beyond the tolerance.
TEST(PmSensitivity, VacuumBoundariesDoNotMove) {
  static FileDataSource data;
  const ModelSpec& spec = pm::spec();
  ParamValues v = default_params(spec);
  const auto loop = spec.build(v, data)->close(1e-6);
  Integrator integ;
  IntegratorOptions o;
  const RoaOptions ro;
  const RoaResult nominal = find_roa(*loop, integ, o, ro);
  std::vector<Perturbation> ps = solver_perturbations(o);
  for (auto& p : assumption_perturbations(spec, v, data, 1e-6, o)) ps.push_back(p);
  ASSERT_EQ(ps.size(), 5u);  // horizon, tolerances, capture x0.8, x1.2, travel x2 (no escape cut set)
  EXPECT_EQ(ps[2].name, "capture_distance x0.8");
  EXPECT_EQ(ps[4].name, "travel_limit x2");
  const RoaSensitivity s = roa_sensitivity(*loop, nominal, integ, o, ro, ps);
  EXPECT_LE(s.low_spread, ro.tol);
  EXPECT_LE(s.high_spread, ro.tol);
  EXPECT_FALSE(s.assumption_sensitive);
}

// Corn syrup, β = 1e-9 with the old 150 mm escape cut: x_L is decided by the cut, so
// doubling it moves x_L by millimetres: flagged.
TEST(PmSensitivity, CornSyrupWithTheOldCutIsFlagged) {
  static FileDataSource data;
  const ModelSpec& spec = pm::spec();
  ParamValues v = default_params(spec);
  v.set_text("medium", "corn_syrup");
  v.set_number("escape_distance", 0.15);
  const auto loop = spec.build(v, data)->close(1e-9);
  Integrator integ;
  IntegratorOptions o;
  const RoaOptions ro;
  const RoaResult nominal = find_roa(*loop, integ, o, ro);
  ASSERT_TRUE(nominal.low.decided.has_value());
  EXPECT_EQ(nominal.low.decided->outcome, Outcome::escaped);
  EXPECT_NEAR(nominal.low.boundary, 4.109e-3, 1e-5);  // the value without stop thresholds (README table)
  const auto ps = assumption_perturbations(spec, v, data, 1e-9, o);
  ASSERT_EQ(ps.size(), 4u);
  EXPECT_EQ(ps[2].name, "escape_distance x2");
  EXPECT_EQ(ps[3].name, "travel_limit x2");
  const RoaSensitivity s = roa_sensitivity(*loop, nominal, integ, o, ro, ps);
  EXPECT_GT(s.low_spread, 1e-3);
  EXPECT_TRUE(s.low_sensitive);
  EXPECT_TRUE(s.assumption_sensitive);
}
