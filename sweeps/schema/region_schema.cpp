#include "sweeps/schema/region_schema.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "engine/error.h"
#include "engine/interval.h"
#include "engine/outcome.h"
#include "engine/text.h"
#include "sweeps/run/analysis.h"

namespace roasweep {

namespace {

using h5::DType;

// A group being built: attributes and columns in the order they are added, and the keys of
// its JSON view in theirs.
struct Group {
  RegionGroup group;
  std::vector<RegionJsonKey> json;
  explicit Group(std::string name) { group.name = std::move(name); }
  void key(std::string k, std::vector<std::string> sources, JsonForm form = JsonForm::value) {
    json.push_back(RegionJsonKey{std::move(k), std::move(sources), form, {}});
  }
  void fixed(std::string k, nlohmann::ordered_json v) {
    json.push_back(RegionJsonKey{std::move(k), {}, JsonForm::fixed, std::move(v)});
  }
  void given(std::string k) { json.push_back(RegionJsonKey{std::move(k), {}, JsonForm::given, {}}); }
  RegionView view() { return RegionView{std::move(group), std::move(json)}; }
  void attr(const std::string& name, const std::string& v) { group.attrs.push_back(ResultAttr::txt(name, v)); }
  void attr(const std::string& name, const char* v) { attr(name, std::string(v)); }
  void attr(const std::string& name, double v) { group.attrs.push_back(ResultAttr::real(name, v)); }
  void integer(const std::string& name, long v) { group.attrs.push_back(ResultAttr::integer(name, v)); }
  RegionColumn& put(const std::string& name, const std::vector<hsize_t>& dims, const std::vector<double>& v,
                    DType type, const std::string& units, const std::string& description) {
    group.columns.push_back(RegionColumn{name, dims, v, type, units, description, ""});
    return group.columns.back();
  }
  RegionColumn& put1(const std::string& name, const std::vector<double>& v, DType type, const std::string& units,
                     const std::string& description) {
    return put(name, {static_cast<hsize_t>(v.size())}, v, type, units, description);
  }
  // A scalar column, left out when v is NaN (not set).
  void put_scalar_if(const std::string& name, double v, const std::string& units, const std::string& desc) {
    if (!std::isnan(v)) put(name, {}, {v}, DType::f64, units, desc);
  }
};

// The JSON key of a quantity of state component c, in thousandths of its SI unit ("boundary_x_mm").
std::string milli_key(const RegionFile& f, const std::string& name, int c) {
  return qualified_key(name, milli_unit(f.state_units[static_cast<std::size_t>(c)]));
}
const std::string& state_name(const RegionFile& f, int c) { return f.state_names[static_cast<std::size_t>(c)]; }
// An area's JSON key in thousandths of both components' units ("area_mm*mm/s").
std::string area_key(const RegionFile& f, const std::string& name, int a, int b) {
  return qualified_key(name, milli_unit(f.state_units[static_cast<std::size_t>(a)]) + "*" +
                                 milli_unit(f.state_units[static_cast<std::size_t>(b)]));
}

template <class T>
std::vector<double> as_doubles(const std::vector<T>& v) {
  std::vector<double> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = static_cast<double>(v[i]);
  return d;
}

void put_counts(Group& g, const OutcomeCounts& c) {
  std::vector<double> n(c.n.begin(), c.n.end());
  g.put1("outcome_counts", n, DType::i64, "1", "number of simulations per Outcome").legend = outcome_legend();
  g.integer("simulations", c.total());
  if (!c.first_failure.empty()) g.attr("first_solver_failure", c.first_failure);
}

void put_outcomes(Group& g, const std::string& name, const std::vector<Outcome>& o, const std::string& desc) {
  g.put1(name, as_doubles(o), DType::i8, "", desc).legend = outcome_legend();
}

void put_search(Group& g, const RaySearchOptions& s) {
  g.attr("scan_step", s.scan_step);
  g.attr("scan_growth", s.scan_growth);
  g.attr("scan_max", s.scan_max);
  g.attr("tol", s.tol);
  g.attr("beyond_factor", s.beyond_factor);
}

// Per-ray datasets shared by /slice and /min_displacement.
void put_rays(Group& g, const std::vector<RayResult>& rays) {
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
  g.put1("radius", radius, DType::f64, "1",
         "boundary radius along each ray in scaled coordinates (reference magnitudes): every "
         "scanned start up to it converged, within the bisection tolerance tol");
  g.put1("lost", lost, DType::f64, "1",
         "scaled radius of that nearest start beyond the boundary that did not converge (radius < lost <= radius + "
         "tol); NaN for a limited ray");
  put_outcomes(g, "outcome", outcome, "Outcome of the nearest failing start beyond the boundary (converged: limited)");
  g.put1("flags", as_doubles(flags), DType::i8, "", "ray flags (bits)").legend = ray_flag_legend();
  g.put1("gap", gap, DType::f64, "1",
         "not_interval rays: a converging scaled radius beyond the boundary (second crossing); NaN otherwise");
  g.put1("simulations", sims, DType::i64, "1", "simulations of each ray");
}

void put_components(Group& g, const RegionFile& f, int a, int b) {
  g.integer("comp_a", a);
  g.integer("comp_b", b);
  g.attr("name_a", f.state_names[static_cast<std::size_t>(a)]);
  g.attr("name_b", f.state_names[static_cast<std::size_t>(b)]);
  g.attr("unit_a", f.state_units[static_cast<std::size_t>(a)]);
  g.attr("unit_b", f.state_units[static_cast<std::size_t>(b)]);
  g.attr("area_units", f.state_units[static_cast<std::size_t>(a)] + "*" +
                                      f.state_units[static_cast<std::size_t>(b)]);
}

RegionView slice_group(const RegionFile& f, const RaySlice& s, const SliceLine& line) {
  Group g("slice");
  const int a = s.plane.comp_a, b = s.plane.comp_b;
  const std::string ua = f.state_units[static_cast<std::size_t>(a)], ub = f.state_units[static_cast<std::size_t>(b)];
  put_components(g, f, a, b);
  g.attr("scale_a", s.plane.scale_a);
  g.attr("scale_b", s.plane.scale_b);
  g.integer("rays", static_cast<long>(s.ray.size()));
  put_search(g, s.search);
  g.attr("area", s.area());
  g.attr("area_scaled", s.area_scaled());
  g.put1("angle", s.angle, DType::f64, "rad", "ray angle from +a towards +b in scaled coordinates");
  put_rays(g, s.ray);
  std::vector<double> limited;
  long n_limited = 0;
  for (const RayResult& r : s.ray) {
    limited.push_back((r.flags & kRayLimited) ? 1.0 : 0.0);
    n_limited += (r.flags & kRayLimited) != 0;
  }
  g.put1("limited", limited, DType::i8, "",
         "1: the ray converged up to scan_max, its radius (and the polygon's edges to its neighbours) is a lower "
         "bound, not a boundary");
  g.integer("rays_limited", n_limited);
  g.attr("area_kind", n_limited ? "lower_bound" : "boundary");
  g.attr("area_kind_legend",
         "boundary: the polygon of the ray boundaries, each to tol; lower_bound: some rays are limited by "
         "scan_max (dataset limited), the region extends beyond the polygon");
  g.put1("boundary_a", s.boundary_a, DType::f64, ua,
         "boundary polygon (ray order): offset of component a (" + f.state_names[static_cast<std::size_t>(a)] +
         ") from the equilibrium");
  g.put1("boundary_b", s.boundary_b, DType::f64, ub,
         "boundary polygon (ray order): offset of component b (" + f.state_names[static_cast<std::size_t>(b)] +
         ") from the equilibrium");
  put_counts(g, s.counts);
  g.put_scalar_if("roa_x_L", line.roa_x_L, ua, "ROA' = [-x_L, x_H] of the line search at the same settings: x_L");
  g.put_scalar_if("roa_x_H", line.roa_x_H, ua, "ROA' = [-x_L, x_H] of the line search at the same settings: x_H");
  g.put_scalar_if("certified_low", line.certified_low, ua,
                  "certified inner interval [-certified_low, certified_high] along component a: low end (>= 0)");
  g.put_scalar_if("certified_high", line.certified_high, ua,
                  "certified inner interval [-certified_low, certified_high] along component a: high end");
  g.key("plane", {"name_a", "name_b"});
  g.key("units", {"unit_a", "unit_b"}, JsonForm::milli_units);
  g.key("scales", {"scale_a", "scale_b"}, JsonForm::milli);
  g.key("rays", {"rays"});
  g.key("angle_rad", {"angle"});
  g.key("radius", {"radius"});
  g.key("outcome", {"outcome"}, JsonForm::outcome_names);
  g.key("flags", {"flags"}, JsonForm::ray_flag_texts);
  g.key(milli_key(f, "boundary_" + state_name(f, a), a), {"boundary_a"}, JsonForm::milli);
  g.key(milli_key(f, "boundary_" + state_name(f, b), b), {"boundary_b"}, JsonForm::milli);
  if (!s.ray.empty() && s.ray.size() % 2 == 0) {  // the +a and -a rays: ray 0 and ray N/2
    g.fixed(milli_key(f, "ray_plus_" + state_name(f, a), a), s.ray[0].radius * s.plane.scale_a * 1e3);
    g.fixed(milli_key(f, "ray_minus_" + state_name(f, a), a), s.ray[s.ray.size() / 2].radius * s.plane.scale_a * 1e3);
  }
  g.key(area_key(f, "area", a, b), {"area"}, JsonForm::milli_squared);
  g.key("area_scaled", {"area_scaled"});
  g.key("limited", {"limited"});
  g.key("area_kind", {"area_kind"});
  if (!std::isnan(line.certified_low)) {  // proven bounds: rounded inward
    g.fixed(milli_key(f, "certified_low", a), mul_down(line.certified_low, 1e3));
    g.fixed(milli_key(f, "certified_high", a), mul_down(line.certified_high, 1e3));
  }
  g.key("simulations", {"simulations"});
  g.key("outcomes", {"outcome_counts"}, JsonForm::outcome_counts);
  return g.view();
}

RegionView grid_group(const RegionFile& f, const GridSlice& gs) {
  Group g("grid");
  const int a = gs.opt.plane.comp_a, b = gs.opt.plane.comp_b;
  const std::string ua = f.state_units[static_cast<std::size_t>(a)], ub = f.state_units[static_cast<std::size_t>(b)];
  put_components(g, f, a, b);
  g.attr("a_lo", gs.opt.a_lo);
  g.attr("a_hi", gs.opt.a_hi);
  g.attr("b_lo", gs.opt.b_lo);
  g.attr("b_hi", gs.opt.b_hi);
  g.integer("coarse", gs.opt.coarse);
  g.integer("levels", gs.opt.levels);
  g.integer("n", gs.n);
  g.integer("rounds", gs.rounds);
  g.integer("split_on_outcome", gs.opt.split_on_outcome ? 1 : 0);
  g.attr("area_inner", gs.area_inner());
  g.attr("area_outer", gs.area_outer());
  g.attr("area_estimate", gs.area_estimate());
  g.integer("clipped_vertices", gs.clipped_vertices());
  g.attr("area_kind", gs.clipped_vertices() ? "lower_bound" : "boundary");
  g.attr("area_kind_legend",
         "boundary: the converged set lies inside the box (inner <= area <= outer); lower_bound: converged "
         "vertices on the box's edge (clipped_vertices), the areas are of the part inside the box");
  std::vector<double> pa, pb;
  for (std::size_t k = 0; k < gs.point_i.size(); ++k) {
    pa.push_back(gs.a_of(gs.point_i[k]));
    pb.push_back(gs.b_of(gs.point_j[k]));
  }
  g.put1("point_a", pa, DType::f64, ua, "evaluated vertex: offset of component a");
  g.put1("point_b", pb, DType::f64, ub, "evaluated vertex: offset of component b");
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
  g.put1("leaf_a_lo", alo, DType::f64, ua, "leaf cell: lower edge along component a");
  g.put1("leaf_a_hi", ahi, DType::f64, ua, "leaf cell: upper edge along component a");
  g.put1("leaf_b_lo", blo, DType::f64, ub, "leaf cell: lower edge along component b");
  g.put1("leaf_b_hi", bhi, DType::f64, ub, "leaf cell: upper edge along component b");
  g.put1("leaf_outcome", lo, DType::i8, "", "the Outcome all perimeter samples of the leaf share; -1 if they differ")
      .legend = "-1 mixed, " + outcome_legend();
  g.put1("leaf_boundary", lb, DType::i8, "", "1: converged and not converged samples meet on the leaf's perimeter");
  g.put1("leaf_converged_corners", lc, DType::i8, "", "number of the leaf's 4 corners that converged");
  put_counts(g, gs.counts);
  g.key("plane", {"name_a", "name_b"});
  g.key("units", {"unit_a", "unit_b"}, JsonForm::milli_units);
  g.key("box", {"a_lo", "a_hi", "b_lo", "b_hi"}, JsonForm::milli);
  g.key("coarse", {"coarse"});
  g.key("levels", {"levels"});
  g.key("n", {"n"});
  g.key("rounds", {"rounds"});
  long boundary = 0;
  for (const GridCell& c : gs.leaves) boundary += c.boundary;
  g.fixed("vertices", gs.point_outcome.size());
  g.fixed("leaves", gs.leaves.size());
  g.fixed("boundary_leaves", boundary);
  g.given("box_from_point");
  g.key("clipped_vertices", {"clipped_vertices"});
  g.key(milli_key(f, "vertex_" + state_name(f, a), a), {"point_a"}, JsonForm::milli);
  g.key(milli_key(f, "vertex_" + state_name(f, b), b), {"point_b"}, JsonForm::milli);
  g.key("vertex_outcome", {"point_outcome"}, JsonForm::outcome_names);
  g.key(milli_key(f, "cell_" + state_name(f, a) + "_low", a), {"leaf_a_lo"}, JsonForm::milli);
  g.key(milli_key(f, "cell_" + state_name(f, a) + "_high", a), {"leaf_a_hi"}, JsonForm::milli);
  g.key(milli_key(f, "cell_" + state_name(f, b) + "_low", b), {"leaf_b_lo"}, JsonForm::milli);
  g.key(milli_key(f, "cell_" + state_name(f, b) + "_high", b), {"leaf_b_hi"}, JsonForm::milli);
  g.key("cell_outcome", {"leaf_outcome"}, JsonForm::outcome_names);
  g.key("cell_boundary", {"leaf_boundary"});
  g.key("area_kind", {"area_kind"});
  g.key(area_key(f, "area", a, b), {"area_estimate"}, JsonForm::milli_squared);
  g.key(area_key(f, "area_inner", a, b), {"area_inner"}, JsonForm::milli_squared);
  g.key(area_key(f, "area_outer", a, b), {"area_outer"}, JsonForm::milli_squared);
  g.key("simulations", {"simulations"});
  g.key("outcomes", {"outcome_counts"}, JsonForm::outcome_counts);
  return g.view();
}

// The JSON view of /min_displacement (`slice --json`).
void min_displacement_json(Group& g, const MinDisplacement& m) {
  g.key("directions", {"directions"});
  g.key("min_radius", {"min_radius"});
  g.key("min_radius_kind", {"min_radius_kind"});
  g.key("sampled_min_radius", {"sampled_min_radius"});
  g.key("argmin", {"argmin"});
  g.key("min_refined", {"min_refined"});
  if (m.argmin >= 0) {
    g.key("outcome", {"min_outcome"});
    g.key("min_offset", {"min_offset"}, JsonForm::per_state_milli);
    g.key("min_state", {"min_state"}, JsonForm::per_state_milli);
    g.given("replay_converges");  // the `simulate --state` command lines of the boundary point
    g.given("replay_lost");
  }
  nlohmann::ordered_json refined = nlohmann::ordered_json::array();
  for (const RefinedDirection& d : m.refined)
    refined.push_back({{"start", d.start}, {"radius", d.ray.radius}, {"moves", d.moves}, {"step_rad", d.step},
                       {"converged", d.converged}, {"simulations", d.counts.total()}});
  g.fixed("refined", std::move(refined));
  g.key("scales", {"scales"}, JsonForm::per_state_milli);
  g.key("simulations", {"simulations"});
  g.key("outcomes", {"outcome_counts"}, JsonForm::outcome_counts);
}

RegionView min_displacement_group(const RegionFile& f, const MinDisplacement& m) {
  Group g("min_displacement");
  const std::string units = join(f.state_units, ",");
  g.integer("directions", m.directions());
  g.integer("quasi_random_directions", m.opt.directions);
  g.integer("include_axes", m.opt.include_axes ? 1 : 0);
  g.attr("direction_set",
         "+-e_i of every displaced component (if include_axes), then Halton points "
         "(bases 2, 3, 5, ...; indices 1, 2, ...) mapped by Box-Muller and normalised");
  put_search(g, m.opt.search);
  g.attr("min_radius", m.min_radius);
  g.attr("min_radius_description",
         "smallest lost displacement found (an upper bound on the true minimum): the smallest boundary "
         "radius over the sampled directions and the local searches from the best of them, scaled");
  g.attr("min_radius_kind", (m.min_ray.flags & kRayLimited) ? "lower_bound" : "upper_bound");
  g.attr("sampled_min_radius", m.sample_min_radius);
  g.integer("argmin", m.argmin);
  g.integer("min_refined", m.min_refined);
  g.integer("refine_starts", m.opt.refine_starts);
  g.attr("refine_step", m.opt.refine_step);
  g.integer("refine_max_probes", m.opt.refine_max_probes);
  g.attr("refine_method",
         "pattern search on the sphere from the best sampled directions: polls cos h d +- sin h t_j on an "
         "orthonormal tangent basis, first improvement, h halved after a sweep without one, until h r <= tol");
  if (m.argmin >= 0) g.attr("min_outcome", std::string(outcome_name(m.min_ray.outcome)));
  g.put1("scales", m.opt.scales, DType::f64, units,
         "reference magnitude of each state component (0: not displaced); units per component");
  g.put("direction", {static_cast<hsize_t>(m.directions()), static_cast<hsize_t>(m.dim)}, m.direction,
      DType::f64, "1", "unit direction vectors in scaled coordinates (rows)");
  put_rays(g, m.ray);
  g.put1("min_offset", m.min_offset, DType::f64, units,
         "offset from the equilibrium of the smallest lost displacement's boundary point; units per component");
  if (!m.min_direction.empty())
    g.put1("min_direction", m.min_direction, DType::f64, "1", "unit direction of the smallest lost displacement found");
  if (f.equilibrium.size() == m.min_offset.size()) {
    std::vector<double> x(m.min_offset.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = f.equilibrium[i] + m.min_offset[i];
    g.put1("min_state", x, DType::f64, units,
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
  g.put1("refined_start", rs, DType::i64, "1", "local search: index of the sampled direction it started from");
  g.put1("refined_radius", rr, DType::f64, "1", "local search: the smallest boundary radius it reached, scaled");
  g.put1("refined_moves", rm, DType::i64, "1", "local search: accepted improvements");
  g.put1("refined_converged", rc, DType::i8, "", "local search: 1 ended with the step below tol, 0 by the probe budget");
  g.put1("refined_simulations", rsim, DType::i64, "1", "local search: simulations");
  g.put("refined_direction", {static_cast<hsize_t>(m.refined.size()), static_cast<hsize_t>(m.dim)}, rdir, DType::f64,
        "1", "local search: the direction it reached (rows, unit vectors in scaled coordinates)");
  put_counts(g, m.counts);
  min_displacement_json(g, m);
  return g.view();
}

RegionView basin_group(const RegionFile& f, const BasinResult& b) {
  Group g("basin");
  const std::string units = join(f.state_units, ",");
  g.attr("seed", std::to_string(b.opt.seed));
  g.integer("samples", b.opt.samples);
  g.integer("begin", b.begin);
  g.integer("end", b.end);
  g.integer("converged", b.converged());
  g.attr("fraction", b.fraction());
  g.attr("ci_low", b.wilson_low());
  g.attr("ci_high", b.wilson_high());
  g.attr("ci_method", "Wilson score interval");
  g.attr("confidence", 0.95);
  g.attr("generator",
         "Philox4x32-10, key = seed, counter = (sample index, component / 2); component i = "
         "low_i + u (high_i - low_i), u from 53 bits of two output words");
  g.put1("low", b.opt.low, DType::f64, units, "box: lowest offset of each component; units per component");
  g.put1("high", b.opt.high, DType::f64, units, "box: highest offset of each component; units per component");
  put_outcomes(g, "sample_outcome", b.outcome, "Outcome of each sample, index begin + k");
  put_counts(g, b.counts);
  g.key("low", {"low"}, JsonForm::per_state_milli);
  g.key("high", {"high"}, JsonForm::per_state_milli);
  g.given("box_from_point");
  g.given("box_clips_roa");
  g.fixed("samples", b.samples());  // of this run (the file's `samples`: of the whole run)
  g.fixed("seed", b.opt.seed);
  g.key("converged", {"converged"});
  g.key("fraction", {"fraction"});
  g.key("ci_low", {"ci_low"});
  g.key("ci_high", {"ci_high"});
  g.key("sample_outcome", {"sample_outcome"}, JsonForm::outcome_names);
  g.key("outcomes", {"outcome_counts"}, JsonForm::outcome_counts);
  return g.view();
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

std::vector<RegionView> region_views(const RegionFile& f, const RegionResults& r) {
  check_state_block(f);
  const std::size_t dim = f.state_names.size();
  auto check_comp = [&](int c, const char* what) {
    if (c < 0 || static_cast<std::size_t>(c) >= dim)
      throw InputError(std::string("region file: ") + what + " component " + std::to_string(c) +
                       " out of range [0, " + std::to_string(dim - 1) + "]");
  };
  if (r.slice) {
    check_comp(r.slice->plane.comp_a, "slice");
    check_comp(r.slice->plane.comp_b, "slice");
  }
  if (r.grid) {
    check_comp(r.grid->opt.plane.comp_a, "grid");
    check_comp(r.grid->opt.plane.comp_b, "grid");
  }
  if (r.min_displacement && static_cast<std::size_t>(r.min_displacement->dim) != dim)
    throw InputError("region file: min_displacement of dimension " + std::to_string(r.min_displacement->dim) +
                     " for a state of " + std::to_string(dim));
  if (r.basin && r.basin->opt.low.size() != dim)
    throw InputError("region file: basin box of dimension " + std::to_string(r.basin->opt.low.size()) +
                     " for a state of " + std::to_string(dim));
  std::vector<RegionView> v;
  if (r.slice) v.push_back(slice_group(f, *r.slice, r.line));
  if (r.grid) v.push_back(grid_group(f, *r.grid));
  if (r.min_displacement) v.push_back(min_displacement_group(f, *r.min_displacement));
  if (r.basin) v.push_back(basin_group(f, *r.basin));
  return v;
}

void add_region_groups(RegionFile& f, const RegionResults& r) {
  for (RegionView& v : region_views(f, r)) f.groups.push_back(std::move(v.group));
}

}  // namespace roasweep
