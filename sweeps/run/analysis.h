// The analyses beyond the ROA' line (engine/region.h) as part of the two schemas
// (docs/architecture.md, "One schema, many views"): the [analysis] settings rows, the
// per-point result columns of their scalar summaries, and the step of a point that runs
// the chosen analysis at the tuning the point used (after its tuning and ROA' search).
//
// Settings (section "analysis"; docs/regions.md lists them): the analysis (roa, slice,
// grid, min_displacement, basin_fraction), the plane (two state names), the reference
// magnitudes of the state components, the ray search, the grid box and refinement, the
// sphere directions, and the basin box, sample count and seed. State quantities are given
// in thousandths of the SI unit of each component (mm, mm/s, mA, mm*s): one factor, 1e-3,
// converts every one of them to SI. The state names and units come from the model's closed
// loop at its default parameters (state_layout): every check that needs them runs before
// any work, with the settings' own names in the message; a point whose loop has other
// states is refused as the same InputError.
//
// Per point, RegionExec{0, &integ}: serial on the job's Integrator (a sweep parallelises
// over points), so a point's summary is a function of the point alone (bit-identical for
// any thread count, shard split or resume).
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/integrator.h"
#include "engine/region.h"
#include "models/model.h"

namespace roasweep {

struct Setting;
struct Configured;
struct SolveSettings;
struct PointResult;
struct ResultColumn;

enum class AnalysisKind { roa, slice, grid, min_displacement, basin_fraction };
const char* analysis_name(AnalysisKind k);  // "roa", "slice", ...
const std::vector<std::string>& analysis_names();
AnalysisKind analysis_kind(const std::string& name);  // InputError listing the names

// State quantities of the [analysis] settings are in thousandths of the SI unit of each
// component (mm, mm/s, mA, mm*s): SI = value x kMilli.
inline constexpr double kMilli = 1e-3;
std::string milli_text(double si, const char* format = "%g");  // an SI value in the milli unit

// The [analysis] settings, SI (state quantities) as configured. Empty vectors and an empty
// plane mean the defaults, which depend on the loop's states (resolved by plan_analysis).
struct AnalysisSettings {
  AnalysisKind kind = AnalysisKind::roa;
  std::string plane;               // "a,b": two state names; "" = the first two components
  std::vector<double> scales;      // per component, SI, >= 0; empty = default_reference_scales
  // Defaults: the engine's options structs' (engine/region.h), written once there.
  int rays = SliceOptions{}.rays;
  RaySearchOptions search;         // scaled units (reference magnitudes)
  std::vector<double> grid_box;    // a_lo, a_hi, b_lo, b_hi (SI); empty = from the point (run_analysis)
  int grid_coarse = GridOptions{}.coarse;
  int grid_levels = GridOptions{}.levels;
  bool grid_levels_given = false;
  std::vector<double> grid_resolution;  // finest cell (a, b), SI; empty = grid_levels decides
  bool grid_split_on_outcome = GridOptions{}.split_on_outcome;
  int directions = MinDisplacementOptions{}.directions;
  bool include_axes = MinDisplacementOptions{}.include_axes;
  int refine_starts = MinDisplacementOptions{}.refine_starts;  // local searches from the best sampled directions
  std::vector<double> basin_low, basin_high;  // SI per component; empty = from the point (run_analysis)
  long basin_samples = BasinOptions{}.samples;
  std::uint64_t basin_seed = BasinOptions{}.seed;
};

// The state components of a model's loops: names, SI units, default reference magnitudes,
// the ROA' line's component.
struct StateLayout {
  std::vector<std::string> names, units;
  std::vector<std::vector<std::string>> aliases;  // ClosedLoop::state_aliases (older names)
  std::vector<double> default_scales;  // default_reference_scales (SI)
  int line_component = 0;
  int dim() const { return static_cast<int>(names.size()); }
  // The component called `name` or one of its aliases; -1 if none.
  int index(const std::string& name) const;
};
StateLayout layout_of(const ClosedLoop& loop);
// The layout of `spec`'s loop at its default parameters and tuning, built once per process;
// nullptr when those do not build (then the checks that need it run at each point).
const StateLayout* state_layout(const ModelSpec& spec);
// "mm" for "m", "mm/s" for "m/s", "mA" for "A", "mm*s" for "m*s": the unit the settings and
// the text / JSON views show a state component in (its SI unit / 1000).
std::string milli_unit(const std::string& si_unit);
// "x=1.234,v_x=-5.6,...": a state (SI) in the milli units, the form `simulate --state` reads
// (%.10g: replays to the printed precision).
std::string state_assignments(const std::vector<std::string>& names, const std::vector<std::string>& units,
                              const std::vector<double>& si);
// The inverse: NAME=VALUE,... (milli units) against the layout; components not named keep
// `base` (SI). InputError naming the item, the state names (did you mean) and the units.
std::vector<double> parse_state_assignments(const StateLayout& layout, const std::string& text,
                                            const std::vector<double>& base, const std::string& flag);

// What an analysis runs: the engine options, resolved and checked.
struct AnalysisPlan {
  AnalysisKind kind = AnalysisKind::roa;
  std::vector<double> scales;  // SI, per component
  SliceOptions slice;          // plane (components, their scales), rays, search
  GridOptions grid;
  MinDisplacementOptions min_displacement;
  BasinOptions basin;
  // The boxes were not given: run_analysis derives them from the point (below); until then
  // they are placeholders (+-3 scales of the plane, +-scales).
  bool grid_box_default = false, basin_box_default = false;
};

// Default boxes from the point (margin kBoxMargin = 1.25 on every side):
// - grid: the bounding box of a pilot ray slice of kPilotRays rays in the plane (the same ray
//   search; it contains ROA' on the +-a rays when a is the line's component), times the margin;
//   its simulations are counted with the analysis's;
// - basin: along the line's component [-1.25 x_L, 1.25 x_H] (ROA'); every other displaced
//   component +-1.25 max(x_L, x_H) in its reference magnitudes (the same scaled extent);
//   +-scales when ROA' is empty or not known.
inline constexpr double kBoxMargin = 1.25;
inline constexpr int kPilotRays = 16;
// Resolves the defaults against `layout` and checks every value (InputError naming the
// setting by `name(setting_name)`: the CLI flag, the config's file:line key, or the name).
AnalysisPlan plan_analysis(const StateLayout& layout, const AnalysisSettings& a,
                           const std::function<std::string(const std::string&)>& name = nullptr);
// The grid's levels from grid_resolution for the plan's (derived) box, and the check of
// coarse x 2^levels; settings named by their names.
void resolve_grid_levels(const StateLayout& layout, const AnalysisSettings& a, AnalysisPlan& p);

// ---- schema hooks ---------------------------------------------------------------------

// The [analysis] rows of settings_for(spec) (sweeps/schema/settings.cpp).
void add_analysis_settings(const ModelSpec& spec, std::vector<Setting>& rows);
// The checks of the [analysis] values that involve several settings or the model's states
// (from check_settings).
void check_analysis_settings(const ModelSpec& spec, const std::vector<Setting>& table, const Configured& c,
                             const std::function<std::string(const Setting&)>& name);
// The result columns of the analysis summaries (from result_schema): none when the analysis
// is roa; otherwise the columns of the chosen analysis (NaN, integers -1, where it did not run).
void analysis_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols);
}  // namespace roasweep
