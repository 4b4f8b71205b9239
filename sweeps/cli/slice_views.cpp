#include "sweeps/cli/slice_views.h"

#include <cmath>
#include <map>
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

// What the JSON view states beyond the region file (JsonForm::given keys of the region
// schema): how a box was chosen, and the command lines that replay a boundary point.
std::map<std::string, nlohmann::ordered_json> given_keys(const SliceOutput& o, const std::string& group) {
  std::map<std::string, nlohmann::ordered_json> g;
  if (group == "grid") g["box_from_point"] = o.run.plan.grid_box_default;
  if (group == "basin") {
    g["box_from_point"] = o.run.plan.basin_box_default;
    g["box_clips_roa"] = o.run.summary.region_limited;
  }
  if (group == "min_displacement" && o.run.min_displacement && o.run.min_displacement->argmin >= 0) {
    const MinDisplacement& m = *o.run.min_displacement;
    g["replay_converges"] = replay_text(o.loop, o.layout, m.min_offset);
    if (std::isfinite(m.min_ray.lost) && m.min_radius > 0) {
      std::vector<double> lost(m.min_offset.size());
      for (std::size_t i = 0; i < lost.size(); ++i) lost[i] = m.min_offset[i] * (m.min_ray.lost / m.min_radius);
      g["replay_lost"] = replay_text(o.loop, o.layout, lost);
    }
  }
  return g;
}

}  // namespace

RegionResults region_results(const SliceOutput& o) {
  RegionResults r;
  if (o.run.slice) r.slice = &*o.run.slice;
  if (o.run.grid) r.grid = &*o.run.grid;
  if (o.run.min_displacement) r.min_displacement = &*o.run.min_displacement;
  if (o.run.basin) r.basin = &*o.run.basin;
  if (o.on_line && (o.run.slice || o.run.grid)) {
    r.line.roa_x_L = o.point.roa.low.boundary;
    r.line.roa_x_H = o.point.roa.high.boundary;
    if (o.certified) {
      r.line.certified_low = o.certified->low;
      r.line.certified_high = o.certified->high;
    }
  }
  return r;
}

nlohmann::ordered_json analysis_json(const SliceOutput& o) {
  RegionFile f;
  set_state(f, o.loop);
  nlohmann::ordered_json j;
  for (const RegionView& v : region_views(f, region_results(o)))
    j[v.group.name] = region_json(v, f, given_keys(o, v.group.name));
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
