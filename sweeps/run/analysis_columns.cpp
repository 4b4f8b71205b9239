// The result columns of the [analysis] summaries (sweeps/run/analysis.h, "schema hooks";
// docs/architecture.md, "One schema, many views"); the [analysis] settings rows are in
// analysis_schema.cpp. The analyses themselves: sweeps/run/analysis.cpp and engine/region.h.
#include <cmath>
#include <utility>
#include <optional>

#include "engine/error.h"
#include "engine/text.h"
#include "sweeps/run/analysis.h"
#include "sweeps/run/point.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

namespace {

std::string milli_list(const std::vector<double>& si, const std::vector<std::string>& units) {
  std::string s;
  for (std::size_t i = 0; i < si.size(); ++i)
    s += (i ? ", " : "") + milli_text(si[i]) + (i < units.size() ? " " + milli_unit(units[i]) : "");
  return s;
}

std::string counts_text(const OutcomeCounts& c) {
  std::string oc;
  for (int i = 0; i < kNumOutcomes; ++i)
    if (c.n[i])
      oc += (oc.empty() ? "" : ", ") + std::string(outcome_name(static_cast<Outcome>(i))) + " " + std::to_string(c.n[i]);
  return std::to_string(c.total()) + (oc.empty() ? "" : " (" + oc + ")");
}

using Get = std::function<double(const RegionSummary&)>;

// The one text line of the summary (roa's text view).
ResultColumn summary_column(AnalysisKind kind, const std::optional<AnalysisPlan>& plan, const std::string& plane_text,
                            const std::string& area_display, const std::vector<std::string>& names,
                            const std::vector<std::string>& units) {
  using K = AnalysisKind;
  ResultColumn t;
  t.name = "analysis_summary";
  t.type = ColumnType::text;
  t.views = kViewText;
  const std::string kname = analysis_name(kind);
  t.label = kname == "min_displacement" ? "min displacement" : kname == "basin_fraction" ? "basin fraction" : kname;
  const std::string scales_text = plan ? milli_list(plan->scales, units) : std::string();
  t.text_view = [kind, plan, plane_text, area_display, scales_text, names, units](const PointView& v) -> std::string {
    if (!v.result.region) return "-";
    const RegionSummary& r = *v.result.region;
    const std::string au = area_display.empty() ? "" : " " + area_display;
    switch (kind) {
      case K::slice:
        return "(" + plane_text + "), " + std::to_string(plan ? plan->slice.rays : 0) + " rays: area " +
               fmt_num(r.slice_area * 1e6, "%.6g") + au + (r.region_limited ? " (a lower bound)" : "") + ", radius " +
               fmt_num(r.slice_min_radius, "%.4g") + " to " + fmt_num(r.slice_max_radius, "%.4g") +
               " reference magnitudes, " + std::to_string(r.slice_rays_limited) + " limited, " +
               std::to_string(r.slice_rays_not_interval) + " not an interval";
      case K::grid:
        return "(" + plane_text + "): area " + fmt_num(r.grid_area * 1e6, "%.6g") + au + " (inner " +
               fmt_num(r.grid_area_inner * 1e6, "%.6g") + ", outer " + fmt_num(r.grid_area_outer * 1e6, "%.6g") + ")" +
               (r.region_limited ? ", lower bounds: the converged set reaches the box (" +
                                       std::to_string(r.grid_clipped_vertices) + " vertices on its edge)"
                                 : "");
      case K::min_displacement:
        return fmt_num(r.min_displacement, "%.4g") + " reference magnitudes (" + scales_text +
               "; smallest found, an upper bound on the true minimum), then " +
               (r.min_displacement_outcome >= 0 ? std::string(outcome_name(static_cast<Outcome>(r.min_displacement_outcome))) : std::string("?")) +
               (r.min_displacement_state.size() == names.size() && !names.empty()
                    ? "; --state " + state_assignments(names, units, r.min_displacement_state)
                    : std::string());
      case K::basin_fraction:
        return fmt_num(r.basin_fraction, "%.4g") + " (Wilson 95 % [" + fmt_num(r.basin_low, "%.4g") + ", " +
               fmt_num(r.basin_high, "%.4g") + "]) of " + std::to_string(r.basin_samples) + " samples";
      case K::roa: break;
    }
    return "";
  };
  return t;
}

}  // namespace

void analysis_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols) {
  const AnalysisSettings& a = st.analysis;
  if (a.kind == AnalysisKind::roa) return;
  const AnalysisKind kind = a.kind;
  const std::string kname = analysis_name(kind);
  // The plane's units, when the model's states are known (the area's unit is their product).
  std::string plane_text = a.plane, area_unit, area_display;
  double area_per_si = 1.0;
  std::optional<AnalysisPlan> plan;
  std::vector<std::string> names, units;
  if (const StateLayout* L = state_layout(spec)) {
    try {
      plan = plan_analysis(*L, a);
      names = L->names;
      units = L->units;
      const auto ca = static_cast<std::size_t>(plan->slice.plane.comp_a);
      const auto cb = static_cast<std::size_t>(plan->slice.plane.comp_b);
      plane_text = L->names[ca] + "," + L->names[cb];
      area_unit = L->units[ca] + "*" + L->units[cb];
      area_display = milli_unit(L->units[ca]) + "*" + milli_unit(L->units[cb]);
      area_per_si = 1e6;
    } catch (const InputError&) {
      // Configured settings were checked; a model without a default loop shows no units.
    }
  }
  // Only the columns of the chosen analysis: a column that cannot apply is not written
  // (NaN only where the point's analysis did not run: an error point).
  const std::string when = " (analysis = ";
  auto real = [&](const std::string& name, const std::string& unit, const std::string& display, double per_si,
                  const std::string& desc, AnalysisKind applies, Get get, double abs, double rel) {
    if (applies != kind) return;
    ResultColumn c;
    c.name = name;
    c.unit = unit.empty() ? "1" : unit;
    c.display_unit = display;
    c.display_per_si = per_si;
    c.description = desc + when + analysis_name(applies) + ")";
    c.number = [get, applies, kind](const PointView& v) {
      return v.result.region && kind == applies ? get(*v.result.region) : NAN;
    };
    c.regress_abs = abs;
    c.regress_rel = rel;
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  };
  auto integer = [&](const std::string& name, const std::string& desc, AnalysisKind applies, Get get,
                     bool ignore = false) {
    if (applies != kind) return;
    ResultColumn c;
    c.name = name;
    c.type = ColumnType::integer;
    c.description = desc + " (analysis = " + analysis_name(applies) + "; -1 when it did not run)";
    c.number = [get, applies, kind](const PointView& v) {
      return v.result.region && kind == applies ? get(*v.result.region) : -1.0;
    };
    c.regress_ignore = ignore;
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  };

  {
    ResultColumn c;
    c.name = "analysis";
    c.type = ColumnType::text;
    c.description = "the analysis of the point after its tuning and ROA' ([analysis] analysis)";
    c.text = [kname](const PointView&) { return kname; };
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  }
  if (kind == AnalysisKind::slice || kind == AnalysisKind::grid) {
    ResultColumn c;
    c.name = "plane";
    c.type = ColumnType::text;
    c.description = "the plane of the slice or grid: two state names (horizontal axis first)";
    c.text = [plane_text](const PointView&) { return plane_text; };
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  }
  const double tol = a.search.tol;
  using K = AnalysisKind;
  real("slice_area", area_unit, area_display, area_per_si, "area of the ray slice's boundary polygon", K::slice,
       [](const RegionSummary& r) { return r.slice_area; }, 0, 0.02);
  real("slice_area_scaled", "1", "", 1.0, "the slice's area in reference magnitudes squared", K::slice,
       [](const RegionSummary& r) { return r.slice_area_scaled; }, 0, 0.02);
  real("slice_min_radius", "1", "", 1.0, "smallest ray radius of the slice, in reference magnitudes", K::slice,
       [](const RegionSummary& r) { return r.slice_min_radius; }, tol, 0);
  real("slice_max_radius", "1", "", 1.0, "largest ray radius of the slice, in reference magnitudes", K::slice,
       [](const RegionSummary& r) { return r.slice_max_radius; }, tol, 0);
  integer("slice_rays_not_interval", "rays of the slice whose converging set is not an interval", K::slice,
          [](const RegionSummary& r) { return static_cast<double>(r.slice_rays_not_interval); });
  integer("slice_rays_limited", "rays of the slice that converged up to ray_scan_max (lower bounds)", K::slice,
          [](const RegionSummary& r) { return static_cast<double>(r.slice_rays_limited); });
  auto area_kind = [&](const std::string& name, AnalysisKind applies, const std::string& desc) {
    if (applies != kind) return;
    ResultColumn c;
    c.name = name;
    c.type = ColumnType::enumeration;
    c.description = desc + " (analysis = " + analysis_name(applies) + ")";
    c.legend = {"boundary", "lower_bound", "none"};
    c.number = [](const PointView& v) { return v.result.region ? (v.result.region->region_limited ? 1.0 : 0.0) : 2.0; };
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  };
  area_kind("slice_area_kind", K::slice,
            "what slice_area is: boundary (every ray's boundary found to ray_tol) or lower_bound (some rays "
            "converged up to ray_scan_max: status region_limited)");
  area_kind("grid_area_kind", K::grid,
            "what the grid areas are: boundary (the converged set lies inside the box) or lower_bound (it reaches "
            "the box's edge, the areas are of the part inside: status region_limited)");
  integer("grid_clipped_vertices", "converged grid vertices on the box's edge (> 0: the box clips the region)",
          K::grid, [](const RegionSummary& r) { return static_cast<double>(r.grid_clipped_vertices); });
  real("grid_area", area_unit, area_display, area_per_si,
       "converged area of the grid slice: sum of leaf areas x converged corners / 4", K::grid,
       [](const RegionSummary& r) { return r.grid_area; }, 0, 0.02);
  real("grid_area_inner", area_unit, area_display, area_per_si,
       "area of the grid's leaves whose samples all converged (a lower estimate)", K::grid,
       [](const RegionSummary& r) { return r.grid_area_inner; }, 0, 0.02);
  real("grid_area_outer", area_unit, area_display, area_per_si,
       "grid_area_inner + the boundary leaves (an upper estimate)", K::grid,
       [](const RegionSummary& r) { return r.grid_area_outer; }, 0, 0.02);
  real("min_displacement", "1", "", 1.0,
       "smallest lost displacement found (an upper bound on the true minimum): the smallest boundary radius over "
       "the sampled directions and the local searches from the best of them, in reference magnitudes",
       K::min_displacement, [](const RegionSummary& r) { return r.min_displacement; }, tol, 0);
  real("min_displacement_sampled", "1", "", 1.0,
       "the smallest boundary radius over the sampled directions alone (before the local searches), in reference "
       "magnitudes", K::min_displacement, [](const RegionSummary& r) { return r.min_displacement_sampled; }, tol, 0);
  integer("min_displacement_direction",
          "index of the direction of the smallest lost displacement (axes first, then Halton points; not "
          "compared by regress: near-equal directions may trade places)",
          K::min_displacement, [](const RegionSummary& r) { return static_cast<double>(r.min_displacement_direction); },
          true);
  if (kind == K::min_displacement) {
    ResultColumn c;
    c.name = "min_displacement_outcome";
    c.type = ColumnType::enumeration;
    c.description = "Outcome of the failing start that decided the smallest lost displacement (analysis = "
                    "min_displacement; none when it did not run)";
    for (int i = 0; i < kNumOutcomes; ++i) c.legend.emplace_back(outcome_name(static_cast<Outcome>(i)));
    c.legend.push_back("none");
    c.number = [kind](const PointView& v) {
      const int o = v.result.region && kind == K::min_displacement ? v.result.region->min_displacement_outcome : -1;
      return static_cast<double>(o < 0 ? kNumOutcomes : o);
    };
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  }
  real("basin_fraction", "1", "", 1.0, "fraction of the box's Monte Carlo samples that converged", K::basin_fraction,
       [](const RegionSummary& r) { return r.basin_fraction; }, 0.01, 0);
  real("basin_ci_low", "1", "", 1.0, "lower end of the Wilson 95 % interval of basin_fraction", K::basin_fraction,
       [](const RegionSummary& r) { return r.basin_low; }, 0.01, 0);
  real("basin_ci_high", "1", "", 1.0, "upper end of the Wilson 95 % interval of basin_fraction", K::basin_fraction,
       [](const RegionSummary& r) { return r.basin_high; }, 0.01, 0);
  integer("basin_samples", "Monte Carlo samples of basin_fraction", K::basin_fraction,
          [](const RegionSummary& r) { return static_cast<double>(r.basin_samples); });
  // Per state component (names and units from the model's default loop): the minimising
  // initial state, the basin box, the grid box; what `simulate --state` and the settings
  // replay.
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string u = units[i], du = milli_unit(units[i]);
    auto at = [i](const std::vector<double>& v) { return i < v.size() ? v[i] : NAN; };
    real("min_displacement_state_" + names[i], u, du, 1e3,
         "initial state " + names[i] + " of the smallest lost displacement found (equilibrium + offset; "
         "`simulate --state` replays it)",
         K::min_displacement, [at](const RegionSummary& r) { return at(r.min_displacement_state); }, 0, 0);
    if (kind == K::min_displacement) cols.back().regress_ignore = true;  // near-equal minima may trade places
    real("basin_box_low_" + names[i], u, du, 1e3, "low corner of the basin box sampled, offset of " + names[i] +
         " from the equilibrium", K::basin_fraction, [at](const RegionSummary& r) { return at(r.basin_box_low); }, 0, 0.02);
    real("basin_box_high_" + names[i], u, du, 1e3, "high corner of the basin box sampled, offset of " + names[i] +
         " from the equilibrium", K::basin_fraction, [at](const RegionSummary& r) { return at(r.basin_box_high); }, 0, 0.02);
  }
  if (plan) {
    const auto ca = static_cast<std::size_t>(plan->slice.plane.comp_a), cb = static_cast<std::size_t>(plan->slice.plane.comp_b);
    const char* ends[4] = {"low", "high", "low", "high"};
    for (std::size_t k = 0; k < 4; ++k) {
      const std::size_t c = k < 2 ? ca : cb;
      real("grid_box_" + names[c] + "_" + ends[k], units[c], milli_unit(units[c]), 1e3,
           std::string(ends[k]) + " end of the grid box along " + names[c] + " (offset from the equilibrium)", K::grid,
           [k](const RegionSummary& r) { return k < r.grid_box.size() ? r.grid_box[k] : NAN; }, 0, 0.02);
    }
  }
  {
    ResultColumn c;
    c.name = "analysis_simulations";
    c.type = ColumnType::integer;
    c.description = "simulations of the analysis (beside the tuning's and ROA''s, which `simulations` counts)";
    c.number = [](const PointView& v) {
      return v.result.region ? static_cast<double>(v.result.region->counts.total()) : -1.0;
    };
    c.views = kViewFile | kViewJson | kViewText;
    c.label = "analysis runs";
    c.text_view = [](const PointView& v) {
      return v.result.region ? counts_text(v.result.region->counts) : std::string("-");
    };
    cols.push_back(c);
  }
  {
    ResultColumn c;
    c.name = "analysis_undecided";
    c.type = ColumnType::integer;
    c.description = "runs of the analysis still undecided at the (extended) horizon, each counted as not "
                    "converging: > 0 sets the status bit horizon_limited";
    c.number = [](const PointView& v) {
      return v.result.region ? static_cast<double>(v.result.region->counts[Outcome::undecided]) : -1.0;
    };
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  }
  cols.push_back(summary_column(kind, plan, plane_text, area_display, names, units));
}

}  // namespace roasweep
