// What the region analyses share (engine/region.h): state names and reference scales, the
// plane, and the per-point scalars of every analysis. The analyses themselves:
// engine/region_rays.cpp (rays, slices, smallest lost displacement), engine/region_grid.cpp
// (quadtree grid), engine/region_basin.cpp (basin fractions).
#include "engine/region.h"

#include <algorithm>
#include <cmath>

#include "engine/region_jobs.h"
#include "engine/text.h"

namespace roasweep {

using namespace region_detail;

// -------------------------------------------------------------------- ray slices --

int state_component(const ClosedLoop& loop, const std::string& name) {
  const std::vector<std::string> names = loop.state_names();
  const std::vector<std::vector<std::string>> aliases = loop.state_aliases();
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
    list += (i ? ", " : "") + names[i];
  }
  for (std::size_t i = 0; i < aliases.size() && i < names.size(); ++i)
    for (const std::string& a : aliases[i])
      if (a == name) return static_cast<int>(i);
  throw InputError("unknown state name '" + name + "'" + did_you_mean(name, names) + ": the model's states are " +
                   list);
}

std::vector<double> default_reference_scales(const ClosedLoop& loop) {
  std::vector<double> s;
  for (const std::string& u : loop.state_units())
    s.push_back(u == "m" ? 1e-3 : u == "m/s" ? 1e-2 : u == "A" ? 1e-2 : u == "m*s" ? 1e-5 : 1.0);
  return s;
}

const std::vector<OptionField<PlaneSpec>>& PlaneSpec::fields() {
  using O = PlaneSpec;
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const std::vector<OptionField<O>> f = {
      {"comp_a", &O::comp_a, {0, inf}},
      {"comp_b", &O::comp_b, {0, inf}},
      {"scale_a", &O::scale_a, {0, inf, true}},
      {"scale_b", &O::scale_b, {0, inf, true}},
  };
  return f;
}

std::optional<OptionViolation> PlaneSpec::IsValid() const { return check_fields(*this, fields(), "PlaneSpec"); }

void PlaneSpec::validate(int dim) const {
  require_valid(*this);
  const std::string range = "[0, " + std::to_string(dim - 1) + "]";
  if (comp_a < 0 || comp_a >= dim)
    throw InputError("plane: component index " + std::to_string(comp_a) + " out of range " + range);
  if (comp_b < 0 || comp_b >= dim)
    throw InputError("plane: component index " + std::to_string(comp_b) + " out of range " + range);
  if (comp_a == comp_b)
    throw InputError("plane: component " + std::to_string(comp_a) +
                     " given twice; a plane needs two different state components in " + range);
}

const std::vector<OptionField<SliceOptions>>& SliceOptions::fields() {
  using O = SliceOptions;
  static const std::vector<OptionField<O>> f = {
      {"rays", &O::rays, {4, 100000}},
  };
  return f;
}

std::optional<OptionViolation> SliceOptions::IsValid() const {
  if (auto v = check_fields(*this, fields(), "SliceOptions")) return v;
  if (auto v = plane.IsValid()) return v->within("SliceOptions", "plane");
  if (auto v = search.IsValid()) return v->within("SliceOptions", "search");
  return std::nullopt;
}

void SliceOptions::validate(int dim) const {
  require_valid(*this);
  plane.validate(dim);
}

// --------------------------------------------------------- per-point scalars --

void summarize(const RaySlice& s, RegionSummary& out) {
  out.slice_area = s.area();
  out.slice_area_scaled = s.area_scaled();
  double lo = INFINITY, hi = -INFINITY;
  for (const RayResult& r : s.ray) {
    lo = std::min(lo, r.radius);
    hi = std::max(hi, r.radius);
    out.slice_rays_not_interval += (r.flags & kRayNotInterval) != 0;
    out.slice_rays_limited += (r.flags & kRayLimited) != 0;
    out.ray_flags |= r.flags;
  }
  out.slice_min_radius = lo;
  out.slice_max_radius = hi;
  out.region_limited = out.region_limited || out.slice_rays_limited > 0;
  out.counts += s.counts;
}

void summarize(const GridSlice& g, RegionSummary& out) {
  out.grid_area = g.area_estimate();
  out.grid_area_inner = g.area_inner();
  out.grid_area_outer = g.area_outer();
  out.grid_clipped_vertices = g.clipped_vertices();
  out.grid_box = {g.opt.a_lo, g.opt.a_hi, g.opt.b_lo, g.opt.b_hi};
  out.region_limited = out.region_limited || out.grid_clipped_vertices > 0;
  out.counts += g.counts;
}

void summarize(const MinDisplacement& m, RegionSummary& out) {
  out.min_displacement = m.min_radius;
  out.min_displacement_direction = m.argmin;
  out.min_displacement_sampled = m.sample_min_radius;
  out.min_displacement_offset = m.min_offset;
  if (m.argmin >= 0) out.min_displacement_outcome = static_cast<int>(m.min_ray.outcome);
  for (const RayResult& r : m.ray) out.ray_flags |= r.flags;
  for (const RefinedDirection& r : m.refined) out.ray_flags |= r.ray.flags;
  out.region_limited = out.region_limited || (m.min_ray.flags & kRayLimited) != 0;
  out.counts += m.counts;
}

void summarize(const BasinResult& b, RegionSummary& out) {
  out.basin_fraction = b.fraction();
  out.basin_low = b.wilson_low();
  out.basin_high = b.wilson_high();
  out.basin_samples = b.samples();
  out.basin_box_low = b.opt.low;
  out.basin_box_high = b.opt.high;
  out.counts += b.counts;
}

}  // namespace roasweep
