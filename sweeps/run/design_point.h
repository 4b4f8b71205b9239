// One point's controller design (docs/design.md): the tuned controller (β*) as the
// incumbent, the model's design space searched by engine/design.h, and the designed
// controller re-evaluated as `roa --gains` evaluates it, so what is reported replays.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "engine/design.h"
#include "sweeps/run/point.h"

namespace roasweep {

// What a design maximises (DesignOptions::objective, `design --objective`, [controller]
// design_objective), each under the same settling constraint (docs/design.md):
//  P                      min(x_L, x_H) of ROA' (the bisected boundaries)
//  slice_area             area of the [analysis] ray slice's boundary polygon
//  min_lost_displacement  the [analysis] smallest lost displacement (scaled radius)
//  basin_fraction         the [analysis] basin fraction, in the box of the tuned controller
//  certified              min side of the certified inner interval (a proof)
struct DesignObjectiveInfo {
  std::string name;
  AnalysisKind analysis = AnalysisKind::roa;  // the [analysis] that measures it (roa: none)
  std::string is;    // what the number is: sample, upper_bound (of the quantity named), lower_bound (proven)
  std::string help;  // one line
};
const std::vector<DesignObjectiveInfo>& design_objectives();
// InputError naming `key`, the value and the allowed names.
const DesignObjectiveInfo& design_objective_info(const std::string& name, const std::string& key = "objective");
// Makes `st` measure the objective: its [analysis] becomes the objective's when it is roa
// (the default); InputError naming `key` when another analysis is given, or certified
// without certify.
void apply_design_objective(SolveSettings& st, const std::string& objective, const std::string& key = "objective");
// The analysis setting an objective implies when none is given: the name of the [analysis]
// that measures it (slice_area: slice, ...); nullopt for P and certified, or when the
// analysis is given. The design command and Python's design() add it to the settings as
// given, so that the analysis's settings apply without it (as apply_design_objective makes
// them apply in a config) and the replay line carries it.
std::optional<std::string> implied_analysis(const std::string& objective, bool analysis_given);
// The objective's value in a point's result, as reported (NaN when the point does not carry
// it): P = roa.payoff(); the analysis summary; the certified interval's min side (0: none).
double objective_value(const std::string& objective, const PointResult& r);

struct DesignReport {
  PointResult tuned;          // the model's own tuning (β* optimised, or fixed): the incumbent
  DesignSpace space;
  DesignResult search;        // the history (inner evaluations: no certificate, no interval check)
  std::vector<double> gains;  // the designed controller (System::gains units)
  PointResult design;         // solve_point with settings.gains = gains: `roa --gains` exactly
  bool kept_tuned = false;    // no candidate beat the tuned controller: the design is its gains
  bool fell_back = false;     // the best candidate, re-evaluated with the full search, was not
                              // better than the tuned controller: its gains are reported instead
  double wall_s = 0.0;
  int threads = 0;
  // The objective (DesignOptions::objective) of the tuned and of the designed controller,
  // each as its reported result carries it (objective_value), and the resolution a
  // candidate had to beat the incumbent by (SI of the objective).
  std::string objective = "P";
  double tuned_objective = 0.0, design_objective = 0.0, objective_resolution = 0.0;
};

// Throws InputError when the model has no design space or `settings.gains` is given.
DesignReport design_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                          const SolveSettings& settings, const DesignOptions& options);
// The same with the System spec.build(params, data) gave (not built again).
DesignReport design_point(const ModelSpec& spec, const System& system, const ParamValues& params,
                          const DataSource& data, const SolveSettings& settings, const DesignOptions& options);

// A point whose controller is designed (SolveSettings::design): design_point with
// `settings.design_options`, reported as the designed controller's PointResult (what
// `roa --gains` of its gains reports) with `design` holding the tuned controller, the
// search's summary and the tolerance check; `counts` and `wall_s` are the whole design's.
PointResult solve_design_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                               const SolveSettings& settings, Integrator& integ);
PointResult solve_design_point(const ModelSpec& spec, const System& system, const ParamValues& params,
                               const DataSource& data, const SolveSettings& settings, Integrator& integ);

// solve_design_point when settings.design, else solve_point: what roa, run and Python roa call.
PointResult solve_any_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                            const SolveSettings& settings, Integrator& integ);
// The same with the System spec.build(params, data) gave (a sweep's points: built once, by
// check_points_buildable).
PointResult solve_any_point(const ModelSpec& spec, const System& system, const ParamValues& params,
                            const DataSource& data, const SolveSettings& settings, Integrator& integ);

// The check of a designed point: each decided boundary of `r` re-bisected from its bracket
// on `loop` with the integrator's rtol, atol and the bisection tolerance ÷ 100 (no
// certificate). Fills r.design's check fields; the simulations are added to r.counts.
void check_design_tolerances(const ClosedLoop& loop, const SolveSettings& settings, Integrator& integ,
                             PointResult& r);

// Commands that do not design per point (design, require, slice) refuse tuning = "design"
// instead of ignoring it: InputError naming `command` and what to use instead.
void refuse_design_tuning(const SolveSettings& settings, const std::string& command, const std::string& instead);

// The result columns of a designed point (sweeps/run/design_point_schema.cpp); none unless settings.design.
struct ResultColumn;
void design_columns(const ModelSpec& spec, const SolveSettings& settings, std::vector<ResultColumn>& cols);

// Cheap inner ROA' options of the search: no certificate, no interval check, no sensitivity.
RoaOptions design_inner_roa(const RoaOptions& roa);

}  // namespace roasweep
