// Trustworthy ROA' of seed 000: its stop criteria with a physical meaning (a ball that provably
// cannot return, a slow ball far away that does return, the servo's stroke end stops), what
// decides each boundary, and the sensitivity of its ROA'.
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

// -------------------------------------------------- seed 000: stop criteria with a meaning --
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
// ball would reach a 150 mm distance cut (escape_distance).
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
// A 150 mm distance cut (escape_distance) calls this run escaped; the run also leaves the field data range.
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
  cut.escape_distance_m = 0.15;  // the distance-cut reading (docs/paper_readings.md)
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
// (1.336 / 1.508 mm, README table; the same with the physical criteria and with a 150 mm cut).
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

// Corn syrup, β = 1e-9 with a 150 mm escape cut (escape_distance): x_L is decided by the cut, so
// doubling it moves x_L by millimetres: flagged.
TEST(PmSensitivity, CornSyrupWithA150mmEscapeCutIsFlagged) {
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
