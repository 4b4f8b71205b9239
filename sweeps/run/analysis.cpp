#include "sweeps/run/analysis.h"

#include <cctype>
#include <cstdlib>
#include <cmath>
#include <map>
#include <mutex>

#include "engine/error.h"
#include "engine/text.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/point.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

namespace {

const std::vector<std::pair<AnalysisKind, const char*>>& kinds() {
  static const std::vector<std::pair<AnalysisKind, const char*>> k = {
      {AnalysisKind::roa, "roa"},
      {AnalysisKind::slice, "slice"},
      {AnalysisKind::grid, "grid"},
      {AnalysisKind::min_displacement, "min_displacement"},
      {AnalysisKind::basin_fraction, "basin_fraction"},
  };
  return k;
}


std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t c = s.find(',', start);
    out.push_back(trim(s.substr(start, c == std::string::npos ? std::string::npos : c - start)));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return out;
}

// " (did you mean 'v_x'?)" also for a name typed without its underscores ("vx").
std::string state_suggestion(const std::string& word, const std::vector<std::string>& names) {
  auto squash = [](const std::string& s) {
    std::string t;
    for (char ch : s)
      if (ch != '_') t += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return t;
  };
  for (const std::string& n : names)
    if (squash(n) == squash(word)) return " (did you mean '" + n + "'?)";
  return did_you_mean(word, names);
}

}  // namespace

const char* analysis_name(AnalysisKind k) {
  for (const auto& [kk, name] : kinds())
    if (kk == k) return name;
  return "?";
}

AnalysisKind analysis_kind(const std::string& n) {
  for (const auto& [k, name] : kinds())
    if (n == name) return k;
  throw InputError("analysis '" + n + "' is not one of: " + join(analysis_names()));
}

std::string milli_text(double si, const char* f) { return fmt_num(si / kMilli, f); }

const std::vector<std::string>& analysis_names() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v;
    for (const auto& [k, name] : kinds()) v.push_back(name);
    return v;
  }();
  return n;
}

std::string milli_unit(const std::string& u) {
  if (u.empty() || u == "1") return "1e-3";
  return "m" + u;
}

std::string state_assignments(const std::vector<std::string>& names, const std::vector<std::string>& units,
                              const std::vector<double>& si) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < si.size(); ++i) {
    (void)units;
    s += (i ? "," : "") + names[i] + "=" + milli_text(si[i], "%.10g");
  }
  return s;
}

std::vector<double> parse_state_assignments(const StateLayout& L, const std::string& text,
                                            const std::vector<double>& base, const std::string& flag) {
  std::vector<double> x = base;
  std::vector<bool> seen(L.names.size(), false);
  std::string units;
  for (std::size_t i = 0; i < L.names.size(); ++i) units += (i ? ", " : "") + L.names[i] + " in " + milli_unit(L.units[i]);
  if (trim(text).empty())
    throw InputError(flag + ": give NAME=VALUE,... with the model's states (" + units + ")");
  for (const std::string& item : split_commas(text)) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError(flag + " = '" + text + "': '" + item + "' is not NAME=VALUE; the states are " + units);
    const std::string name = trim(item.substr(0, eq)), value = trim(item.substr(eq + 1));
    const int c = L.index(name);
    if (c < 0)
      throw InputError(flag + ": '" + name + "' is not a state of the model" + state_suggestion(name, L.names) +
                       "; the states are " + units);
    const auto uc = static_cast<std::size_t>(c);
    if (seen[uc]) throw InputError(flag + ": '" + name + "' is given twice");
    seen[uc] = true;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v) || std::abs(v) > 1e9)
      throw InputError(flag + ": " + name + " = '" + value + "' is not a finite number (" + milli_unit(L.units[uc]) +
                       ", |value| <= 1e9)");
    x[uc] = v * kMilli;
  }
  return x;
}

int StateLayout::index(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  for (std::size_t i = 0; i < aliases.size() && i < names.size(); ++i)
    for (const std::string& a : aliases[i])
      if (a == name) return static_cast<int>(i);
  return -1;
}

StateLayout layout_of(const ClosedLoop& loop) {
  StateLayout l;
  l.names = loop.state_names();
  l.aliases = loop.state_aliases();
  l.units = loop.state_units();
  l.default_scales = default_reference_scales(loop);
  l.line_component = loop.line_component();
  return l;
}

const StateLayout* state_layout(const ModelSpec& spec) {
  static std::mutex mu;
  static std::map<const ModelSpec*, std::optional<StateLayout>> cache;
  const std::lock_guard<std::mutex> lock(mu);
  const auto it = cache.find(&spec);
  if (it != cache.end()) return it->second ? &*it->second : nullptr;
  std::optional<StateLayout> l;
  try {
    FileDataSource data;
    const auto system = spec.build(default_params(spec), data);
    l = layout_of(*system->close(spec.tuning ? spec.tuning->default_fixed : 0.0));
  } catch (const std::exception&) {
    // Defaults that do not build (a missing data file): the checks run at each point.
  }
  std::optional<StateLayout>& slot = cache[&spec];
  slot = std::move(l);
  return slot ? &*slot : nullptr;
}

// ---- plan: defaults resolved, every value checked ------------------------------------

namespace {

}  // namespace

// What the plan's parts share: the model's states, the settings, how a setting is named
// in messages.
struct PlanInput {
  const StateLayout& L;
  const AnalysisSettings& a;
  std::function<std::string(const char*)> N;
  int dim;
  std::string states;
};
void grid_levels_of_resolution(const PlanInput& in, AnalysisPlan& p);

namespace {

bool uses_plane(AnalysisKind k) { return k == AnalysisKind::slice || k == AnalysisKind::grid; }

// Reference magnitudes and the plane: two different state names, both scaled.
void plan_plane(const PlanInput& in, AnalysisPlan& p) {
  [[maybe_unused]] const auto& [L, a, N, dim, states] = in;
  // Reference magnitudes.
  if (!a.scales.empty() && static_cast<int>(a.scales.size()) != dim)
    throw InputError(N("scales") + ": " + std::to_string(a.scales.size()) + " values given; the model has " +
                     std::to_string(dim) + " state components (" + states + ")");
  p.scales = a.scales.empty() ? L.default_scales : a.scales;

  // The plane: two different state names; only slice and grid have one (the other analyses
  // keep the default plane and do not check the scales against it).
  if (!uses_plane(a.kind)) return;
  const std::string plane = a.plane.empty() ? L.names[0] + "," + L.names[1] : a.plane;
  const std::vector<std::string> items = split_commas(plane);
  if (items.size() != 2)
    throw InputError(N("plane") + " = '" + plane + "': give two state names separated by a comma (e.g. '" +
                     L.names[0] + "," + L.names[1] + "'); the model's states are " + states);
  int comp[2] = {-1, -1};
  for (int k = 0; k < 2; ++k) {
    comp[k] = L.index(items[static_cast<std::size_t>(k)]);
    if (comp[k] < 0)
      throw InputError(N("plane") + " = '" + plane + "': '" + items[static_cast<std::size_t>(k)] +
                       "' is not a state of the model" + state_suggestion(items[static_cast<std::size_t>(k)], L.names) +
                       "; the states are " + states);
  }
  if (comp[0] == comp[1])
    throw InputError(N("plane") + " = '" + plane + "': '" + items[0] +
                     "' is given twice; a plane needs two different states of " + states);
  for (int k = 0; k < 2; ++k)
    if (!(p.scales[static_cast<std::size_t>(comp[k])] > 0))
      throw InputError(N("scales") + ": the reference magnitude of the plane's component '" +
                       items[static_cast<std::size_t>(k)] + "' is 0; it must be > 0");
  const auto ua = static_cast<std::size_t>(comp[0]), ub = static_cast<std::size_t>(comp[1]);
  p.slice.plane = PlaneSpec{comp[0], comp[1], p.scales[ua], p.scales[ub]};
}

// The ray search (scaled units).
void plan_search(const PlanInput& in, AnalysisPlan& p) {
  [[maybe_unused]] const auto& [L, a, N, dim, states] = in;
  // The ray search (scaled units).
  const RaySearchOptions& s = a.search;
  if (s.tol > s.scan_step)
    throw InputError(N("ray_tol") + " = " + fmt_num(s.tol) + " must not exceed " + N("ray_scan_step") + " = " +
                     fmt_num(s.scan_step));
  if (s.scan_step > s.scan_max)
    throw InputError(N("ray_scan_step") + " = " + fmt_num(s.scan_step) + " must not exceed " + N("ray_scan_max") +
                     " = " + fmt_num(s.scan_max));
  if (s.scan_max / s.scan_step > 1e7)
    throw InputError(N("ray_scan_max") + " / " + N("ray_scan_step") + " = " + fmt_num(s.scan_max / s.scan_step) +
                     " scan steps; allowed at most 1e7 (raise " + N("ray_scan_step") + ")");
  p.slice.rays = a.rays;
  p.slice.search = s;
}

// The grid: box, coarse cells, levels or resolution.
void plan_grid(const PlanInput& in, AnalysisPlan& p) {
  [[maybe_unused]] const auto& [L, a, N, dim, states] = in;
  const auto ua = static_cast<std::size_t>(p.slice.plane.comp_a), ub = static_cast<std::size_t>(p.slice.plane.comp_b);
  // The grid: box, coarse cells, levels or resolution.
  std::vector<double> box = a.grid_box;
  p.grid_box_default = box.empty();
  if (box.empty()) box = {-3 * p.scales[ua], 3 * p.scales[ua], -3 * p.scales[ub], 3 * p.scales[ub]};
  for (int k = 0; k < 2; ++k) {
    const double lo = box[static_cast<std::size_t>(2 * k)], hi = box[static_cast<std::size_t>(2 * k + 1)];
    const std::size_t c = k == 0 ? ua : ub;
    if (!(lo < hi))
      throw InputError(N("grid_box") + ": " + L.names[c] + " from " + milli_text(lo) + " to " + milli_text(hi) + " " +
                       milli_unit(L.units[c]) + " is an empty box; give low < high");
  }
  p.grid.plane = p.slice.plane;
  p.grid.a_lo = box[0];
  p.grid.a_hi = box[1];
  p.grid.b_lo = box[2];
  p.grid.b_hi = box[3];
  p.grid.coarse = a.grid_coarse;
  p.grid.levels = a.grid_levels;
  p.grid.split_on_outcome = a.grid_split_on_outcome;
  if (!a.grid_resolution.empty() && a.grid_levels_given)
    throw InputError("give either " + N("grid_levels") + " or " + N("grid_resolution") + ", not both");
  grid_levels_of_resolution(in, p);
}

}  // namespace

// grid_resolution → levels for the plan's box (again when run_analysis derives the box).
void grid_levels_of_resolution(const PlanInput& in, AnalysisPlan& p) {
  [[maybe_unused]] const auto& [L, a, N, dim, states] = in;
  if (!a.grid_resolution.empty()) {
    const double ra = a.grid_resolution[0], rb = a.grid_resolution[1];
    const double ca = (p.grid.a_hi - p.grid.a_lo) / p.grid.coarse, cb = (p.grid.b_hi - p.grid.b_lo) / p.grid.coarse;
    int levels = -1;
    for (int l = 0; l <= 12 && levels < 0; ++l)
      if (std::ldexp(ca, -l) <= ra && std::ldexp(cb, -l) <= rb) levels = l;
    if (levels < 0)
      throw InputError(N("grid_resolution") + " = " + milli_text(ra) + ", " + milli_text(rb) +
                       ": finer than 2^-12 of the coarse cell (" + milli_text(ca) + ", " + milli_text(cb) +
                       "); allowed at least " + milli_text(std::ldexp(ca, -12)) + ", " + milli_text(std::ldexp(cb, -12)) +
                       " (or raise " + N("grid_coarse") + ")");
    p.grid.levels = levels;
  }
  if ((static_cast<long>(p.grid.coarse) << p.grid.levels) > 65536)
    throw InputError(N("grid_coarse") + " x 2^levels = " + std::to_string(static_cast<long>(p.grid.coarse) << p.grid.levels) +
                     " finest cells per side; allowed at most 65536 (lower " + N("grid_levels") + " or " +
                     N("grid_coarse") + ")");
}

void resolve_grid_levels(const StateLayout& L, const AnalysisSettings& a, AnalysisPlan& p) {
  const PlanInput in{L, a, [](const char* s) { return std::string(s); }, L.dim(), join(L.names)};
  grid_levels_of_resolution(in, p);
}

namespace {

// The sphere of the smallest lost displacement.
void plan_min_displacement(const PlanInput& in, AnalysisPlan& p) {
  [[maybe_unused]] const auto& [L, a, N, dim, states] = in;
  // The sphere of the smallest lost displacement.
  if (a.directions == 0 && !a.include_axes)
    throw InputError(N("min_displacement_directions") + " = 0 with " + N("min_displacement_axes") +
                     " = false: no direction to search");
  p.min_displacement.scales = p.scales;
  p.min_displacement.directions = a.directions;
  p.min_displacement.include_axes = a.include_axes;
  p.min_displacement.refine_starts = a.refine_starts;
  p.min_displacement.search = a.search;
}

// The basin box.
void plan_basin(const PlanInput& in, AnalysisPlan& p) {
  [[maybe_unused]] const auto& [L, a, N, dim, states] = in;
  // The basin box.
  for (const auto& [v, key] : {std::pair{&a.basin_low, "basin_low"}, std::pair{&a.basin_high, "basin_high"}})
    if (!v->empty() && static_cast<int>(v->size()) != dim)
      throw InputError(N(key) + ": " + std::to_string(v->size()) + " values given; the model has " +
                       std::to_string(dim) + " state components (" + states + ")");
  p.basin.low = a.basin_low;
  p.basin.high = a.basin_high;
  p.basin_box_default = a.basin_low.empty() && a.basin_high.empty();
  if (p.basin.low.empty())
    for (double x : p.scales) p.basin.low.push_back(-x);
  if (p.basin.high.empty()) p.basin.high = p.scales;
  bool volume = false;
  for (std::size_t i = 0; i < static_cast<std::size_t>(dim); ++i) {
    if (p.basin.low[i] > p.basin.high[i])
      throw InputError(N("basin_low") + ", " + N("basin_high") + ": " + L.names[i] + " from " +
                       milli_text(p.basin.low[i]) + " to " + milli_text(p.basin.high[i]) + " " + milli_unit(L.units[i]) +
                       " is empty; give low <= high");
    volume = volume || p.basin.low[i] < p.basin.high[i];
  }
  if (!volume)
    throw InputError(N("basin_low") + ", " + N("basin_high") + ": low = high in every component: an empty box, "
                     "nothing to sample");
  p.basin.samples = a.basin_samples;
  p.basin.seed = a.basin_seed;
}

}  // namespace

AnalysisPlan plan_analysis(const StateLayout& L, const AnalysisSettings& a,
                           const std::function<std::string(const std::string&)>& name) {
  const int dim = L.dim();
  if (dim < 2) throw InputError("the model's loop has " + std::to_string(dim) + " state component(s): no plane");
  const PlanInput in{L, a, [&](const char* s) { return name ? name(s) : std::string(s); }, dim, join(L.names)};
  AnalysisPlan p;
  p.kind = a.kind;
  plan_plane(in, p);
  plan_search(in, p);
  if (uses_plane(a.kind)) plan_grid(in, p);
  plan_min_displacement(in, p);
  plan_basin(in, p);
  // The engine's own checks, as a net under the ones above.
  p.slice.search.validate();
  p.slice.plane.validate(dim);
  p.grid.validate(dim);
  p.min_displacement.validate(dim);
  p.basin.validate(dim);
  return p;
}

}  // namespace roasweep
