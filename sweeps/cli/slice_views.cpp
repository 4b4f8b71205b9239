#include "sweeps/cli/slice_views.h"

#include <cmath>
#include <utility>

#include "engine/interval.h"
#include "engine/text.h"

namespace roasweep {

namespace {

double milli(double si) { return si * 1e3; }
// A proven bound in milli-units, rounded inward (never above the proven value).
std::string milli_down(double si) { return fixed_toward_zero(mul_down(si, 1e3), 3); }

std::string mu(const StateLayout& l, int c) { return milli_unit(l.units[static_cast<std::size_t>(c)]); }
const std::string& nm(const StateLayout& l, int c) { return l.names[static_cast<std::size_t>(c)]; }

nlohmann::ordered_json counts_json(const OutcomeCounts& c) {
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (int i = 0; i < kNumOutcomes; ++i) o[std::string(outcome_name(static_cast<Outcome>(i)))] = c.n[i];
  return o;
}

std::string slice_counts_text(const OutcomeCounts& c) {
  std::string oc;
  for (int i = 0; i < kNumOutcomes; ++i)
    if (c.n[i]) oc += (oc.empty() ? "" : ", ") + std::string(outcome_name(static_cast<Outcome>(i))) + " " + std::to_string(c.n[i]);
  return std::to_string(c.total()) + " (" + oc + ")";
}

// The +a and -a rays (ray 0 and ray N/2 of an even count), SI along a; NaN when odd.
std::pair<double, double> axis_rays(const RaySlice& s) {
  const std::size_t n = s.ray.size();
  if (n % 2) return {NAN, NAN};
  return {s.ray[0].radius * s.plane.scale_a, s.ray[n / 2].radius * s.plane.scale_a};
}

std::string offset_text(const StateLayout& l, const std::vector<int>& comps, const std::vector<double>& si) {
  std::string names, values;
  for (std::size_t k = 0; k < comps.size(); ++k) {
    names += (k ? ", " : "") + nm(l, comps[k]);
    values += (k ? ", " : "") + fmt_num(milli(si[k]), "%.4g") + " " + mu(l, comps[k]);
  }
  return "(" + names + ") = (" + values + ")";
}

// The initial state equilibrium + offset (SI, dim values) as `simulate --state` reads it.
std::string replay_text(const ClosedLoop& loop, const StateLayout& l, const std::vector<double>& offset) {
  std::vector<double> x(offset.size());
  loop.offset_state(offset.data(), x.data());
  return "--state " + state_assignments(l.names, l.units, x);
}

void line(std::ostream& os, const std::string& k, const std::string& v) {
  os << "  " << k << std::string(k.size() < 18 ? 18 - k.size() : 1, ' ') << v << "\n";
}

std::string search_text(const RaySearchOptions& s) {
  return "scan step " + fmt_num(s.scan_step, "%g") + ", growth " + fmt_num(s.scan_growth, "%g") + ", max " +
         fmt_num(s.scan_max, "%g") + ", tol " + fmt_num(s.tol, "%g") + ", beyond " + fmt_num(s.beyond_factor, "%g") +
         "x (reference magnitudes)";
}

void print_slice_text(const SliceOutput& o, const RaySlice& s, std::ostream& os) {
  const StateLayout& l = o.layout;
  const int a = s.plane.comp_a, b = s.plane.comp_b;
  os << " slice in (" << nm(l, a) << ", " << nm(l, b) << "):\n";
  line(os, "scales", fmt_num(milli(s.plane.scale_a), "%g") + " " + mu(l, a) + ", " + fmt_num(milli(s.plane.scale_b), "%g") +
                         " " + mu(l, b) + " (reference magnitudes: radii are in these)");
  line(os, "rays", std::to_string(s.ray.size()) + "; " + search_text(s.search));
  long limited_rays = 0;
  for (const RayResult& r : s.ray) limited_rays += (r.flags & kRayLimited) != 0;
  line(os, "area", fmt_num(s.area() * 1e6, "%.6g") + " " + mu(l, a) + "*" + mu(l, b) + " (" +
                       fmt_num(s.area_scaled(), "%.6g") + " in reference magnitudes squared): " +
                       (limited_rays ? "a lower bound, " + std::to_string(limited_rays) +
                                           " rays converged up to ray_scan_max (status region_limited)"
                                     : std::string("the polygon of the ray boundaries, each to ray_tol")));
  std::size_t kmin = 0, kmax = 0;
  for (std::size_t k = 0; k < s.ray.size(); ++k) {
    if (s.ray[k].radius < s.ray[kmin].radius) kmin = k;
    if (s.ray[k].radius > s.ray[kmax].radius) kmax = k;
  }
  for (const auto& [label, k] : {std::pair{"smallest radius", kmin}, std::pair{"largest radius", kmax}}) {
    const RayResult& r = s.ray[k];
    line(os, label, fmt_num(r.radius, "%.4g") + " at ray " + std::to_string(k) + ": " +
                        offset_text(l, {a, b}, {s.boundary_a[k], s.boundary_b[k]}) + ", " +
                        (r.flags & kRayLimited ? std::string("converged up to ray_scan_max (limited)")
                                               : "then " + std::string(outcome_name(r.outcome))));
    std::vector<double> off(static_cast<std::size_t>(o.loop.dim()), 0.0);
    off[static_cast<std::size_t>(a)] = s.boundary_a[k];
    off[static_cast<std::size_t>(b)] = s.boundary_b[k];
    line(os, "", "converges: " + replay_text(o.loop, l, off));
    if (std::isfinite(r.lost) && r.radius > 0) {
      for (double& x : off) x *= r.lost / r.radius;
      line(os, "", "lost: " + replay_text(o.loop, l, off));
    }
  }
  const auto [plus, minus] = axis_rays(s);
  if (!std::isnan(plus)) {
    std::string t = fmt_num(milli(plus), "%.3f") + " / " + fmt_num(milli(minus), "%.3f") + " " + mu(l, a);
    if (o.on_line)
      t += "  (ROA' x_H " + fmt_num(milli(o.point.roa.high.boundary), "%.3f") + ", x_L " +
           fmt_num(milli(o.point.roa.low.boundary), "%.3f") + " " + mu(l, a) + ")";
    line(os, "+" + nm(l, a) + " / -" + nm(l, a) + " rays", t);
  }
  if (o.certified)
    line(os, "certified", "[-" + milli_down(o.certified->low) + ", " + milli_down(o.certified->high) +
                              "] " + mu(l, a) + " along " + nm(l, a) + " (proven inner interval of ROA': " +
                              o.certified->proof.substr(0, o.certified->proof.find(';')) + ")");
  std::string limited, gaps;
  long n_lim = 0, n_gap = 0, n_fail = 0;
  for (std::size_t k = 0; k < s.ray.size(); ++k) {
    if (s.ray[k].flags & kRayLimited) limited += (n_lim++ ? " " : "") + std::to_string(k);
    if (s.ray[k].flags & kRayNotInterval) gaps += (n_gap++ ? " " : "") + std::to_string(k);
    n_fail += (s.ray[k].flags & kRaySolverFailure) != 0;
  }
  line(os, "flags", std::to_string(n_lim) + " limited" + (n_lim ? " (rays " + limited + ")" : "") + ", " +
                        std::to_string(n_gap) + " not an interval" + (n_gap ? " (rays " + gaps + ")" : "") + ", " +
                        std::to_string(n_fail) + " with solver failures");
  line(os, "simulations", slice_counts_text(s.counts));
}

void print_grid_text(const SliceOutput& o, const GridSlice& g, std::ostream& os) {
  const StateLayout& l = o.layout;
  const int a = g.opt.plane.comp_a, b = g.opt.plane.comp_b;
  const std::string au = mu(l, a) + "*" + mu(l, b);
  os << " grid in (" << nm(l, a) << ", " << nm(l, b) << "):\n";
  line(os, "box", nm(l, a) + " [" + fmt_num(milli(g.opt.a_lo), "%.4g") + ", " + fmt_num(milli(g.opt.a_hi), "%.4g") + "] " +
                      mu(l, a) + ", " + nm(l, b) + " [" + fmt_num(milli(g.opt.b_lo), "%.4g") + ", " +
                      fmt_num(milli(g.opt.b_hi), "%.4g") + "] " + mu(l, b) +
                      (o.run.plan.grid_box_default ? " (from the point: a 16-ray pilot slice's extent x 1.25)" : " (given)"));
  const double ca = (g.opt.a_hi - g.opt.a_lo) / g.n, cb = (g.opt.b_hi - g.opt.b_lo) / g.n;
  line(os, "cells", std::to_string(g.opt.coarse) + " coarse per side, " + std::to_string(g.opt.levels) +
                        " levels: finest " + fmt_num(milli(ca), "%.4g") + " " + mu(l, a) + " x " +
                        fmt_num(milli(cb), "%.4g") + " " + mu(l, b) + (g.opt.split_on_outcome ? ", split on Outcome" : ""));
  long boundary = 0;
  for (const GridCell& c : g.leaves) boundary += c.boundary;
  line(os, "leaves", std::to_string(g.leaves.size()) + " (" + std::to_string(boundary) + " on the boundary), " +
                         std::to_string(g.point_outcome.size()) + " vertices in " + std::to_string(g.rounds) + " rounds");
  line(os, "area", fmt_num(g.area_estimate() * 1e6, "%.6g") + " " + au + " (inner " +
                       fmt_num(g.area_inner() * 1e6, "%.6g") + ", outer " + fmt_num(g.area_outer() * 1e6, "%.6g") + ")" +
                       (g.clipped_vertices() ? ": lower bounds, the converged set reaches the box (" +
                                                   std::to_string(g.clipped_vertices()) +
                                                   " converged vertices on its edge; status region_limited)"
                                             : ": the converged set lies inside the box"));
  if (o.certified)
    line(os, "certified", "[-" + milli_down(o.certified->low) + ", " + milli_down(o.certified->high) +
                              "] " + mu(l, a) + " along " + nm(l, a));
  line(os, "simulations", slice_counts_text(g.counts));
}

void print_min_text(const SliceOutput& o, const MinDisplacement& m, std::ostream& os) {
  const StateLayout& l = o.layout;
  os << " smallest lost displacement:\n";
  std::string sc;
  for (std::size_t i = 0; i < m.opt.scales.size(); ++i)
    sc += (i ? ", " : "") + nm(l, static_cast<int>(i)) + " " + fmt_num(milli(m.opt.scales[i]), "%g") + " " +
          mu(l, static_cast<int>(i));
  line(os, "scales", sc + " (0: not displaced)");
  line(os, "directions", std::to_string(m.directions()) + (m.opt.include_axes ? " (the axes first, then " : " (") +
                             std::to_string(m.opt.directions) + " Halton points); " + search_text(m.opt.search));
  if (m.argmin >= 0) {
    const RayResult& r = m.min_ray;
    std::vector<int> comps;
    std::vector<double> off;
    for (int i = 0; i < m.dim; ++i)
      if (m.opt.scales[static_cast<std::size_t>(i)] > 0) {
        comps.push_back(i);
        off.push_back(m.min_offset[static_cast<std::size_t>(i)]);
      }
    line(os, "sampled", fmt_num(m.sample_min_radius, "%.4g") + " reference magnitudes at direction " +
                            std::to_string(m.argmin) + " (the smallest over the sampled directions)");
    long moves = 0, sims = 0, unconverged = 0;
    for (const RefinedDirection& d : m.refined) {
      moves += d.moves;
      sims += d.counts.total();
      unconverged += !d.converged;
    }
    line(os, "refined", std::to_string(m.refined.size()) + " local searches from the best sampled directions: " +
                            std::to_string(moves) + " moves, " + std::to_string(sims) + " simulations" +
                            (unconverged ? ", " + std::to_string(unconverged) + " stopped by the probe budget"
                                         : ", each to a step below ray_tol"));
    line(os, "min radius", fmt_num(m.min_radius, "%.4g") +
                               " reference magnitudes: the smallest lost displacement found (an upper bound on the "
                               "true minimum), at " + offset_text(l, comps, off) + ", then " +
                               (r.flags & kRayLimited ? std::string("nothing lost up to ray_scan_max (a lower bound; status region_limited)")
                                                      : std::string(outcome_name(r.outcome))));
    line(os, "converges", replay_text(o.loop, l, m.min_offset) + " (the last converging start)");
    if (std::isfinite(r.lost)) {
      std::vector<double> lost(m.min_offset.size());
      for (std::size_t i = 0; i < lost.size(); ++i) lost[i] = m.min_offset[i] * (r.lost / m.min_radius);
      line(os, "lost", replay_text(o.loop, l, lost) + " (the start within ray_tol beyond it, " +
                           std::string(outcome_name(r.outcome)) + ")");
    }
  }
  if (o.on_line)
    line(os, "ROA'", "[-" + fmt_num(milli(o.point.roa.low.boundary), "%.3f") + ", " +
                         fmt_num(milli(o.point.roa.high.boundary), "%.3f") + "] " + mu(l, l.line_component) + " = " +
                         fmt_num(std::min(o.point.roa.low.boundary, o.point.roa.high.boundary) /
                                     m.opt.scales[static_cast<std::size_t>(l.line_component)], "%.4g") +
                         " reference magnitudes on its shorter side");
  line(os, "simulations", slice_counts_text(m.counts));
}

void print_basin_text(const SliceOutput& o, const BasinResult& b, std::ostream& os) {
  const StateLayout& l = o.layout;
  os << " basin-stability fraction:\n";
  std::string box;
  for (std::size_t i = 0; i < b.opt.low.size(); ++i)
    box += (i ? ", " : "") + nm(l, static_cast<int>(i)) + " [" + fmt_num(milli(b.opt.low[i]), "%g") + ", " +
           fmt_num(milli(b.opt.high[i]), "%g") + "] " + mu(l, static_cast<int>(i));
  line(os, "box", box + (o.run.plan.basin_box_default && o.point.roa.low.boundary > 0 && o.point.roa.high.boundary > 0
                              ? " (from the point: ROA' x 1.25 along the line, the same scaled extent in the others)"
                              : o.run.plan.basin_box_default ? " (+-scales: ROA' is empty)" : " (given)"));
  if (o.run.summary.region_limited)
    line(os, "clipped", "the box does not contain ROA' along the line (status region_limited): the fraction is of "
                        "the box, not of the region");
  line(os, "samples", std::to_string(b.samples()) + " (Philox4x32-10, seed " + std::to_string(b.opt.seed) + ")");
  line(os, "fraction", fmt_num(b.fraction(), "%.4g") + " (" + std::to_string(b.converged()) + " converged; Wilson 95 % [" +
                           fmt_num(b.wilson_low(), "%.4g") + ", " + fmt_num(b.wilson_high(), "%.4g") + "])");
  line(os, "simulations", slice_counts_text(b.counts));
}

nlohmann::ordered_json slice_json(const SliceOutput& o, const RaySlice& s) {
  const StateLayout& l = o.layout;
  auto unit_key = [&](const std::string& n, int c) { return qualified_key(n, mu(l, c)); };
  const int a = s.plane.comp_a, b = s.plane.comp_b;
  nlohmann::ordered_json v;
  v["plane"] = {nm(l, a), nm(l, b)};
  v["units"] = {mu(l, a), mu(l, b)};
  v["scales"] = {milli(s.plane.scale_a), milli(s.plane.scale_b)};
  v["rays"] = s.ray.size();
  std::vector<double> radius, ba, bb;
  std::vector<std::string> outcome, flags;
  for (std::size_t k = 0; k < s.ray.size(); ++k) {
    radius.push_back(s.ray[k].radius);
    outcome.emplace_back(outcome_name(s.ray[k].outcome));
    flags.push_back(ray_flags_text(s.ray[k].flags));
    ba.push_back(milli(s.boundary_a[k]));
    bb.push_back(milli(s.boundary_b[k]));
  }
  v["angle_rad"] = s.angle;
  v["radius"] = radius;
  v["outcome"] = outcome;
  v["flags"] = flags;
  v[unit_key("boundary_" + nm(l, a), a)] = ba;
  v[unit_key("boundary_" + nm(l, b), b)] = bb;
  const auto [plus, minus] = axis_rays(s);
  if (!std::isnan(plus)) {
    v[unit_key("ray_plus_" + nm(l, a), a)] = milli(plus);
    v[unit_key("ray_minus_" + nm(l, a), a)] = milli(minus);
  }
  v[qualified_key("area", mu(l, a) + "*" + mu(l, b))] = s.area() * 1e6;
  v["area_scaled"] = s.area_scaled();
  long lim = 0;
  std::vector<int> limited;
  for (const RayResult& r : s.ray) {
    limited.push_back((r.flags & kRayLimited) ? 1 : 0);
    lim += limited.back();
  }
  v["limited"] = limited;
  v["area_kind"] = lim ? "lower_bound" : "boundary";
  if (o.certified) {
    v[unit_key("certified_low", a)] = mul_down(o.certified->low, 1e3);
    v[unit_key("certified_high", a)] = mul_down(o.certified->high, 1e3);
  }
  v["simulations"] = s.counts.total();
  v["outcomes"] = counts_json(s.counts);
  return v;
}

nlohmann::ordered_json grid_json(const SliceOutput& o, const GridSlice& g) {
  const StateLayout& l = o.layout;
  auto unit_key = [&](const std::string& n, int c) { return qualified_key(n, mu(l, c)); };
  const int a = g.opt.plane.comp_a, b = g.opt.plane.comp_b;
  const std::string au = mu(l, a) + "*" + mu(l, b);
  nlohmann::ordered_json v;
  v["plane"] = {nm(l, a), nm(l, b)};
  v["units"] = {mu(l, a), mu(l, b)};
  v["box"] = {milli(g.opt.a_lo), milli(g.opt.a_hi), milli(g.opt.b_lo), milli(g.opt.b_hi)};
  v["coarse"] = g.opt.coarse;
  v["levels"] = g.opt.levels;
  v["n"] = g.n;
  v["rounds"] = g.rounds;
  v["vertices"] = g.point_outcome.size();
  v["leaves"] = g.leaves.size();
  long boundary = 0;
  for (const GridCell& c : g.leaves) boundary += c.boundary;
  v["boundary_leaves"] = boundary;
  v["box_from_point"] = o.run.plan.grid_box_default;
  v["clipped_vertices"] = g.clipped_vertices();
  {
    std::vector<double> pa, pb, alo, ahi, blo, bhi;
    std::vector<std::string> po, lo;
    std::vector<int> lb;
    for (std::size_t k = 0; k < g.point_i.size(); ++k) {
      pa.push_back(milli(g.a_of(g.point_i[k])));
      pb.push_back(milli(g.b_of(g.point_j[k])));
      po.emplace_back(outcome_name(g.point_outcome[k]));
    }
    for (const GridCell& c : g.leaves) {
      alo.push_back(milli(g.a_of(c.i)));
      ahi.push_back(milli(g.a_of(c.i + c.size)));
      blo.push_back(milli(g.b_of(c.j)));
      bhi.push_back(milli(g.b_of(c.j + c.size)));
      lo.emplace_back(c.outcome >= 0 ? outcome_name(static_cast<Outcome>(c.outcome)) : "mixed");
      lb.push_back(c.boundary ? 1 : 0);
    }
    v[unit_key("vertex_" + nm(l, a), a)] = pa;
    v[unit_key("vertex_" + nm(l, b), b)] = pb;
    v["vertex_outcome"] = po;
    v[unit_key("cell_" + nm(l, a) + "_low", a)] = alo;
    v[unit_key("cell_" + nm(l, a) + "_high", a)] = ahi;
    v[unit_key("cell_" + nm(l, b) + "_low", b)] = blo;
    v[unit_key("cell_" + nm(l, b) + "_high", b)] = bhi;
    v["cell_outcome"] = lo;
    v["cell_boundary"] = lb;
  }
  v["area_kind"] = g.clipped_vertices() ? "lower_bound" : "boundary";
  v[qualified_key("area", au)] = g.area_estimate() * 1e6;
  v[qualified_key("area_inner", au)] = g.area_inner() * 1e6;
  v[qualified_key("area_outer", au)] = g.area_outer() * 1e6;
  v["simulations"] = g.counts.total();
  v["outcomes"] = counts_json(g.counts);
  return v;
}

nlohmann::ordered_json min_displacement_json(const SliceOutput& o, const MinDisplacement& m) {
  const StateLayout& l = o.layout;
  auto unit_key = [&](const std::string& n, int c) { return qualified_key(n, mu(l, c)); };
  nlohmann::ordered_json v;
  v["directions"] = m.directions();
  v["min_radius"] = m.min_radius;
  v["min_radius_kind"] = (m.min_ray.flags & kRayLimited) ? "lower_bound" : "upper_bound";
  v["sampled_min_radius"] = m.sample_min_radius;
  v["argmin"] = m.argmin;
  v["min_refined"] = m.min_refined;
  if (m.argmin >= 0) {
    v["outcome"] = std::string(outcome_name(m.min_ray.outcome));
    nlohmann::ordered_json off, st;
    std::vector<double> x(m.min_offset.size());
    o.loop.offset_state(m.min_offset.data(), x.data());
    for (int i = 0; i < m.dim; ++i) {
      off[unit_key(nm(l, i), i)] = milli(m.min_offset[static_cast<std::size_t>(i)]);
      st[unit_key(nm(l, i), i)] = milli(x[static_cast<std::size_t>(i)]);
    }
    v["min_offset"] = off;
    v["min_state"] = st;
    v["replay_converges"] = replay_text(o.loop, l, m.min_offset);
    if (std::isfinite(m.min_ray.lost) && m.min_radius > 0) {
      std::vector<double> lost(m.min_offset.size());
      for (std::size_t i = 0; i < lost.size(); ++i) lost[i] = m.min_offset[i] * (m.min_ray.lost / m.min_radius);
      v["replay_lost"] = replay_text(o.loop, l, lost);
    }
  }
  nlohmann::ordered_json refined = nlohmann::ordered_json::array();
  for (const RefinedDirection& d : m.refined)
    refined.push_back({{"start", d.start}, {"radius", d.ray.radius}, {"moves", d.moves}, {"step_rad", d.step},
                       {"converged", d.converged}, {"simulations", d.counts.total()}});
  v["refined"] = refined;
  nlohmann::ordered_json sc;
  for (int i = 0; i < m.dim; ++i) sc[unit_key(nm(l, i), i)] = milli(m.opt.scales[static_cast<std::size_t>(i)]);
  v["scales"] = sc;
  v["simulations"] = m.counts.total();
  v["outcomes"] = counts_json(m.counts);
  return v;
}

nlohmann::ordered_json basin_json(const SliceOutput& o, const BasinResult& b) {
  const StateLayout& l = o.layout;
  auto unit_key = [&](const std::string& n, int c) { return qualified_key(n, mu(l, c)); };
  nlohmann::ordered_json v, lo, hi;
  for (std::size_t i = 0; i < b.opt.low.size(); ++i) {
    lo[unit_key(nm(l, static_cast<int>(i)), static_cast<int>(i))] = milli(b.opt.low[i]);
    hi[unit_key(nm(l, static_cast<int>(i)), static_cast<int>(i))] = milli(b.opt.high[i]);
  }
  v["low"] = lo;
  v["high"] = hi;
  v["box_from_point"] = o.run.plan.basin_box_default;
  v["box_clips_roa"] = o.run.summary.region_limited;
  v["samples"] = b.samples();
  v["seed"] = b.opt.seed;
  v["converged"] = b.converged();
  v["fraction"] = b.fraction();
  v["ci_low"] = b.wilson_low();
  v["ci_high"] = b.wilson_high();
  std::vector<std::string> so;
  for (Outcome oc : b.outcome) so.emplace_back(outcome_name(oc));
  v["sample_outcome"] = so;
  v["outcomes"] = counts_json(b.counts);
  return v;
}

}  // namespace

nlohmann::ordered_json analysis_json(const SliceOutput& o) {
  nlohmann::ordered_json j;
  if (o.run.slice) j["slice"] = slice_json(o, *o.run.slice);
  if (o.run.grid) j["grid"] = grid_json(o, *o.run.grid);
  if (o.run.min_displacement) j["min_displacement"] = min_displacement_json(o, *o.run.min_displacement);
  if (o.run.basin) j["basin"] = basin_json(o, *o.run.basin);
  return j;
}

void print_analysis_text(const SliceOutput& o, std::ostream& os) {
  if (o.run.slice) print_slice_text(o, *o.run.slice, os);
  if (o.run.grid) print_grid_text(o, *o.run.grid, os);
  if (o.run.min_displacement) print_min_text(o, *o.run.min_displacement, os);
  if (o.run.basin) print_basin_text(o, *o.run.basin, os);
}

void print_slice_line(std::ostream& os, const std::string& label, const std::string& value) { line(os, label, value); }

}  // namespace roasweep
