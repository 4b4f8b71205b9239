// The design search (engine/design.h; docs/design.md) on a test-only loop whose ROA' and
// settling time are known in closed form (below), so the constrained optimum is too; thread-count
// independence; the Halton points as radical inverses.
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
#include "test_support.h"

namespace roasweep {

namespace {

// ẋ = −λ x (1 + x/r_L)(1 − x/r_H): equilibria −r_L, 0, r_H; every x in (−r_L, r_H) goes to
// 0 and every x outside runs away (finite-time blow-up, stopped at |x| = 50 as diverged), so
// ROA' = [−r_L, r_H] exactly. The linearisation at 0 is ẋ = −λx: from x0 = 1e-4 (where the
// quadratic terms are below 1e-4 relative) the 2 % settling time is ln(50)/λ.
// Design coordinates z = (λ, c): r_L = 3 − λ/2 (a faster loop loses the lower side),
// r_H = 1.2 − (c − 0.3)². With T_s = 1 s the constraint is λ ≥ ln 50, r_L ≤ 3 − ln(50)/2 =
// 1.0440 < max r_H = 1.2, so P* = 3 − ln(50)/2 at λ* = ln 50, for every |c − 0.3| ≤ 0.395.
class CubicLoop final : public ClosedLoop {
 public:
  CubicLoop(double lambda, double r_low, double r_high) : l_(lambda), rl_(r_low), rh_(r_high) {
    events_ = {{"|x| > 50", EventSpec::Action::stop, Outcome::diverged, +1, -1}};
  }
  int dim() const override { return 1; }
  void rhs(const double* x, double* dx) const override { dx[0] = -l_ * x[0] * (1 + x[0] / rl_) * (1 - x[0] / rh_); }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override { g[0] = std::abs(x[0]) - 50; }
  bool converged(const double* x) const override { return std::abs(x[0]) < 1e-5; }
  std::string describe_convergence() const override { return "|x| < 1e-5"; }
  void initial_state(double d, double* x0) const override { x0[0] = d; }
  double stiffness_hint() const override { return l_; }

 private:
  double l_, rl_, rh_;
  std::vector<EventSpec> events_;
};

DesignProblem cubic_problem() {
  DesignProblem pb;
  pb.names = {"lambda", "c"};
  pb.lo = {1.0, -1.0};
  pb.hi = {6.0, 1.5};
  pb.start = {5.0, 0.0};  // P = min(0.5, 1.11) = 0.5
  pb.make = [](const std::vector<double>& z) -> std::shared_ptr<const ClosedLoop> {
    const double rl = 3 - z[0] / 2, rh = 1.2 - (z[1] - 0.3) * (z[1] - 0.3);
    if (!(rl > 0.05 && rh > 0.05)) throw std::runtime_error("no region");
    return std::make_shared<CubicLoop>(z[0], rl, rh);
  };
  return pb;
}

struct CubicSetup {
  IntegratorOptions iopt;
  RoaOptions ropt;
  TuningOptions topt;
  DesignOptions dopt;
  CubicSetup() {
    iopt.horizon_s = 20;
    ropt.tol = 1e-3;
    ropt.scan_step = 0.05;
    ropt.scan_max = 5;
    ropt.check_interval = false;
    topt.settling_max_s = 1.0;
    dopt.global_points = 16;
    dopt.initial_step = 0.1;  // of the box widths 5 and 2.5
    dopt.min_step = 0.001;    // λ to 0.005
  }
};

TEST(DesignTest, ConstructedLoopOptimumInClosedForm) {
  const CubicSetup s;
  const DesignResult r = optimize_design(cubic_problem(), s.iopt, s.ropt, s.topt, s.dopt);
  const double lambda_star = std::log(50.0), p_star = 3 - lambda_star / 2;
  ASSERT_TRUE(r.start_feasible);
  EXPECT_NEAR(r.evaluations.front().payoff, 0.5, s.ropt.tol);  // the start, r_L = 0.5
  ASSERT_TRUE(r.best.feasible);
  // λ within the last compass step (plus the 1 ms settling sampling: ~0.02 in λ) above λ*;
  // P below P* by at most half of that, and never above it by more than the tolerance.
  EXPECT_GE(r.z[0], lambda_star - 0.02);
  EXPECT_LE(r.z[0], lambda_star + 0.04);
  EXPECT_LE(r.best.payoff, p_star + s.ropt.tol);
  EXPECT_GE(r.best.payoff, p_star - 0.02 - s.ropt.tol);
  EXPECT_LE(std::abs(r.z[1] - 0.3), 0.395 + 1e-9);
  EXPECT_GE(r.best.settling_s, 0.0);
  EXPECT_LE(r.best.settling_s, s.topt.settling_max_s);
  // The history: the best P of a search never decreases from round to round (each restart
  // is a search of its own, from its own incumbent), and the first local search starts from
  // the best of the start and the global stage.
  for (std::size_t i = 1; i < r.rounds.size(); ++i) {
    if (r.rounds[i].stage == r.rounds[i - 1].stage || r.rounds[i].stage == "local") {
      EXPECT_GE(r.rounds[i].best_payoff, r.rounds[i - 1].best_payoff) << i;
    }
  }
  EXPECT_EQ(r.rounds[1].stage, "global");
}

TEST(DesignTest, SameResultForAnyThreadCount) {
  CubicSetup s;
  s.dopt.threads = 1;
  const DesignResult a = optimize_design(cubic_problem(), s.iopt, s.ropt, s.topt, s.dopt);
  s.dopt.threads = 2;
  const DesignResult b = optimize_design(cubic_problem(), s.iopt, s.ropt, s.topt, s.dopt);
  s.dopt.threads = 3;
  const DesignResult c = optimize_design(cubic_problem(), s.iopt, s.ropt, s.topt, s.dopt);
  for (const DesignResult* o : {&b, &c}) {
    ASSERT_EQ(a.evaluations.size(), o->evaluations.size());
    for (std::size_t i = 0; i < a.evaluations.size(); ++i) {
      EXPECT_EQ(a.evaluations[i].z, o->evaluations[i].z) << i;
      EXPECT_EQ(a.evaluations[i].payoff, o->evaluations[i].payoff) << i;
      EXPECT_EQ(a.evaluations[i].settling_s, o->evaluations[i].settling_s) << i;
      EXPECT_EQ(a.evaluations[i].simulations, o->evaluations[i].simulations) << i;
    }
    EXPECT_EQ(a.z, o->z);
    EXPECT_EQ(a.counts.total(), o->counts.total());
  }
}

TEST(DesignTest, HaltonPointsAreTheRadicalInverses) {
  // Van der Corput in base 2 and 3: 1 -> 1/2, 1/3; 2 -> 1/4, 2/3; 5 -> 5/8, 7/9.
  EXPECT_EQ(halton_point(1, 2), (std::vector<double>{0.5, 1.0 / 3}));
  EXPECT_EQ(halton_point(2, 2), (std::vector<double>{0.25, 2.0 / 3}));
  const std::vector<double> p = halton_point(5, 2);
  EXPECT_DOUBLE_EQ(p[0], 5.0 / 8);
  EXPECT_DOUBLE_EQ(p[1], 7.0 / 9);
}

}  // namespace
}  // namespace roasweep
