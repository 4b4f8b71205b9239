// Issue 12 ("Trustworthy ROA'"), engine and model level: mark and reset events of the
// integrator, boundary provenance (decided-by, extrapolation, horizon_limited), the
// extension of undecided runs, the sensitivity re-bisection, the settling-norm readings, and
// seed 000's stop criteria with a physical meaning (a ball that provably cannot return, a
// slow ball far away that does return, the servo's stroke end stops).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/integrator.h"

using namespace roasweep;

namespace {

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

}  // namespace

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
