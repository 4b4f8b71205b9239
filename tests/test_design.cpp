// Controller design and requirements (engine/design.h, sweeps/run/design_point.h,
// sweeps/run/require.h; docs/design.md).
//
// Sources of the expected values:
//  * DesignTest.ConstructedLoopOptimumInClosedForm: a test-only loop whose ROA' and
//    settling time are known in closed form (below), so the constrained optimum is too.
//  * the pm_levitation tests compare the design with the model's own β search on the same
//    point (never worse), and the replay with a second, independent evaluation.
//  * RequireTest.AgainstBruteForce: a plain loop of β-optimised ROA' evaluations over a
//    grid of the parameter, in the test.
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

// ---------------------------------------------------------------- pm_levitation ----

const ModelSpec& pm() { return find_model("pm_levitation"); }

Configured pm_config(const std::map<std::string, std::string>& kv) { return configure_from_text(pm(), kv); }

TEST(DesignPmTest, DesignSpaceContainsTheBetaFamily) {
  // The face q = 0 of the box is the seed's cost (8): the same gains as lqr_gains(β).
  static const FileDataSource data;
  const Configured c = pm_config({{"medium", "soybean_oil"}});
  const auto sys = pm().build(c.params, data);
  for (double beta : {1e-9, 3.16e-6, 1e-3}) {
    const auto space = sys->design_space(beta);
    ASSERT_TRUE(space);
    std::vector<double> z = space->start;
    z[0] = std::log10(beta);
    const std::vector<double> k = sys->design_gains(z), k0 = sys->gains(std::pow(10.0, z[0]));
    EXPECT_EQ(k, k0);
  }
  // An unstabilising gain vector is refused with the eigenvalues named.
  EXPECT_THROW(sys->close_gains({-1, 0, 0, 0}), InputError);
  EXPECT_THROW(sys->close_gains({1, 2, 3}), InputError);
}

TEST(DesignPmTest, NeverWorseThanBetaStarAndReplaysExactly) {
  static const FileDataSource data;
  for (const char* medium : {"vacuum", "soybean_oil"}) {
    SCOPED_TRACE(medium);
    const Configured c = pm_config({{"medium", medium}});
    DesignOptions d;
    d.global_points = 16;
    d.min_step = 0.03;
    const DesignReport r = design_point(pm(), c.params, data, c.solve, d);
    ASSERT_TRUE(r.tuned.feasible);
    EXPECT_GE(r.design.roa.payoff(), r.tuned.roa.payoff());
    EXPECT_TRUE(r.design.feasible);
    EXPECT_LE(r.design.settling_s, c.solve.tuning.settling_max_s);
    EXPECT_EQ(r.design.gains, r.gains);
    // Replay: the gains as printed (17 digits), read back through the settings schema, give
    // the design's ROA' bit for bit.
    const Configured back = pm_config({{"medium", medium}, {"gains", gains_text(r.gains)}});
    ASSERT_EQ(back.solve.gains, r.gains);
    Integrator integ;
    const PointResult p = solve_point(pm(), back.params, data, back.solve, integ);
    EXPECT_EQ(p.roa.low.boundary, r.design.roa.low.boundary);
    EXPECT_EQ(p.roa.high.boundary, r.design.roa.high.boundary);
    EXPECT_EQ(p.settling_s, r.design.settling_s);
    EXPECT_EQ(p.status, r.design.status);
    EXPECT_EQ(p.counts.total(), r.design.counts.total());
    // The β* controller given as gains is β*'s ROA' (the tuning's final search, replayed).
    const Configured tb = pm_config({{"medium", medium}, {"gains", gains_text(r.tuned.gains)}});
    const PointResult q = solve_point(pm(), tb.params, data, tb.solve, integ);
    EXPECT_EQ(q.roa.low.boundary, r.tuned.roa.low.boundary);
    EXPECT_EQ(q.roa.high.boundary, r.tuned.roa.high.boundary);
  }
}

TEST(DesignEmTest, LeadDesignNeverWorseThanThePrintedCompensatorAndReplays) {
  // em1d with the seed's 0-12 V drive limits: the lead's k, z, p within a decade of the
  // reconstructed compensator (docs/models.md); the start is that compensator.
  static const FileDataSource data;
  const ModelSpec& em = find_model("em1d");
  const Configured c = configure_from_text(em, {{"v_min", "0"}, {"v_max", "12"}});
  DesignOptions d;
  d.global_points = 16;
  d.min_step = 0.03;
  const DesignReport r = design_point(em, c.params, data, c.solve, d);
  EXPECT_EQ(r.space.names.size(), 3u);
  EXPECT_EQ(r.tuned.gains, em.build(c.params, data)->gains(0));
  EXPECT_GE(r.design.roa.payoff(), r.tuned.roa.payoff());
  const Configured back = configure_from_text(em, {{"v_min", "0"}, {"v_max", "12"}, {"gains", gains_text(r.gains)}});
  Integrator integ;
  const PointResult p = solve_point(em, back.params, data, back.solve, integ);
  EXPECT_EQ(p.roa.low.boundary, r.design.roa.low.boundary);
  EXPECT_EQ(p.roa.high.boundary, r.design.roa.high.boundary);
  EXPECT_THROW(em.build(c.params, data)->close_gains({1.0, 1.0, 1.0}), InputError);  // k far too small: unstable
}

TEST(DesignCe152Test, WeightSpaceContainsTheRhoFamilyNeverWorseAndReplays) {
  // Seed 003's cost dx^2 + rho du^2 is the face q = 0 of the weight box: the same gains as the
  // model's own LQR at rho, bit for bit. The design from rho* is never worse than rho* and
  // replays through [controller] gains; an unstabilising gain vector is refused.
  static const FileDataSource data;
  const ModelSpec& ce = find_model("ce152");
  const Configured c = configure_from_text(ce, {});
  const auto sys = ce.build(c.params, data);
  for (double rho : {1e-9, 1e-6, 1e-3}) {
    const auto space = sys->design_space(rho);
    ASSERT_TRUE(space);
    std::vector<double> z = space->start;
    z[0] = std::log10(rho);
    EXPECT_EQ(sys->design_gains(z), sys->gains(std::pow(10.0, z[0])));
  }
  EXPECT_THROW(sys->close_gains({0, 0, 0}), InputError);  // open loop: the levitated ball is unstable
  EXPECT_THROW(sys->close_gains({1, 2}), InputError);
  DesignOptions d;
  d.global_points = 16;
  d.min_step = 0.03;
  const DesignReport r = design_point(ce, c.params, data, c.solve, d);
  ASSERT_TRUE(r.tuned.feasible);
  EXPECT_GE(r.design.roa.payoff(), r.tuned.roa.payoff());
  EXPECT_LE(r.design.settling_s, c.solve.tuning.settling_max_s);
  const Configured back = configure_from_text(ce, {{"gains", gains_text(r.gains)}});
  Integrator integ;
  const PointResult p = solve_point(ce, back.params, data, back.solve, integ);
  EXPECT_EQ(p.roa.low.boundary, r.design.roa.low.boundary);
  EXPECT_EQ(p.roa.high.boundary, r.design.roa.high.boundary);
  EXPECT_EQ(p.status, r.design.status);
}

TEST(DesignPmTest, GainsAndTuningTogetherAreRefused) {
  EXPECT_THROW(pm_config({{"gains", "1,2,3,4"}, {"beta", "1e-6"}}), InputError);
  EXPECT_THROW(pm_config({{"gains", "1,2,3"}}), InputError);
}

TEST(DesignSweepTest, DesignedPointsCarryTheirGainsReplayAndPassTheToleranceCheck) {
  // A sweep with [controller] tuning = "design": every point's record holds the designed
  // gains (replayed here through [controller] gains: the same ROA' bit for bit), the tuned
  // controller's P (equal to an independent β-optimised solve_point), P >= tuned P, and the
  // check (rtol, atol and the bisection tolerance / 100) within the tolerance. Soybean oil at
  // T_s = 0.5 s is a point where the design beats β* (docs/design.md).
  static const FileDataSource data;
  const std::string toml = R"([model]
name = "pm_levitation"
slew_rate = 81.62
[controller]
tuning = "design"
settling_max = 0.5
design_global_points = 16
[sweep]
mode = "grid"
[[sweep.axis]]
key = "medium"
values = ["vacuum", "soybean_oil"]
)";
  const SweepConfig cfg = parse_config(toml, "design_sweep.toml");
  ASSERT_TRUE(cfg.settings.design);
  EXPECT_EQ(cfg.settings.design_options.global_points, 16);
  const ResultSchema schema = result_schema(*cfg.spec, cfg.settings);
  Integrator integ;
  const double tol = cfg.settings.roa.tol;
  for (std::size_t i = 0; i < cfg.points.size(); ++i) {
    SCOPED_TRACE(i);
    const JournalRecord rec = solve_sweep_point(cfg, schema, i, data, integ);
    ASSERT_EQ(rec.number("status", -1), kStatusOk);
    const double xl = rec.number("x_L", NAN), xh = rec.number("x_H", NAN);
    EXPECT_GE(std::min(xl, xh), rec.number("tuned_P", NAN));
    EXPECT_EQ(rec.number("P_gain", NAN), std::min(xl, xh) - rec.number("tuned_P", NAN));
    EXPECT_EQ(rec.number("check_agrees", 0), 1.0);
    EXPECT_LE(std::fabs(rec.number("check_x_L", NAN) - xl), 1.01 * tol);
    EXPECT_LE(std::fabs(rec.number("check_x_H", NAN) - xh), 1.01 * tol);
    // Replay from the record's gain columns.
    SolveSettings st = cfg.settings;
    st.design = false;
    for (const std::string& g : cfg.spec->gain_names) st.gains.push_back(rec.number("gain_" + g, NAN));
    const PointResult p = solve_point(*cfg.spec, cfg.points[i].params, data, st, integ);
    EXPECT_EQ(p.roa.low.boundary, xl);
    EXPECT_EQ(p.roa.high.boundary, xh);
    EXPECT_EQ(p.settling_s, rec.number("settling_time", NAN));
    // The tuned controller: the β search on its own.
    SolveSettings bt = cfg.settings;
    bt.design = false;
    const PointResult b = solve_point(*cfg.spec, cfg.points[i].params, data, bt, integ);
    EXPECT_EQ(b.roa.payoff(), rec.number("tuned_P", NAN));
    EXPECT_EQ(b.tuning, rec.number("tuned_beta", NAN));
    if (i == 1) {  // soybean oil, T_s = 0.5 s: the design gains
      EXPECT_GT(rec.number("P_gain", 0), tol);
    }
  }
}

TEST(DesignSweepTest, DesignSettingsAreCheckedTogether) {
  EXPECT_TRUE(pm_config({{"tuning", "design"}}).solve.design);
  EXPECT_FALSE(pm_config({}).solve.design);
  EXPECT_THROW(pm_config({{"tuning", "designed"}}), InputError);
  EXPECT_THROW(pm_config({{"tuning", "design"}, {"gains", "1,2,3,4"}}), InputError);
  EXPECT_THROW(pm_config({{"design_max_evaluations", "100"}}), InputError);  // needs tuning = design
  EXPECT_EQ(pm_config({{"tuning", "design"}, {"design_max_evaluations", "100"}}).solve.design_options.max_evaluations,
            100);
  // The commands that do not design per point refuse it rather than ignore it.
  SolveSettings st = pm_config({{"tuning", "design"}}).solve;
  EXPECT_THROW(refuse_design_tuning(st, "slice", "use --gains"), InputError);
  st.design = false;
  EXPECT_NO_THROW(refuse_design_tuning(st, "slice", "use --gains"));
}

// ------------------------------------------------------------- other objectives ----

// Every objective other than P on one pm_levitation point (vacuum, S = 81.62 mm/s, T_s = 1 s),
// with small analyses so that a design of 40 candidates runs in seconds. Sources:
//  * never worse: the design's objective (as its reported result carries it) >= the tuned
//    controller's, both measured by the same analysis of the same point;
//  * the tuned value recomputed independently here (the analysis on close(beta*), the
//    certificate of close(beta*));
//  * certified: the designed gains' certified interval re-proved by the certifier equals the
//    reported one (RoaResult::certified of the design's point);
//  * the design identical for 1 and 2 threads, evaluation by evaluation.
struct ObjectiveCase {
  const char* objective;
  std::map<std::string, std::string> kv;  // the [analysis] settings of its measurement
};

TEST(DesignObjectiveTest, EveryObjectiveNeverWorseThanTheTunedOneReprovedAndThreadIndependent) {
  static const FileDataSource data;
  const std::vector<ObjectiveCase> cases = {
      {"slice_area", {{"analysis", "slice"}, {"rays", "8"}}},
      {"min_lost_displacement",
       {{"analysis", "min_displacement"}, {"min_displacement_directions", "8"}, {"min_displacement_refine", "0"}}},
      {"basin_fraction", {{"analysis", "basin_fraction"}, {"basin_samples", "64"}}},
      {"certified", {}},
  };
  for (const ObjectiveCase& oc : cases) {
    SCOPED_TRACE(oc.objective);
    std::map<std::string, std::string> kv = oc.kv;
    kv["medium"] = "vacuum";
    Configured c = pm_config(kv);
    DesignOptions d;
    d.objective = oc.objective;
    d.global_points = 8;
    d.restarts = 1;
    d.min_step = 0.06;
    d.max_evaluations = 40;
    d.threads = 1;
    const DesignReport r = design_point(pm(), c.params, data, c.solve, d);
    d.threads = 2;
    const DesignReport r2 = design_point(pm(), c.params, data, c.solve, d);
    ASSERT_TRUE(r.tuned.feasible);
    EXPECT_EQ(r.objective, oc.objective);
    EXPECT_TRUE(std::isfinite(r.tuned_objective));
    EXPECT_GT(r.tuned_objective, 0.0);
    EXPECT_GE(r.design_objective, r.tuned_objective);
    EXPECT_TRUE(r.design.feasible);
    EXPECT_LE(r.design.settling_s, c.solve.tuning.settling_max_s);
    EXPECT_EQ(r.design_objective, objective_value(oc.objective, r.design));
    // The start point of the search is the tuned controller, measured as its result is.
    ASSERT_FALSE(r.search.evaluations.empty());
    EXPECT_EQ(r.search.evaluations.front().payoff, r.tuned_objective);
    // Independent: the tuned controller's value from its own loop.
    const auto sys = pm().build(c.params, data);
    const auto tuned_loop = sys->close(r.tuned.tuning);
    SolveSettings st = c.solve;
    apply_design_objective(st, oc.objective);
    if (std::string(oc.objective) == "certified") {
      const auto cert = tuned_loop->certified_interval();
      ASSERT_TRUE(cert);
      EXPECT_EQ(r.tuned_objective, std::min(cert->low, cert->high));
      // The designed point's certified interval, re-proved from its gains.
      const auto dcert = sys->close_gains(r.gains)->certified_interval();
      ASSERT_TRUE(dcert && r.design.roa.certified);
      EXPECT_EQ(dcert->low, r.design.roa.certified->low);
      EXPECT_EQ(dcert->high, r.design.roa.certified->high);
      EXPECT_EQ(r.design_objective, std::min(dcert->low, dcert->high));
      // A proven inner interval lies inside the sampled one.
      EXPECT_LE(r.design_objective, r.design.roa.payoff());
    } else {
      ASSERT_TRUE(r.tuned.region && r.design.region);
      if (std::string(oc.objective) == "basin_fraction") {
        // Every candidate in the tuned controller's box.
        EXPECT_EQ(r.design.region->basin_box_low, r.tuned.region->basin_box_low);
        EXPECT_EQ(r.design.region->basin_box_high, r.tuned.region->basin_box_high);
        st.analysis.basin_low = r.tuned.region->basin_box_low;
        st.analysis.basin_high = r.tuned.region->basin_box_high;
      }
      Integrator integ;
      const AnalysisRun run = run_analysis(*tuned_loop, st.analysis, classifying_options(st.integ, st.roa),
                                           RegionExec{1, nullptr});
      PointResult p;
      p.region = run.summary;
      EXPECT_EQ(r.tuned_objective, objective_value(oc.objective, p));
    }
    // Identical for 1 and 2 threads.
    ASSERT_EQ(r.search.evaluations.size(), r2.search.evaluations.size());
    for (std::size_t i = 0; i < r.search.evaluations.size(); ++i) {
      EXPECT_EQ(r.search.evaluations[i].z, r2.search.evaluations[i].z) << i;
      EXPECT_EQ(r.search.evaluations[i].payoff, r2.search.evaluations[i].payoff) << i;
      EXPECT_EQ(r.search.evaluations[i].simulations, r2.search.evaluations[i].simulations) << i;
    }
    EXPECT_EQ(r.gains, r2.gains);
    EXPECT_EQ(r.design_objective, r2.design_objective);
  }
}

TEST(DesignObjectiveTest, ObjectiveSettingsAreChecked) {
  // design_objective needs tuning = design; an analysis objective turns analysis = roa into its
  // own and refuses another; certified needs certify; a wrong name lists the names.
  EXPECT_THROW(pm_config({{"design_objective", "slice_area"}}), InputError);
  const Configured c = pm_config({{"tuning", "design"}, {"design_objective", "slice_area"}});
  EXPECT_EQ(c.solve.design_options.objective, "slice_area");
  EXPECT_EQ(c.solve.analysis.kind, AnalysisKind::slice);
  // ... so that its settings apply without analysis = basin_fraction.
  const Configured b = pm_config({{"tuning", "design"}, {"design_objective", "basin_fraction"}, {"basin_samples", "50"}});
  EXPECT_EQ(b.solve.analysis.kind, AnalysisKind::basin_fraction);
  EXPECT_EQ(b.solve.analysis.basin_samples, 50);
  EXPECT_EQ(pm_config({{"tuning", "design"}}).solve.design_options.objective, "P");
  EXPECT_THROW(pm_config({{"tuning", "design"}, {"design_objective", "slice_area"}, {"analysis", "grid"}}), InputError);
  EXPECT_THROW(pm_config({{"tuning", "design"}, {"design_objective", "certified"}, {"certify", "false"}}), InputError);
  EXPECT_THROW(pm_config({{"tuning", "design"}, {"design_objective", "area"}}), InputError);
  SolveSettings st = pm_config({}).solve;
  EXPECT_THROW(apply_design_objective(st, "slice_areas"), InputError);
  st.analysis.kind = AnalysisKind::grid;
  EXPECT_THROW(apply_design_objective(st, "min_lost_displacement"), InputError);
  EXPECT_NO_THROW(apply_design_objective(st, "P"));
}

TEST(DesignObjectiveTest, CommandLineObjectiveMakesItsAnalysisTheDefault) {
  // As in a config (above): `design --objective basin_fraction` takes --basin-samples without
  // --analysis. The run is stopped by a later check (--tuning is refused by design), so the
  // message shows the analysis flags were accepted; another analysis is still refused.
  using testing::CommandResult, testing::roasweep_cmd, testing::run_command;
  const CommandResult ok =
      run_command(roasweep_cmd("design --objective basin_fraction --basin-samples 50 --tuning design"));
  EXPECT_EQ(ok.status, 2) << ok.err;
  EXPECT_EQ(ok.err.find("applies only to analysis"), std::string::npos) << ok.err;
  EXPECT_NE(ok.err.find("--tuning"), std::string::npos) << ok.err;
  const CommandResult other =
      run_command(roasweep_cmd("design --objective basin_fraction --analysis grid"));
  EXPECT_EQ(other.status, 2) << other.err;
  EXPECT_NE(other.err.find("is measured by analysis = basin_fraction"), std::string::npos) << other.err;
}

TEST(DesignObjectiveTest, DesignedSweepPointCarriesTheObjectiveAndItsNature) {
  // A designed point with design_objective = certified: the columns say what was maximised and
  // that it is a proven lower bound; the value is the reported certified interval's min side.
  static const FileDataSource data;
  const Configured c = pm_config({{"medium", "vacuum"}, {"tuning", "design"}, {"design_objective", "certified"},
                                  {"design_global_points", "4"}, {"design_max_evaluations", "24"}});
  Integrator integ;
  const PointResult r = solve_design_point(pm(), c.params, data, c.solve, integ);
  ASSERT_TRUE(r.design && r.roa.certified);
  EXPECT_EQ(r.design->objective, "certified");
  EXPECT_EQ(r.design->objective_is, "lower_bound");
  EXPECT_EQ(r.design->objective_value, std::min(r.roa.certified->low, r.roa.certified->high));
  EXPECT_GE(r.design->objective_value, r.design->tuned_objective_value);
  const ResultSchema schema = result_schema(pm(), c.solve);
  const nlohmann::ordered_json j = point_json(schema, PointView{pm(), c.params, c.solve, r});
  EXPECT_EQ(j.at("design_objective"), "certified");
  EXPECT_EQ(j.at("design_objective_is"), "lower_bound");
  EXPECT_NEAR(j.at("design_objective_value_mm").get<double>(), r.design->objective_value * 1e3, 1e-12);
}

TEST(DesignAnalysisTest, TheAnalysisOfADesignedPointRunsAtTheDesignedController) {
  // roa(tuning = "design") with [analysis] analysis = slice (Python's roa, sweeps/api/api.h): the
  // slice is the designed controller's. Sources: the same point replayed with the designed
  // gains (design off) gives the same slice, bit for bit; the tuned controller's slice differs
  // (soybean oil at T_s = 0.5 s, where the design beats beta*, docs/design.md).
  std::map<std::string, std::string> kv = {{"medium", "soybean_oil"}, {"settling_max", "0.5"},
                                           {"analysis", "slice"},      {"rays", "8"}};
  std::map<std::string, std::string> dkv = kv;
  dkv["tuning"] = "design";
  dkv["design_global_points"] = "16";
  const nlohmann::json d = nlohmann::json::parse(roa_json(dkv));
  std::string gains;
  for (const char* g : {"gain_k1", "gain_k2", "gain_k3", "gain_k4"})
    gains += (gains.empty() ? "" : ",") + fmt_num(d.at(g).get<double>(), "%.17g");
  std::map<std::string, std::string> gkv = kv;
  gkv["gains"] = gains;
  const nlohmann::json g = nlohmann::json::parse(roa_json(gkv));
  const nlohmann::json t = nlohmann::json::parse(roa_json(kv));
  const std::string area = "slice_area_mm_mm_per_s";
  ASSERT_TRUE(d.contains(area) && g.contains(area) && t.contains(area));
  EXPECT_GT(d.at("P_gain_mm").get<double>(), 0.0);
  EXPECT_EQ(d.at(area), g.at(area));
  EXPECT_EQ(d.at("x_L_mm"), g.at("x_L_mm"));
  EXPECT_NE(d.at(area), t.at(area));
  // The details (the rays) are the designed controller's too.
  ASSERT_TRUE(d.contains("slice") && g.contains("slice"));
  EXPECT_EQ(d.at("slice"), g.at("slice"));
  EXPECT_NE(d.at("slice"), t.at("slice"));
}

// ---------------------------------------------------------------------- require ----

TEST(RequireTest, AgainstBruteForce) {
  // Soybean oil, ROA' ⊇ [−2.5, 2.5] mm: the smallest slew rate in [20, 120] mm/s.
  static const FileDataSource data;
  const Configured c = pm_config({{"medium", "soybean_oil"}});
  RequireSpec req;
  req.param = "slew_rate";
  req.need_low = req.need_high = 2.5e-3;
  req.from = 20e-3;
  req.to = 120e-3;
  req.tol = 0.25e-3;
  req.scan_points = 5;
  const RequireResult r = require_parameter(pm(), c.params, data, c.solve, req);
  ASSERT_TRUE(r.found);
  ASSERT_FALSE(r.at_bracket_end);
  // Brute force: β-optimised ROA' on a 5 mm/s grid, independent of require's trials.
  Integrator integ;
  double prev = NAN, first = NAN;
  for (double s = 20; s <= 120 + 1e-9; s += 5) {
    ParamValues pv = c.params;
    pv.set_number("slew_rate", s * 1e-3);
    const PointResult p = solve_point(pm(), pv, data, c.solve, integ);
    const bool met = p.feasible && p.roa.low.boundary >= 2.5e-3 && p.roa.high.boundary >= 2.5e-3;
    if (met) {
      first = s * 1e-3;
      break;
    }
    prev = s * 1e-3;
  }
  ASSERT_TRUE(std::isfinite(first));
  ASSERT_TRUE(std::isfinite(prev));
  // The threshold lies in (prev, first]; require's answer is met and within its tolerance
  // above the threshold.
  EXPECT_GT(r.value, prev);
  EXPECT_LE(r.value, first + req.tol);
  EXPECT_LE(std::abs(r.value - r.other), req.tol);
  EXPECT_TRUE(r.monotone);
}

TEST(RequireTest, BadSpecificationsAreInputErrors) {
  static const FileDataSource data;
  const Configured c = pm_config({});
  RequireSpec req;
  req.param = "medium";
  req.from = 1;
  req.to = 2;
  req.tol = 0.1;
  EXPECT_THROW(require_parameter(pm(), c.params, data, c.solve, req), InputError);
  req.param = "slew_rate";
  req.from = 0.2;
  req.to = 0.1;
  EXPECT_THROW(require_parameter(pm(), c.params, data, c.solve, req), InputError);
  req.from = -1;
  req.to = 0.1;
  EXPECT_THROW(require_parameter(pm(), c.params, data, c.solve, req), InputError);
}

}  // namespace
}  // namespace roasweep
