// The [analysis] rows of the settings table (sweeps/run/analysis.h, "schema hooks";
// docs/architecture.md, "One schema, many views"); the result columns of the analysis
// summaries are in analysis_columns.cpp. The analyses themselves: sweeps/run/analysis.cpp
// and engine/region.h.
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

Setting row(std::string name, SettingKind kind, std::string unit, double si_per_unit, Range range,
            std::optional<SettingValue> def, std::string default_text, std::string help,
            std::function<void(AnalysisSettings&, const SettingValue&, bool given)> set) {
  Setting s;
  s.section = "analysis";
  s.name = std::move(name);
  s.kind = kind;
  s.unit = std::move(unit);
  s.si_per_unit = si_per_unit;
  s.range = range;
  s.default_value = std::move(def);
  s.default_text = std::move(default_text);
  s.help = std::move(help);
  setting_hooks(s).apply = [set](Configured& c, const SettingValue& v, bool given) { set(c.solve.analysis, v, given); };
  return s;
}

Setting number(std::string name, SettingKind kind, Range range, double def, std::string help,
               std::function<void(AnalysisSettings&, double)> set) {
  return row(std::move(name), kind, "", 1.0, range, SettingValue{.si = def}, fmt_num(def, "%g"), std::move(help),
             [set](AnalysisSettings& a, const SettingValue& v, bool) { set(a, v.si); });
}

// A numeric member of an engine region options struct (engine/region.h): its range is the
// member's (the struct's table of fields), its default the default-constructed struct's, and
// Setting::option names it ("RaySearchOptions::tol").
template <class S>
Setting field_number(std::string name, const char* owner, const std::string& field, std::string help,
                     std::function<void(AnalysisSettings&, double)> set) {
  const OptionField<S>& f = option_field(S::fields(), field);
  Setting s = number(std::move(name), f.whole() ? SettingKind::integer : SettingKind::real, f.range, f.get(S{}),
                     std::move(help), std::move(set));
  s.option = std::string(owner) + "::" + f.name;
  return s;
}

Setting flag(std::string name, bool def, std::string help, std::function<void(AnalysisSettings&, bool)> set) {
  return row(std::move(name), SettingKind::boolean, "", 1.0, {}, SettingValue{.boolean = def}, def ? "true" : "false",
             std::move(help), [set](AnalysisSettings& a, const SettingValue& v, bool) { set(a, v.boolean); });
}

Setting list(std::string name, std::string unit, int count, Range range, std::string default_text, std::string help,
             std::function<void(AnalysisSettings&, const std::vector<double>&)> set) {
  Setting s = row(std::move(name), SettingKind::numbers, std::move(unit), kMilli, range, std::nullopt,
                  std::move(default_text), std::move(help),
                  [set](AnalysisSettings& a, const SettingValue& v, bool) { set(a, v.numbers); });
  s.count = count;
  return s;
}

}  // namespace

void add_analysis_settings(const ModelSpec& spec, std::vector<Setting>& rows) {
  const StateLayout* L = state_layout(spec);
  std::string comp_units = "per state component: mm, mm/s, mA, mm*s";
  std::string default_scales = "1 mm, 10 mm/s, 10 mA, 0.01 mm*s by unit";
  std::string default_plane = "the first two states";
  std::string states = "the model's states";
  std::string low_text = "from the point: -1.25 x_L along the line, -1.25 max(x_L, x_H) in reference magnitudes in the others",
              high_text = "from the point: +1.25 x_H along the line, +1.25 max(x_L, x_H) in the others";
  int dim = 0;
  if (L) {
    std::vector<std::string> u;
    for (const std::string& s : L->units) u.push_back(milli_unit(s));
    comp_units = join(u);
    default_scales = "";
    for (std::size_t i = 0; i < L->default_scales.size(); ++i)
      default_scales += (i ? ", " : "") + milli_text(L->default_scales[i]);
    default_plane = L->names[0] + "," + L->names[1];
    states = join(L->names);
    dim = L->dim();
  }
  const std::string plane_units = "the plane's units (mm, mm/s, mA, mm*s)";
  const AnalysisSettings d;  // the defaults: the engine's options structs' (engine/region.h)

  {
    Setting s = row("analysis", SettingKind::choice, "", 1.0, {}, SettingValue{.text = "roa"}, "roa",
                    "what a point computes after its tuning and ROA': roa (nothing more), slice (the ROA in a "
                    "plane by rays), grid (the plane by a quadtree grid), min_displacement (the smallest lost "
                    "displacement over directions of the state), basin_fraction (the converging fraction of a "
                    "box, Monte Carlo)",
                    [](AnalysisSettings& a, const SettingValue& v, bool) { a.kind = analysis_kind(v.text); });
    s.choices = analysis_names();
    rows.push_back(s);
  }
  rows.push_back(row("plane", SettingKind::text, "", 1.0, {}, std::nullopt, default_plane,
                     "the plane of slice and grid: two state names, comma-separated, of " + states +
                         " (the first is the horizontal axis)",
                     [](AnalysisSettings& a, const SettingValue& v, bool) { a.plane = v.text; }));
  rows.push_back(list("scales", comp_units, dim, Range{0, 1e9}, default_scales,
                      "reference magnitude of each state component: rays, radii and the unit sphere are "
                      "measured in them (a radius of 1 is one reference magnitude); 0: min_displacement does not "
                      "displace the component (the plane's two must be > 0)",
                      [](AnalysisSettings& a, const std::vector<double>& v) { a.scales = v; }));
  rows.push_back(field_number<SliceOptions>("rays", "SliceOptions", "rays",
                        "slice: rays from the equilibrium, ray k at angle 2*pi*k/rays from +a towards +b (scaled "
                        "coordinates; for an even count ray 0 is +a, ray rays/2 is -a)",
                        [](AnalysisSettings& a, double v) { a.rays = static_cast<int>(std::lround(v)); }));
  rows.push_back(field_number<RaySearchOptions>("ray_scan_step", "RaySearchOptions", "scan_step",
                        "outward scan step along a ray or direction, in reference magnitudes",
                        [](AnalysisSettings& a, double v) { a.search.scan_step = v; }));
  rows.push_back(field_number<RaySearchOptions>("ray_scan_growth", "RaySearchOptions", "scan_growth",
                        "relative growth of the scan step beyond 1/ray_scan_growth steps (0: the linear scan of "
                        "the ROA' search)",
                        [](AnalysisSettings& a, double v) { a.search.scan_growth = v; }));
  rows.push_back(field_number<RaySearchOptions>("ray_scan_max", "RaySearchOptions", "scan_max",
                        "largest radius tried along a ray, in reference magnitudes (a ray converging up to it is "
                        "flagged limited: a lower bound)",
                        [](AnalysisSettings& a, double v) { a.search.scan_max = v; }));
  rows.push_back(field_number<RaySearchOptions>("ray_tol", "RaySearchOptions", "tol",
                        "bisection tolerance of a ray's boundary, in reference magnitudes",
                        [](AnalysisSettings& a, double v) { a.search.tol = v; }));
  rows.push_back(field_number<RaySearchOptions>("ray_beyond_factor", "RaySearchOptions", "beyond_factor",
                        "second-crossing scan beyond the boundary up to this factor times it (a converging start "
                        "there flags the ray not an interval)",
                        [](AnalysisSettings& a, double v) { a.search.beyond_factor = v; }));
  rows.push_back(list("grid_box", plane_units, 4, Range{-1e9, 1e9},
                      "from the point: the bounding box of a 16-ray pilot slice, 1.25 times on every side",
                      "grid: the box of the plane as offsets from the equilibrium: a_low, a_high, b_low, b_high",
                      [](AnalysisSettings& a, const std::vector<double>& v) { a.grid_box = v; }));
  rows.push_back(field_number<GridOptions>("grid_coarse", "GridOptions", "coarse",
                        "grid: coarse cells per side of the box",
                        [](AnalysisSettings& a, double v) { a.grid_coarse = static_cast<int>(std::lround(v)); }));
  {
    Setting s = field_number<GridOptions>("grid_levels", "GridOptions", "levels",
                                          "grid: refinement levels of the coarse cells where their samples differ "
                                          "(finest cell: coarse cell / 2^levels)",
                                          nullptr);
    setting_hooks(s).apply = [](Configured& c, const SettingValue& v, bool given) {
      c.solve.analysis.grid_levels = static_cast<int>(std::lround(v.si));
      c.solve.analysis.grid_levels_given = given;
    };
    rows.push_back(s);
  }
  rows.push_back(list("grid_resolution", plane_units, 2, Range{0, 1e9, true, false}, "unset (grid_levels decides)",
                      "grid: the finest cell size along a and b; sets the levels to the fewest that reach it "
                      "(instead of grid_levels)",
                      [](AnalysisSettings& a, const std::vector<double>& v) { a.grid_resolution = v; }));
  rows.push_back(flag("grid_split_on_outcome", d.grid_split_on_outcome,
                      "grid: also refine between two different failing Outcomes (e.g. captured / escaped), not "
                      "only at the region's boundary",
                      [](AnalysisSettings& a, bool v) { a.grid_split_on_outcome = v; }));
  rows.push_back(field_number<MinDisplacementOptions>("min_displacement_directions", "MinDisplacementOptions", "directions",
                        "min_displacement: quasi-random directions on the unit sphere of the displaced components "
                        "(Halton points, Box-Muller)",
                        [](AnalysisSettings& a, double v) { a.directions = static_cast<int>(std::lround(v)); }));
  rows.push_back(flag("min_displacement_axes", d.include_axes,
                      "min_displacement: also search +-e_i of every displaced component first (so the result "
                      "never exceeds the ROA' line's radius)",
                      [](AnalysisSettings& a, bool v) { a.include_axes = v; }));
  rows.push_back(field_number<MinDisplacementOptions>("min_displacement_refine", "MinDisplacementOptions", "refine_starts",
                        "min_displacement: local searches on the sphere from this many best sampled directions "
                        "(pattern search with a halving step until the step is below ray_tol; 0: the sample "
                        "alone)",
                        [](AnalysisSettings& a, double v) { a.refine_starts = static_cast<int>(std::lround(v)); }));
  rows.push_back(list("basin_low", comp_units, dim, Range{-1e9, 1e9}, low_text,
                      "basin_fraction: low corner of the box of offsets from the equilibrium, per state component "
                      "(low = high: the component is fixed)",
                      [](AnalysisSettings& a, const std::vector<double>& v) { a.basin_low = v; }));
  rows.push_back(list("basin_high", comp_units, dim, Range{-1e9, 1e9}, high_text,
                      "basin_fraction: high corner of the box, per state component",
                      [](AnalysisSettings& a, const std::vector<double>& v) { a.basin_high = v; }));
  rows.push_back(field_number<BasinOptions>("basin_samples", "BasinOptions", "samples",
                        "basin_fraction: Monte Carlo samples of the box",
                        [](AnalysisSettings& a, double v) { a.basin_samples = std::lround(v); }));
  // The seed's range is the setting's own: every integer up to 2^53 - 1 is exactly a double
  // (a setting's value), the generator's key takes any 64-bit value.
  rows.push_back(number("basin_seed", SettingKind::integer, Range{0, 9007199254740991.0},
                        static_cast<double>(d.basin_seed),
                        "basin_fraction: key of the counter-based generator (Philox4x32-10): sample k is a "
                        "function of (seed, k) alone",
                        [](AnalysisSettings& a, double v) { a.basin_seed = static_cast<std::uint64_t>(v); }));
  // Where each row applies (Setting::analyses; `analysis` itself everywhere), by the rows'
  // naming rule: grid_* rows are the grid's, min_displacement_* the smallest lost
  // displacement's, basin_* the basin fraction's, ray_* the ray search's (slice and
  // min_displacement); the others are listed. No [analysis] row applies to `simulate`.
  const std::vector<std::pair<std::string, std::vector<std::string>>> where = {
      {"plane", {"slice", "grid"}},
      {"scales", {"slice", "grid", "min_displacement", "basin_fraction"}},
      {"rays", {"slice"}},
      {"ray_", {"slice", "min_displacement"}},
      {"grid_", {"grid"}},
      {"min_displacement_", {"min_displacement"}},
      {"basin_", {"basin_fraction"}},
  };
  for (Setting& s : rows) {
    if (s.section != "analysis") continue;
    s.simulate = false;
    for (const auto& [key, kinds] : where)
      if (s.name == key || (key.back() == '_' && s.name.rfind(key, 0) == 0)) s.analyses = kinds;
  }
}

void check_analysis_settings(const ModelSpec& spec, const std::vector<Setting>& table, const Configured& c,
                             const std::function<std::string(const Setting&)>& name) {
  const StateLayout* L = state_layout(spec);
  if (!L) return;  // checked at each point against its own loop
  plan_analysis(*L, c.solve.analysis, [&](const std::string& n) {
    const Setting* s = find_setting(table, n, "analysis");
    return s ? name(*s) : n;
  });
}

}  // namespace roasweep
