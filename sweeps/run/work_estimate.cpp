#include "sweeps/run/work_estimate.h"

#include <algorithm>
#include <cmath>

#include "engine/text.h"

namespace roasweep {

namespace {

double log2_steps(double wide, double tol) { return tol > 0 && wide > tol ? std::ceil(std::log2(wide / tol)) : 1.0; }

// One side of the ROA' line: scan to the boundary, bisect, and the interval check beyond
// it. The boundary is taken at a tenth of scan_max (seed 000 at its defaults: 1.4 mm of
// 50 mm; this gives 90 simulations where roa measures 32 with a fixed beta).
double line_side(const RoaOptions& r) {
  const double scans = r.scan_step > 0 ? 0.1 * r.scan_max / r.scan_step : 1.0;
  return scans * (r.check_interval ? 1.0 + 0.5 * r.interval_check_factor : 1.0) + log2_steps(r.scan_step, r.tol);
}

// One ray of a slice or of min_displacement: its scan points up to scan_max, the bisection
// and the beyond scan.
double ray(const RaySearchOptions& o) {
  long k = 1;
  for (; k < 10000000 && o.scan_point(k) < o.scan_max; ++k) {
  }
  return static_cast<double>(k) * std::max(1.0, o.beyond_factor) + log2_steps(o.scan_step, o.tol);
}

}  // namespace

WorkEstimate estimate_work(const SolveSettings& st, bool tunable) {
  WorkEstimate w;
  const double line = 2.0 * line_side(st.roa);
  double tuning = 0;
  if (tunable && st.optimize) {
    // As the searches' help states them at the default bounds: the fast payoff lattice about
    // 150 simulations, the classic grid + golden section about 400; scaled by the decades.
    const double decades = st.tuning.hi > st.tuning.lo && st.tuning.lo > 0 ? std::log10(st.tuning.hi / st.tuning.lo) : 8.0;
    tuning = (st.tuning.search == TuningSearch::fast ? 150.0 : 400.0) * std::max(1.0, decades / 8.0);
  }
  const AnalysisSettings& a = st.analysis;
  switch (a.kind) {
    case AnalysisKind::roa: break;
    case AnalysisKind::slice:
      w.analysis = a.rays * ray(a.search);
      w.setting = "rays";
      w.value = a.rays;
      break;
    case AnalysisKind::min_displacement:
      w.analysis = std::max(1, a.directions) * ray(a.search);
      w.setting = "min_displacement_directions";
      w.value = a.directions;
      break;
    case AnalysisKind::grid: {
      const double coarse = a.grid_coarse + 1.0;
      w.analysis = coarse * coarse + 8.0 * a.grid_coarse * std::ldexp(1.0, std::min(a.grid_levels, 40));
      w.setting = "grid_levels";
      w.value = a.grid_levels;
      break;
    }
    case AnalysisKind::basin_fraction:
      w.analysis = static_cast<double>(a.basin_samples);
      w.setting = "basin_samples";
      w.value = static_cast<double>(a.basin_samples);
      break;
  }
  w.per_point = line + tuning + w.analysis;
  // A designed point: its tuned controller, then the candidates at 2 simulations each up to
  // the budget (most are excluded by one or two runs; the Fig. 5 designs took 232-812
  // candidates and 700-3100 simulations per point, docs/design.md), then the designed
  // controller's ROA' and its check.
  if (st.design) w.per_point += tuning + 2.0 * line + 2.0 * st.design_options.max_evaluations;
  return w;
}

std::string simulations_text(double n) {
  return "about " + fmt_num(n, n < 1e15 ? "%.0f" : "%.3g") + " simulations";
}

}  // namespace roasweep
