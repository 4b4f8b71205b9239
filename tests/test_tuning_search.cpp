// The β search (engine/tuning.h, optimize_tuning): the classic and the fast optimiser on a
// constructed family of closed loops whose optimum is known in closed form, and on seed 000.
//
// Constructed loop (one state):  ẋ = −a(θ) x (1 − x/b_H(θ)) (1 + x/b_L(θ)).
// The equilibria −b_L < 0 < b_H bound the region of attraction of 0 exactly, so ROA' =
// [−b_L, b_H]. With b_L = 1 mm (1 + 0.5 log10(θ/1e-3)), b_H = 1.5 b_L, P(θ) = b_L(θ) rises
// with θ, while a(θ) = 4 (θ/0.05)^(−1/2) 1/s slows the loop down: the settling time from
// x0 = 0.1 mm to 2 % grows with θ, and the optimum sits on the constraint T(θ*) = T_s. The
// solution x(t) is known in closed form (separable ODE), so θ* follows from a root of
// T(θ) − T_s: that is the expected value. Tolerances: a search resolves P only to the
// bisection tolerance tol, so θ* only to tol / (dP/dlog θ) = 0.02 decades beyond its own
// log10_tol: θ* within 2 log10_tol + 0.02 decades of the optimum; P at most P* (θ* is
// feasible: the sampled settling time errs by < 1 ms, 0.001 decades) and at least P* − 2 tol.
#include "engine/roots.h"
#include "engine/tuning.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace roasweep {
namespace {

double b_low(double theta) { return 1e-3 * (1.0 + 0.5 * std::log10(theta / 1e-3)); }
double rate(double theta) { return 4.0 / std::sqrt(theta / 0.05); }

class BistableLoop final : public ClosedLoop {
 public:
  explicit BistableLoop(double theta) : a_(rate(theta)), bl_(b_low(theta)), bh_(1.5 * b_low(theta)) {
    events_ = {EventSpec{"|x| > 10 mm", EventSpec::Action::stop, Outcome::diverged, +1, -1}};
  }
  int dim() const override { return 1; }
  void rhs(const double* x, double* dx) const override {
    dx[0] = -a_ * x[0] * (1.0 - x[0] / bh_) * (1.0 + x[0] / bl_);
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override { g[0] = std::abs(x[0]) - 10e-3; }
  bool converged(const double* x) const override { return std::abs(x[0]) < 1e-6; }
  std::string describe_convergence() const override { return "|x| < 1 um"; }
  void initial_state(double d, double* x) const override { x[0] = d; }
  double stiffness_hint() const override { return a_; }

 private:
  double a_, bl_, bh_;
  std::vector<EventSpec> events_;
};

// Settling time of the closed-form solution from x0 to 2 % of x0 (x0 > 0, inside ROA').
// With u = x/b_H, v = x/b_L the ODE separates:  dt = −dx / (a x (1 − u)(1 + v)), and
// ∫ dx / (x (1 − x/B)(1 + x/C)) = ln|x| − B/(B + C) ln|1 − x/B| − C/(B + C) ln(1 + x/C).
double exact_settling(double theta, double x0) {
  const double a = rate(theta), C = b_low(theta), B = 1.5 * C;
  auto F = [&](double x) {
    return std::log(x) - B / (B + C) * std::log(1.0 - x / B) - C / (B + C) * std::log(1.0 + x / C);
  };
  return (F(x0) - F(0.02 * x0)) / a;
}

TuningOptions search_options(TuningSearch s) {
  TuningOptions t;
  t.search = s;
  t.lo = 1e-3;
  t.hi = 10.0;
  t.settling_max_s = 1.0;
  return t;
}

RoaOptions roa_options() {
  RoaOptions r;
  r.tol = 1e-5;
  r.scan_step = 2.5e-4;
  r.scan_max = 5e-3;
  return r;
}

TEST(TuningSearch, BothSearchesFindTheAnalyticOptimumOnTheConstraint) {
  const SettlingOptions so;
  const double lg_star = brent_root(
      [&](double lg) { return exact_settling(std::pow(10.0, lg), so.x0) - 1.0; }, -3.0, 1.0, 1e-10);
  const LoopFactory make = [](double th) { return std::make_shared<BistableLoop>(th); };
  const RoaOptions ro = roa_options();
  long sims[2] = {0, 0};
  for (TuningSearch s : {TuningSearch::classic, TuningSearch::fast}) {
    SCOPED_TRACE(s == TuningSearch::classic ? "classic" : "fast");
    const TuningOptions to = search_options(s);
    Integrator integ;
    const TuningResult r = optimize_tuning(make, integ, IntegratorOptions{}, ro, to);
    ASSERT_TRUE(r.feasible);
    EXPECT_NEAR(std::log10(r.theta), lg_star, 2 * to.log10_tol + 0.02);
    EXPECT_LE(r.settling_s, to.settling_max_s);
    const double p_star = b_low(std::pow(10.0, lg_star));
    EXPECT_LE(r.roa.payoff(), p_star + 5e-7);
    EXPECT_GE(r.roa.payoff(), p_star - 2 * ro.tol);
    EXPECT_NEAR(r.roa.high.boundary, 1.5 * b_low(r.theta), ro.tol);  // the x_H side, exact
    sims[s == TuningSearch::fast] = r.counts.total();
    // Deterministic: the same again on a used Integrator.
    const TuningResult again = optimize_tuning(make, integ, IntegratorOptions{}, ro, to);
    EXPECT_EQ(again.theta, r.theta);
    EXPECT_EQ(again.roa.low.boundary, r.roa.low.boundary);
    EXPECT_EQ(again.counts.total(), r.counts.total());
  }
  EXPECT_LT(2 * sims[1], sims[0]) << "fast " << sims[1] << ", classic " << sims[0];
}

// A warm start from a neighbour's answer (here: the cold optimum with θ* 10 % off, as from
// the next point of a sweep) finds the same optimum, within the tolerances above, with
// fewer simulations, whether the neighbour's θ* is feasible here (10 % lower) or not (10 %
// higher: only its payoff is used); a warm start outside [lo, hi] is ignored (the cold
// search, identically).
TEST(TuningSearch, WarmStartFindsTheSameOptimumWithFewerSimulations) {
  const SettlingOptions so;
  const double lg_star = brent_root(
      [&](double lg) { return exact_settling(std::pow(10.0, lg), so.x0) - 1.0; }, -3.0, 1.0, 1e-10);
  const LoopFactory make = [](double th) { return std::make_shared<BistableLoop>(th); };
  const RoaOptions ro = roa_options();
  const TuningOptions to = search_options(TuningSearch::fast);
  Integrator integ;
  const TuningResult cold = optimize_tuning(make, integ, IntegratorOptions{}, ro, to);
  for (double f : {1 / 1.1, 1.1}) {
    SCOPED_TRACE(f);
    const TuningWarmStart warm{cold.theta * f, cold.roa.low.boundary, cold.roa.high.boundary};
    const TuningResult w = optimize_tuning(make, integ, IntegratorOptions{}, ro, to, &warm);
    ASSERT_TRUE(w.feasible);
    EXPECT_NEAR(std::log10(w.theta), lg_star, 2 * to.log10_tol + 0.02);
    const double p_star = b_low(std::pow(10.0, lg_star));
    EXPECT_LE(w.roa.payoff(), p_star + 5e-7);
    EXPECT_GE(w.roa.payoff(), p_star - 2 * ro.tol);
    EXPECT_LT(w.counts.total(), cold.counts.total());
  }
  const TuningWarmStart outside{to.hi * 10, 1e-3, 1e-3};
  const TuningResult o = optimize_tuning(make, integ, IntegratorOptions{}, ro, to, &outside);
  EXPECT_EQ(o.theta, cold.theta);
  EXPECT_EQ(o.counts.total(), cold.counts.total());
}

// No θ meets T_s: both report the θ with the shortest settling time (the smallest here, as
// T grows with θ), flagged infeasible, with the plain ROA' there.
TEST(TuningSearch, InfeasibleEverywhereReportsTheShortestSettlingTime) {
  const LoopFactory make = [](double th) { return std::make_shared<BistableLoop>(th); };
  for (TuningSearch s : {TuningSearch::classic, TuningSearch::fast}) {
    TuningOptions to = search_options(s);
    to.settling_max_s = 0.05;
    Integrator integ;
    const TuningResult r = optimize_tuning(make, integ, IntegratorOptions{}, roa_options(), to);
    EXPECT_FALSE(r.feasible);
    EXPECT_EQ(r.theta, to.lo);
    EXPECT_NEAR(r.roa.low.boundary, b_low(to.lo), roa_options().tol);
  }
}

// Seed 000 at the paper's operating point (S = 81.62 mm/s, r = 0.5 mm): the fast search's
// P is within the bisection tolerance of the classic search's, with under 0.6 of its
// simulations (corn syrup, whose optimum sits on the settling constraint's edge, 0.58;
// vacuum 0.25; bench/README.md measures all 200 fig5 points).
TEST(TuningSearch, FastSearchMatchesTheClassicPayoffOnSeed000) {
  static const FileDataSource data;
  const ModelSpec& spec = find_model("pm_levitation");
  for (const char* medium : {"vacuum", "olive_oil", "corn_syrup"}) {
    SCOPED_TRACE(medium);
    ParamValues v = default_params(spec);
    v.set_text("medium", medium);
    const auto system = spec.build(v, data);
    const LoopFactory make = [&](double th) { return system->close(th); };
    RoaOptions ro;
    TuningOptions classic, fast;
    classic.search = TuningSearch::classic;
    fast.search = TuningSearch::fast;
    Integrator integ;
    const TuningResult c = optimize_tuning(make, integ, IntegratorOptions{}, ro, classic);
    const TuningResult f = optimize_tuning(make, integ, IntegratorOptions{}, ro, fast);
    EXPECT_NEAR(f.roa.payoff(), c.roa.payoff(), ro.tol);
    EXPECT_NEAR(std::log10(f.theta), std::log10(c.theta), 0.1);
    EXPECT_LT(10 * f.counts.total(), 6 * c.counts.total());
  }
}

// Where the settling time is not monotone in β, the feasible set {β : T(β) <= T_s} is not
// an interval, and the grid decides which part the search refines. Seed 000 in olive oil at
// S = 81.62 mm/s (docs/design.md, "The β search's grid, studied"): T = 0.999 s at
// β = 2.02e-6, T > 1 s at the grid point 3.16e-6, T < 1 s again at 4.2e-6 (an island whose
// P is larger). The settling times here are computed directly (settling_time of the loop),
// independently of either search. With 2 points per decade both searches refine around
// 1e-6 and end below the island; with 8 they end on it, with P larger by more than 4
// tolerances (measured: 4.586 -> 4.633 mm) and T <= T_s.
TEST(TuningSearch, DenserGridFindsTheFeasibleIslandOfANonMonotoneSettlingTime) {
  static const FileDataSource data;
  const ModelSpec& spec = find_model("pm_levitation");
  ParamValues v = default_params(spec);
  v.set_text("medium", "olive_oil");
  const auto system = spec.build(v, data);
  const LoopFactory make = [&](double th) { return system->close(th); };
  Integrator integ;
  const IntegratorOptions io;
  const SettlingOptions so;
  const double t_s = TuningOptions{}.settling_max_s;
  const auto settle = [&](double beta) { return settling_time(*make(beta), integ, io, so); };
  EXPECT_LT(settle(2.02e-6), t_s);
  EXPECT_GT(settle(std::pow(10.0, -5.5)), t_s);  // the grid point between the two parts
  EXPECT_LT(settle(4.2e-6), t_s);
  RoaOptions ro;
  for (TuningSearch search : {TuningSearch::fast, TuningSearch::classic}) {
    SCOPED_TRACE(search == TuningSearch::fast ? "fast" : "classic");
    TuningOptions coarse, dense;
    coarse.search = dense.search = search;
    dense.grid_per_decade = 8;
    const TuningResult c = optimize_tuning(make, integ, io, ro, coarse);
    const TuningResult d = optimize_tuning(make, integ, io, ro, dense);
    ASSERT_TRUE(c.feasible && d.feasible);
    EXPECT_LT(c.theta, std::pow(10.0, -5.5));
    EXPECT_GT(d.theta, std::pow(10.0, -5.5));
    EXPECT_LE(settle(d.theta), t_s);
    EXPECT_GT(d.roa.payoff(), c.roa.payoff() + 4 * ro.tol);
  }
}

}  // namespace
}  // namespace roasweep
