#include "outputs/slice_file.h"

#include <cmath>

#include "engine/error.h"
#include "engine/outcome.h"
#include "engine/text.h"

namespace roasweep {

namespace {

using h5::DType;

void put_attr(hid_t obj, const ResultAttr& a) {
  switch (a.kind) {
    case ResultAttr::Kind::text: h5::write_attr(obj, a.name, a.text); break;
    case ResultAttr::Kind::integer: h5::write_attr(obj, a.name, static_cast<std::int64_t>(a.number)); break;
    case ResultAttr::Kind::real: h5::write_attr(obj, a.name, a.number); break;
  }
}

void attr_int(hid_t obj, const std::string& name, long v) {
  h5::write_attr(obj, name, static_cast<std::int64_t>(v));
}

h5::Handle put(hid_t g, const std::string& name, const std::vector<hsize_t>& dims,
               const std::vector<double>& v, DType type, const std::string& units,
               const std::string& description) {
  h5::Handle d = h5::write_dataset(g, name, dims, v, type);
  h5::write_attr(d, "units", units);
  h5::write_attr(d, "description", description);
  return d;
}

h5::Handle put1(hid_t g, const std::string& name, const std::vector<double>& v, DType type,
                const std::string& units, const std::string& description) {
  return put(g, name, {static_cast<hsize_t>(v.size())}, v, type, units, description);
}

template <class T>
std::vector<double> as_doubles(const std::vector<T>& v) {
  std::vector<double> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = static_cast<double>(v[i]);
  return d;
}

void put_counts(hid_t g, const OutcomeCounts& c) {
  std::vector<double> n(c.n.begin(), c.n.end());
  h5::Handle d = put1(g, "outcome_counts", n, DType::i64, "1", "number of simulations per Outcome");
  h5::write_attr(d, "legend", outcome_legend());
  attr_int(g, "simulations", c.total());
  if (!c.first_failure.empty()) h5::write_attr(g, "first_solver_failure", c.first_failure);
}

void put_outcomes(hid_t g, const std::string& name, const std::vector<Outcome>& o, const std::string& desc) {
  h5::Handle d = put1(g, name, as_doubles(o), DType::i8, "", desc);
  h5::write_attr(d, "legend", outcome_legend());
}

void put_search(hid_t g, const RaySearchOptions& s) {
  h5::write_attr(g, "scan_step", s.scan_step);
  h5::write_attr(g, "scan_growth", s.scan_growth);
  h5::write_attr(g, "scan_max", s.scan_max);
  h5::write_attr(g, "tol", s.tol);
  h5::write_attr(g, "beyond_factor", s.beyond_factor);
}

// Per-ray datasets shared by /slice and /min_displacement.
void put_rays(hid_t g, const std::vector<RayResult>& rays) {
  std::vector<double> radius, lost, gap, sims;
  std::vector<Outcome> outcome;
  std::vector<std::uint8_t> flags;
  for (const RayResult& r : rays) {
    radius.push_back(r.radius);
    lost.push_back(r.lost);
    gap.push_back(r.gap);
    sims.push_back(static_cast<double>(r.counts.total()));
    outcome.push_back(r.outcome);
    flags.push_back(r.flags);
  }
  put1(g, "radius", radius, DType::f64, "1",
       "boundary radius along each ray in scaled coordinates (reference magnitudes): every "
       "scanned start up to it converged, within the bisection tolerance tol");
  put1(g, "lost", lost, DType::f64, "1",
       "scaled radius of that nearest start beyond the boundary that did not converge (radius < lost <= radius + "
       "tol); NaN for a limited ray");
  put_outcomes(g, "outcome", outcome, "Outcome of the nearest failing start beyond the boundary (converged: limited)");
  h5::Handle f = put1(g, "flags", as_doubles(flags), DType::i8, "", "ray flags (bits)");
  h5::write_attr(f, "legend", ray_flag_legend());
  put1(g, "gap", gap, DType::f64, "1",
       "not_interval rays: a converging scaled radius beyond the boundary (second crossing); NaN otherwise");
  put1(g, "simulations", sims, DType::i64, "1", "simulations of each ray");
}

void put_components(hid_t g, const RegionFile& f, int a, int b) {
  attr_int(g, "comp_a", a);
  attr_int(g, "comp_b", b);
  h5::write_attr(g, "name_a", f.state_names[static_cast<std::size_t>(a)]);
  h5::write_attr(g, "name_b", f.state_names[static_cast<std::size_t>(b)]);
  h5::write_attr(g, "unit_a", f.state_units[static_cast<std::size_t>(a)]);
  h5::write_attr(g, "unit_b", f.state_units[static_cast<std::size_t>(b)]);
  h5::write_attr(g, "area_units", f.state_units[static_cast<std::size_t>(a)] + "*" +
                                      f.state_units[static_cast<std::size_t>(b)]);
}

void put_scalar_if(hid_t g, const std::string& name, double v, const std::string& units, const std::string& desc) {
  if (!std::isnan(v)) put(g, name, {}, {v}, DType::f64, units, desc);
}

void write_slice(hid_t file, const RegionFile& f) {
  const RaySlice& s = *f.slice;
  h5::Handle g = h5::create_group(file, "slice");
  const int a = s.plane.comp_a, b = s.plane.comp_b;
  const std::string ua = f.state_units[static_cast<std::size_t>(a)], ub = f.state_units[static_cast<std::size_t>(b)];
  put_components(g, f, a, b);
  h5::write_attr(g, "scale_a", s.plane.scale_a);
  h5::write_attr(g, "scale_b", s.plane.scale_b);
  attr_int(g, "rays", static_cast<long>(s.ray.size()));
  put_search(g, s.search);
  h5::write_attr(g, "area", s.area());
  h5::write_attr(g, "area_scaled", s.area_scaled());
  put1(g, "angle", s.angle, DType::f64, "rad", "ray angle from +a towards +b in scaled coordinates");
  put_rays(g, s.ray);
  std::vector<double> limited;
  long n_limited = 0;
  for (const RayResult& r : s.ray) {
    limited.push_back((r.flags & kRayLimited) ? 1.0 : 0.0);
    n_limited += (r.flags & kRayLimited) != 0;
  }
  put1(g, "limited", limited, DType::i8, "",
       "1: the ray converged up to scan_max, its radius (and the polygon's edges to its neighbours) is a lower "
       "bound, not a boundary");
  attr_int(g, "rays_limited", n_limited);
  h5::write_attr(g, "area_kind", n_limited ? "lower_bound" : "boundary");
  h5::write_attr(g, "area_kind_legend",
                 "boundary: the polygon of the ray boundaries, each to tol; lower_bound: some rays are limited by "
                 "scan_max (dataset limited), the region extends beyond the polygon");
  put1(g, "boundary_a", s.boundary_a, DType::f64, ua,
       "boundary polygon (ray order): offset of component a (" + f.state_names[static_cast<std::size_t>(a)] +
           ") from the equilibrium");
  put1(g, "boundary_b", s.boundary_b, DType::f64, ub,
       "boundary polygon (ray order): offset of component b (" + f.state_names[static_cast<std::size_t>(b)] +
           ") from the equilibrium");
  put_counts(g, s.counts);
  put_scalar_if(g, "roa_x_L", f.line.roa_x_L, ua, "ROA' = [-x_L, x_H] of the line search at the same settings: x_L");
  put_scalar_if(g, "roa_x_H", f.line.roa_x_H, ua, "ROA' = [-x_L, x_H] of the line search at the same settings: x_H");
  put_scalar_if(g, "certified_low", f.line.certified_low, ua,
                "certified inner interval [-certified_low, certified_high] along component a: low end (>= 0)");
  put_scalar_if(g, "certified_high", f.line.certified_high, ua,
                "certified inner interval [-certified_low, certified_high] along component a: high end");
}

void write_grid(hid_t file, const RegionFile& f) {
  const GridSlice& gs = *f.grid;
  h5::Handle g = h5::create_group(file, "grid");
  const int a = gs.opt.plane.comp_a, b = gs.opt.plane.comp_b;
  const std::string ua = f.state_units[static_cast<std::size_t>(a)], ub = f.state_units[static_cast<std::size_t>(b)];
  put_components(g, f, a, b);
  h5::write_attr(g, "a_lo", gs.opt.a_lo);
  h5::write_attr(g, "a_hi", gs.opt.a_hi);
  h5::write_attr(g, "b_lo", gs.opt.b_lo);
  h5::write_attr(g, "b_hi", gs.opt.b_hi);
  attr_int(g, "coarse", gs.opt.coarse);
  attr_int(g, "levels", gs.opt.levels);
  attr_int(g, "n", gs.n);
  attr_int(g, "rounds", gs.rounds);
  attr_int(g, "split_on_outcome", gs.opt.split_on_outcome ? 1 : 0);
  h5::write_attr(g, "area_inner", gs.area_inner());
  h5::write_attr(g, "area_outer", gs.area_outer());
  h5::write_attr(g, "area_estimate", gs.area_estimate());
  attr_int(g, "clipped_vertices", gs.clipped_vertices());
  h5::write_attr(g, "area_kind", gs.clipped_vertices() ? "lower_bound" : "boundary");
  h5::write_attr(g, "area_kind_legend",
                 "boundary: the converged set lies inside the box (inner <= area <= outer); lower_bound: converged "
                 "vertices on the box's edge (clipped_vertices), the areas are of the part inside the box");
  std::vector<double> pa, pb;
  for (std::size_t k = 0; k < gs.point_i.size(); ++k) {
    pa.push_back(gs.a_of(gs.point_i[k]));
    pb.push_back(gs.b_of(gs.point_j[k]));
  }
  put1(g, "point_a", pa, DType::f64, ua, "evaluated vertex: offset of component a");
  put1(g, "point_b", pb, DType::f64, ub, "evaluated vertex: offset of component b");
  put_outcomes(g, "point_outcome", gs.point_outcome, "Outcome of the start at each evaluated vertex");
  std::vector<double> alo, ahi, blo, bhi, lo, lb, lc;
  for (const GridCell& c : gs.leaves) {
    alo.push_back(gs.a_of(c.i));
    ahi.push_back(gs.a_of(c.i + c.size));
    blo.push_back(gs.b_of(c.j));
    bhi.push_back(gs.b_of(c.j + c.size));
    lo.push_back(c.outcome);
    lb.push_back(c.boundary ? 1 : 0);
    lc.push_back(c.converged_corners);
  }
  put1(g, "leaf_a_lo", alo, DType::f64, ua, "leaf cell: lower edge along component a");
  put1(g, "leaf_a_hi", ahi, DType::f64, ua, "leaf cell: upper edge along component a");
  put1(g, "leaf_b_lo", blo, DType::f64, ub, "leaf cell: lower edge along component b");
  put1(g, "leaf_b_hi", bhi, DType::f64, ub, "leaf cell: upper edge along component b");
  h5::Handle d = put1(g, "leaf_outcome", lo, DType::i8, "", "the Outcome all perimeter samples of the leaf share; -1 if they differ");
  h5::write_attr(d, "legend", "-1 mixed, " + outcome_legend());
  put1(g, "leaf_boundary", lb, DType::i8, "", "1: converged and not converged samples meet on the leaf's perimeter");
  put1(g, "leaf_converged_corners", lc, DType::i8, "", "number of the leaf's 4 corners that converged");
  put_counts(g, gs.counts);
}

void write_min_displacement(hid_t file, const RegionFile& f) {
  const MinDisplacement& m = *f.min_displacement;
  h5::Handle g = h5::create_group(file, "min_displacement");
  const std::string units = join(f.state_units, ",");
  attr_int(g, "directions", m.directions());
  attr_int(g, "quasi_random_directions", m.opt.directions);
  attr_int(g, "include_axes", m.opt.include_axes ? 1 : 0);
  h5::write_attr(g, "direction_set",
                 "+-e_i of every displaced component (if include_axes), then Halton points "
                 "(bases 2, 3, 5, ...; indices 1, 2, ...) mapped by Box-Muller and normalised");
  put_search(g, m.opt.search);
  h5::write_attr(g, "min_radius", m.min_radius);
  h5::write_attr(g, "min_radius_description",
                 "smallest lost displacement found (an upper bound on the true minimum): the smallest boundary "
                 "radius over the sampled directions and the local searches from the best of them, scaled");
  h5::write_attr(g, "min_radius_kind", (m.min_ray.flags & kRayLimited) ? "lower_bound" : "upper_bound");
  h5::write_attr(g, "sampled_min_radius", m.sample_min_radius);
  attr_int(g, "argmin", m.argmin);
  attr_int(g, "min_refined", m.min_refined);
  attr_int(g, "refine_starts", m.opt.refine_starts);
  h5::write_attr(g, "refine_step", m.opt.refine_step);
  attr_int(g, "refine_max_probes", m.opt.refine_max_probes);
  h5::write_attr(g, "refine_method",
                 "pattern search on the sphere from the best sampled directions: polls cos h d +- sin h t_j on an "
                 "orthonormal tangent basis, first improvement, h halved after a sweep without one, until h r <= tol");
  if (m.argmin >= 0) h5::write_attr(g, "min_outcome", std::string(outcome_name(m.min_ray.outcome)));
  put1(g, "scales", m.opt.scales, DType::f64, units,
       "reference magnitude of each state component (0: not displaced); units per component");
  put(g, "direction", {static_cast<hsize_t>(m.directions()), static_cast<hsize_t>(m.dim)}, m.direction,
      DType::f64, "1", "unit direction vectors in scaled coordinates (rows)");
  put_rays(g, m.ray);
  put1(g, "min_offset", m.min_offset, DType::f64, units,
       "offset from the equilibrium of the smallest lost displacement's boundary point; units per component");
  if (!m.min_direction.empty())
    put1(g, "min_direction", m.min_direction, DType::f64, "1", "unit direction of the smallest lost displacement found");
  if (f.equilibrium.size() == m.min_offset.size()) {
    std::vector<double> x(m.min_offset.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = f.equilibrium[i] + m.min_offset[i];
    put1(g, "min_state", x, DType::f64, units,
         "initial state of that boundary point (equilibrium + min_offset; `simulate --state` replays it); units per "
         "component");
  }
  std::vector<double> rs, rr, rm, rc, rsim, rdir;
  for (const RefinedDirection& d : m.refined) {
    rs.push_back(d.start);
    rr.push_back(d.ray.radius);
    rm.push_back(d.moves);
    rc.push_back(d.converged ? 1 : 0);
    rsim.push_back(static_cast<double>(d.counts.total()));
    rdir.insert(rdir.end(), d.direction.begin(), d.direction.end());
  }
  put1(g, "refined_start", rs, DType::i64, "1", "local search: index of the sampled direction it started from");
  put1(g, "refined_radius", rr, DType::f64, "1", "local search: the smallest boundary radius it reached, scaled");
  put1(g, "refined_moves", rm, DType::i64, "1", "local search: accepted improvements");
  put1(g, "refined_converged", rc, DType::i8, "", "local search: 1 ended with the step below tol, 0 by the probe budget");
  put1(g, "refined_simulations", rsim, DType::i64, "1", "local search: simulations");
  put(g, "refined_direction", {static_cast<hsize_t>(m.refined.size()), static_cast<hsize_t>(m.dim)}, rdir, DType::f64,
      "1", "local search: the direction it reached (rows, unit vectors in scaled coordinates)");
  put_counts(g, m.counts);
}

void write_basin(hid_t file, const RegionFile& f) {
  const BasinResult& b = *f.basin;
  h5::Handle g = h5::create_group(file, "basin");
  const std::string units = join(f.state_units, ",");
  h5::write_attr(g, "seed", std::to_string(b.opt.seed));
  attr_int(g, "samples", b.opt.samples);
  attr_int(g, "begin", b.begin);
  attr_int(g, "end", b.end);
  attr_int(g, "converged", b.converged());
  h5::write_attr(g, "fraction", b.fraction());
  h5::write_attr(g, "ci_low", b.wilson_low());
  h5::write_attr(g, "ci_high", b.wilson_high());
  h5::write_attr(g, "ci_method", "Wilson score interval");
  h5::write_attr(g, "confidence", 0.95);
  h5::write_attr(g, "generator",
                 "Philox4x32-10, key = seed, counter = (sample index, component / 2); component i = "
                 "low_i + u (high_i - low_i), u from 53 bits of two output words");
  put1(g, "low", b.opt.low, DType::f64, units, "box: lowest offset of each component; units per component");
  put1(g, "high", b.opt.high, DType::f64, units, "box: highest offset of each component; units per component");
  put_outcomes(g, "sample_outcome", b.outcome, "Outcome of each sample, index begin + k");
  put_counts(g, b.counts);
}

}  // namespace

std::string outcome_legend() {
  std::string s;
  for (int i = 0; i < kNumOutcomes; ++i)
    s += (i ? ", " : "") + std::to_string(i) + " " + std::string(outcome_name(static_cast<Outcome>(i)));
  return s;
}

std::string ray_flag_legend() { return "1 limited, 2 not_interval, 4 solver_failure"; }

void set_state(RegionFile& f, const ClosedLoop& loop) {
  f.state_names = loop.state_names();
  f.state_units = loop.state_units();
  f.equilibrium.assign(static_cast<std::size_t>(loop.dim()), 0.0);
  loop.equilibrium_state(f.equilibrium.data());
}

std::string region_file_image(const RegionFile& f, const std::string& name) {
  const std::size_t dim = f.state_names.size();
  if (dim == 0 || f.state_units.size() != dim || f.equilibrium.size() != dim)
    throw InputError("region file: the state block (names, units, equilibrium) has sizes " +
                     std::to_string(f.state_names.size()) + ", " + std::to_string(f.state_units.size()) +
                     ", " + std::to_string(f.equilibrium.size()) + "; set_state(file, loop) fills it");
  auto check_comp = [&](int c, const char* what) {
    if (c < 0 || static_cast<std::size_t>(c) >= dim)
      throw InputError(std::string("region file: ") + what + " component " + std::to_string(c) +
                       " out of range [0, " + std::to_string(dim - 1) + "]");
  };
  if (f.slice) {
    check_comp(f.slice->plane.comp_a, "slice");
    check_comp(f.slice->plane.comp_b, "slice");
  }
  if (f.grid) {
    check_comp(f.grid->opt.plane.comp_a, "grid");
    check_comp(f.grid->opt.plane.comp_b, "grid");
  }
  if (f.min_displacement && static_cast<std::size_t>(f.min_displacement->dim) != dim)
    throw InputError("region file: min_displacement of dimension " + std::to_string(f.min_displacement->dim) +
                     " for a state of " + std::to_string(dim));
  if (f.basin && f.basin->opt.low.size() != dim)
    throw InputError("region file: basin box of dimension " + std::to_string(f.basin->opt.low.size()) +
                     " for a state of " + std::to_string(dim));

  std::string analyses;
  for (auto [present, name] : {std::pair{f.slice != nullptr, "slice"}, std::pair{f.grid != nullptr, "grid"},
                               std::pair{f.min_displacement != nullptr, "min_displacement"},
                               std::pair{f.basin != nullptr, "basin"}})
    if (present) analyses += (analyses.empty() ? "" : "+") + std::string(name);

  h5::Handle file = h5::create_memory_file(name);
  h5::write_attr(file, "format", std::string(kRegionFormat));
  h5::write_attr(file, "format_version", static_cast<std::int64_t>(kRegionFormatVersion));
  h5::write_attr(file, "analyses", analyses);
  for (const ResultAttr& a : f.root)
    if (a.name != "format" && a.name != "format_version" && a.name != "analyses") put_attr(file, a);
  {
    h5::Handle g = h5::create_group(file, "state");
    h5::Handle n = h5::write_dataset(g, "names", {dim}, f.state_names);
    h5::write_attr(n, "units", "");
    h5::write_attr(n, "description", "state component names (ClosedLoop::state_names)");
    h5::Handle u = h5::write_dataset(g, "units", {dim}, f.state_units);
    h5::write_attr(u, "units", "");
    h5::write_attr(u, "description", "SI unit of each state component");
    put1(g, "equilibrium", f.equilibrium, DType::f64, join(f.state_units, ","),
         "the equilibrium every offset is measured from, in the model's state coordinates; units per component");
  }
  if (!f.model.empty()) {
    h5::Handle g = h5::create_group(file, "model");
    for (const ResultAttr& a : f.model) put_attr(g, a);
  }
  if (f.slice) write_slice(file, f);
  if (f.grid) write_grid(file, f);
  if (f.min_displacement) write_min_displacement(file, f);
  if (f.basin) write_basin(file, f);
  return h5::file_image(file);
}

void write_region_file(const std::string& path, const RegionFile& f) {
  write_image_atomically(path, region_file_image(f, path));
}

}  // namespace roasweep
