// The run of an [analysis] (sweeps/run/analysis.h): the plan's analysis on a closed loop, its
// full result (the region file holds it) and scalar summary, and a sweep point's analysis
// at the tuning it used with the status bits it sets.
#pragma once
#include <optional>

#include "engine/closed_loop.h"
#include "engine/integrator.h"
#include "engine/region.h"
#include "sweeps/run/analysis.h"

namespace roasweep {

struct SolveSettings;
struct PointResult;

// The analysis's full result (the region file holds it) and its scalar summary.
struct AnalysisRun {
  AnalysisPlan plan;
  std::optional<RaySlice> slice;
  std::optional<GridSlice> grid;
  std::optional<MinDisplacement> min_displacement;
  std::optional<BasinResult> basin;
  RegionSummary summary;
};
// Runs plan.kind (nothing for roa) on `loop`. Throws InputError when the loop's states do
// not fit the settings.
// `roa`: the point's ROA' (x_L, x_H, SI) for the default basin box and the basin's clipping
// check (RegionSummary::region_limited when the box does not contain [-x_L, x_H]).
struct LineInterval {
  double x_L = 0, x_H = 0;
};
AnalysisRun run_analysis(const ClosedLoop& loop, const AnalysisSettings& a, const IntegratorOptions& iopt,
                         const RegionExec& exec, std::optional<LineInterval> roa = std::nullopt);

// The analysis of a point, at the tuning it used (from solve_point): pr.region, and the
// solver_failure status bit and message when an analysis run failed.
void run_point_analysis(const ClosedLoop& loop, const SolveSettings& st, Integrator& integ, PointResult& pr);
// The status bits an analysis sets on its point: solver_failure (and its message) when a run
// failed, horizon_limited when a run ended undecided at the extended horizon.
void flag_analysis(const RegionSummary& summary, PointResult& pr);

}  // namespace roasweep
