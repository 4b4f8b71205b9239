#include "sweeps/run/analysis_run.h"

#include <cmath>

#include "engine/error.h"
#include "engine/text.h"
#include "sweeps/run/analysis.h"
#include "sweeps/run/point.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

AnalysisRun run_analysis(const ClosedLoop& loop, const AnalysisSettings& a, const IntegratorOptions& iopt,
                         const RegionExec& exec, std::optional<LineInterval> roa) {
  AnalysisRun r;
  const StateLayout L = layout_of(loop);
  r.plan = plan_analysis(L, a);
  AnalysisPlan& p = r.plan;
  const auto line = static_cast<std::size_t>(L.line_component);
  const bool have_roa = roa && roa->x_L > 0 && roa->x_H > 0 && std::isfinite(roa->x_L) && std::isfinite(roa->x_H);
  switch (a.kind) {
    case AnalysisKind::roa: break;
    case AnalysisKind::slice:
      r.slice = ray_slice(loop, iopt, p.slice, exec);
      summarize(*r.slice, r.summary);
      break;
    case AnalysisKind::grid: {
      OutcomeCounts pilot_counts;
      if (p.grid_box_default) {
        // The box from a pilot ray slice (kBoxMargin on every side).
        SliceOptions so = p.slice;
        so.rays = kPilotRays;
        const RaySlice pilot = ray_slice(loop, iopt, so, exec);
        pilot_counts = pilot.counts;
        double alo = 0, ahi = 0, blo = 0, bhi = 0;
        for (std::size_t k = 0; k < pilot.ray.size(); ++k) {
          alo = std::min(alo, pilot.boundary_a[k]);
          ahi = std::max(ahi, pilot.boundary_a[k]);
          blo = std::min(blo, pilot.boundary_b[k]);
          bhi = std::max(bhi, pilot.boundary_b[k]);
        }
        // At least one reference magnitude on each side (a region smaller than that is
        // still seen by the grid's coarse cells).
        const double sa = p.slice.plane.scale_a, sb = p.slice.plane.scale_b;
        p.grid.a_lo = std::min(kBoxMargin * alo, -sa);
        p.grid.a_hi = std::max(kBoxMargin * ahi, sa);
        p.grid.b_lo = std::min(kBoxMargin * blo, -sb);
        p.grid.b_hi = std::max(kBoxMargin * bhi, sb);
        resolve_grid_levels(L, a, p);
        p.grid.validate(L.dim());
      }
      r.grid = grid_slice(loop, iopt, p.grid, exec);
      r.grid->counts += pilot_counts;
      summarize(*r.grid, r.summary);
      break;
    }
    case AnalysisKind::min_displacement:
      r.min_displacement = min_displacement(loop, iopt, r.plan.min_displacement, exec);
      summarize(*r.min_displacement, r.summary);
      r.summary.min_displacement_state.resize(r.summary.min_displacement_offset.size());
      loop.offset_state(r.summary.min_displacement_offset.data(), r.summary.min_displacement_state.data());
      break;
    case AnalysisKind::basin_fraction: {
      if (p.basin_box_default && have_roa) {
        const double R = std::max(roa->x_L, roa->x_H) / p.scales[line];
        for (std::size_t i = 0; i < p.scales.size(); ++i) {
          p.basin.low[i] = i == line ? -kBoxMargin * roa->x_L : -kBoxMargin * R * p.scales[i];
          p.basin.high[i] = i == line ? kBoxMargin * roa->x_H : kBoxMargin * R * p.scales[i];
        }
        p.basin.validate(L.dim());
      }
      r.basin = basin_fraction(loop, iopt, p.basin, exec);
      summarize(*r.basin, r.summary);
      if (have_roa && (p.basin.low[line] > -roa->x_L || p.basin.high[line] < roa->x_H))
        r.summary.region_limited = true;  // the box clips ROA' along the line
      break;
    }
  }
  return r;
}

void run_point_analysis(const ClosedLoop& loop, const SolveSettings& st, Integrator& integ, PointResult& pr) {
  if (st.analysis.kind == AnalysisKind::roa) return;
  // Runs classified as the ROA' search classifies them: undecided runs extended
  // (extend_undecided), so a ray along the line agrees with ROA' (engine/roa_search.h).
  const RegionExec exec = st.analysis_threads > 0 ? RegionExec{st.analysis_threads, nullptr} : RegionExec{0, &integ};
  const AnalysisRun run = run_analysis(loop, st.analysis, classifying_options(st.integ, st.roa), exec,
                                       LineInterval{pr.roa.low.boundary, pr.roa.high.boundary});
  pr.region = run.summary;
  flag_analysis(run.summary, pr);
}

void flag_analysis(const RegionSummary& summary, PointResult& pr) {
  if (summary.counts[Outcome::solver_failure] > 0) {
    pr.status |= kStatusSolverFailure;
    if (pr.solver_message.empty()) pr.solver_message = summary.counts.first_failure;
  }
  // A run undecided at the extended horizon counted as not converging: the region it
  // bounds rests on the horizon.
  if (summary.counts[Outcome::undecided] > 0) pr.status |= kStatusHorizonLimited;
  // Limited by the scan limit or the box, not by the region (RegionSummary::region_limited).
  if (summary.region_limited) pr.status |= kStatusRegionLimited;
}

}  // namespace roasweep
