// What the events at a root do (engine/run_recorder.h, on both integrators): stop events end
// a run on their surface with their Outcome (also when the start is already beyond one),
// restart events at the saturation corners of seed 000 change no result, marks record
// leaving the valid range and continue, resets apply an impact map and restart. Sources of
// the expected values: closed-form free fall and impact (the falling ball below), the event
// surfaces themselves (a located stop has g = 0), CVODE Adams as the reference of DOPRI5,
// and the ROA' without restarts, within the bisection tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "test_support.h"

namespace roasweep {
namespace {

using roasweep::testing::full_horizon;
using roasweep::testing::pm_loop;
using roasweep::testing::pm_plant;
using roasweep::testing::with_method;

// ẋ = v, v̇ = −g_acc: a ball in free fall. Events: a mark when x rises above `mark_at`, and
// (optionally) an impact at x = 0 that reverses v with restitution e.
class FallingBall final : public ClosedLoop {
 public:
  FallingBall(double g_acc, double mark_at, double restitution)
      : g_(g_acc), mark_(mark_at), e_(restitution) {
    using A = EventSpec::Action;
    events_ = {EventSpec{"x > mark", A::mark, Outcome::diverged, +1, -1},
               EventSpec{"floor x = 0", A::reset, Outcome::diverged, -1}};
  }
  int dim() const override { return 2; }
  void rhs(const double* x, double* dx) const override {
    dx[0] = x[1];
    dx[1] = -g_;
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override {
    g[0] = x[0] - mark_;
    g[1] = x[0];
  }
  void reset_state(int i, double* x) const override {
    if (i == 1) {
      x[0] = 0.0;
      x[1] = -e_ * x[1];
    }
  }
  bool converged(const double*) const override { return false; }
  std::string describe_convergence() const override { return "never"; }
  void initial_state(double d, double* x) const override {
    x[0] = d;
    x[1] = 0.0;
  }
  double stiffness_hint() const override { return 1.0; }

 private:
  double g_, mark_, e_;
  std::vector<EventSpec> events_;
};

// Seed 000 at its defaults (β = 1e-6): the plant's own construction.
std::shared_ptr<const pm::PmClosedLoop> default_loop() {
  const pm::Plant plant = pm_plant(pm::Params{});
  return std::make_shared<pm::PmClosedLoop>(plant, pm::lqr_gains(plant.a1, plant.sigma, plant.p, 1e-6).K);
}

// ---------------------------------------------------------------------- stop events --

// A displacement that starts beyond a stop surface (EventSpec::inside) ends at t = 0 with
// that surface's Outcome instead of integrating from an invalid state: 30 mm towards the
// magnet puts the ball at w = 5.3 mm, below the 10 mm capture distance.
TEST(IntegratorEvents, StartBeyondStopSurfaceEndsAtOnce) {
  const auto loop = default_loop();
  Integrator integ;
  const RunResult r = integ.run_displacement(*loop, -30e-3, IntegratorOptions{});
  EXPECT_EQ(r.outcome, Outcome::captured);
  EXPECT_EQ(r.t_end, 0.0);
  EXPECT_EQ(r.steps, 0);
  EXPECT_NE(r.event.find("initial state"), std::string::npos) << r.event;
}

// Stop events end the run on the surface (g = 0 to the root tolerance), at CVODE's time.
TEST(IntegratorEvents, Dopri5StopsOnTheSurfaceAtCvodesTime) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator a, d;
  for (double x0 : {-3e-3, 3e-3}) {
    const RunResult ra = a.run_displacement(*loop, x0, with_method(Method::adams));
    const RunResult rd = d.run_displacement(*loop, x0, with_method(Method::dopri5));
    ASSERT_EQ(rd.outcome, ra.outcome);
    ASSERT_FALSE(rd.event.empty());
    EXPECT_NEAR(rd.t_end, ra.t_end, 1e-5) << x0;
    std::vector<double> g(loop->events().size());
    loop->event_functions(rd.x_end.data(), g.data());
    const std::size_t i = x0 < 0 ? 0 : 1;  // captured: g0 = w − 10 mm; escaped: g1 = w − 150 mm
    EXPECT_EQ(loop->events()[i].name, rd.event);
    EXPECT_NEAR(g[i], 0.0, 1e-9) << rd.event;
  }
}

// ------------------------------------------------------------------ restart events --

// Restarting at saturation corners must not change outcomes or the boundary (it only
// makes the corner exact); the ROA' with and without restarts agrees to the tolerance.
TEST(IntegratorEvents, SaturationRestartsAgreeWithPlainIntegration) {
  const auto loop = default_loop();
  Integrator integ;
  IntegratorOptions with, without;
  without.use_restart_events = false;
  with.rtol = without.rtol = 1e-8;
  with.atol = without.atol = 1e-12;
  RoaOptions ro;
  ro.check_interval = false;
  const RoaResult a = find_roa(*loop, integ, with, ro);
  const RoaResult b = find_roa(*loop, integ, without, ro);
  EXPECT_NEAR(a.low.boundary, b.low.boundary, 2 * ro.tol);
  EXPECT_NEAR(a.high.boundary, b.high.boundary, 2 * ro.tol);
  const RunResult r = integ.run_displacement(*loop, 1.2e-3, with);
  EXPECT_GT(r.restarts, 0);  // 1.2 mm saturates the servo
}

// Restart events: a saturating run crosses as many saturation corners on both paths; with
// restarts off it counts none and still agrees.
TEST(IntegratorEvents, Dopri5RestartsAtTheSaturationCornersAsCvodeDoes) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator a, d;
  for (double x0 : {1.2e-3, -1.2e-3}) {
    const RunResult ra = a.run_displacement(*loop, x0, full_horizon(with_method(Method::adams)));
    const RunResult rd = d.run_displacement(*loop, x0, full_horizon(with_method(Method::dopri5)));
    EXPECT_GT(ra.restarts, 0) << x0;
    EXPECT_EQ(rd.restarts, ra.restarts) << x0;
    IntegratorOptions off = full_horizon(with_method(Method::dopri5));
    off.use_restart_events = false;
    const RunResult ro = d.run_displacement(*loop, x0, off);
    EXPECT_EQ(ro.restarts, 0);
    EXPECT_EQ(ro.outcome, rd.outcome);
    // After 5 s both sit at the equilibrium to far below the absolute tolerance.
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(ro.x_end[i], rd.x_end[i], 1e-9) << i;
  }
}

// ------------------------------------------------------------- marks and resets --

// Source: free fall from rest at height h under g: x(t) = h − g t²/2, so a mark at 0.5 is
// crossed only when h > 0.5 (start above it: marked at t = 0).
TEST(IntegratorEvents, MarkRecordsLeavingTheValidRangeAndContinues) {
  FallingBall ball(1.0, 0.5, 0.5);
  Integrator integ;
  IntegratorOptions o;
  o.horizon_s = 0.5;
  o.method = Method::adams;
  const RunResult below = integ.run_displacement(ball, 0.4, o);
  EXPECT_FALSE(below.left_valid_range);
  EXPECT_EQ(below.outcome, Outcome::undecided);
  const RunResult above = integ.run_displacement(ball, 0.6, o);
  EXPECT_TRUE(above.left_valid_range);
  EXPECT_NE(above.valid_range_event.find("initial state"), std::string::npos)
      << above.valid_range_event;
  EXPECT_EQ(above.outcome, Outcome::undecided);  // a mark never ends the run
  EXPECT_NEAR(above.t_end, 0.5, 1e-12);
}

// Source: a ball dropped from h = 1 (g = 1) hits the floor at t1 = √2 with speed √2; with
// restitution e = 0.5 it leaves at √2/2 and reaches its apex 0.25 at t1 + √2/2.
TEST(IntegratorEvents, ResetAppliesTheImpactMapAndRestarts) {
  FallingBall ball(1.0, 10.0, 0.5);
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  o.horizon_s = std::sqrt(2.0) * 1.5;
  const RunResult r = integ.run_displacement(ball, 1.0, o);
  ASSERT_EQ(r.outcome, Outcome::undecided);
  EXPECT_EQ(r.restarts, 1);
  EXPECT_NEAR(r.x_end[0], 0.25, 1e-8);
  EXPECT_NEAR(r.x_end[1], 0.0, 1e-8);
  // With restarts at kinks switched off the impact still applies (it changes the state).
  o.use_restart_events = false;
  const RunResult r2 = integ.run_displacement(ball, 1.0, o);
  EXPECT_NEAR(r2.x_end[0], 0.25, 1e-8);
}

// A mark whose root function is exactly 0 at the root while the state hardly moves over
// CVODE's look-ahead (corn syrup at 2.5 Pa s, β = 1.6e-10, stroke 50 mm, x0 = −20.25 mm:
// w crosses the 15 mm edge of the field data at t = 1.7 ms): without the integrator's
// restart this run ended as a solver failure ("root found at and very near t").
TEST(IntegratorEvents, MarkWithAnExactlyZeroRootIsNotASolverFailure) {
  pm::Params p;
  p.viscosity_pa_s = 2.5;
  p.stroke_m = 0.05;
  const pm::Plant plant = pm_plant(p);
  const pm::PmClosedLoop loop(plant, pm::lqr_gains(plant.a1, plant.sigma, plant.p, 1.6e-10).K);
  Integrator integ;
  IntegratorOptions o;
  o.horizon_s = 160.0;
  const RunResult r = integ.run_displacement(loop, -20.25e-3, o);
  EXPECT_NE(r.outcome, Outcome::solver_failure) << r.message;
  EXPECT_TRUE(r.left_valid_range);
}

}  // namespace
}  // namespace roasweep
