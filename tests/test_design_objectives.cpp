// The design objectives (sweeps/run/design_point.h; docs/design.md): every objective never worse
// than the tuned controller's, re-proven and thread independent, their settings, the analysis an
// objective implies, and the analysis of a designed point at the designed controller.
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
#include "test_design_support.h"
#include "test_support.h"

namespace roasweep {

namespace {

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

}  // namespace
}  // namespace roasweep
