// `roasweep slice`: the region of attraction beyond the ROA' line (issue 10, engine/region.h)
// for one configuration. The model's settings are those of `roa` (the settings schema, the
// tuning optimised unless fixed); the point is solved as `roa` solves it (tuning, ROA'),
// then the [analysis] settings' analysis runs on the loop of the tuning used, over
// --threads OpenMP threads (results identical for any count): by default the ray slice in
// --plane, --grid the quadtree grid, --analysis min_displacement / basin_fraction the
// others. Output: text (or --json) with the point's columns and the analysis's details,
// and with -o the region file (outputs/slice_file.h, format roasweep-region) that
// outputs/plot/plot_slice.py draws: ROA' and the certified inner interval ride along the
// horizontal axis when it is the ROA' line's component.
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/error.h"
#include "engine/text.h"
#include "outputs/slice_file.h"
#include "sweeps/analysis.h"
#include "sweeps/commands.h"
#include "sweeps/data_files.h"
#include "sweeps/results_schema.h"
#include "sweeps/run_results.h"
#include "sweeps/run_files.h"
#include "sweeps/version.h"

namespace roasweep {

namespace {

struct SliceCmd {
  SettingsArgs settings;
  bool grid = false;
  bool json = false;
  bool force = false;
  std::string out;
  int threads = 0;
};

// --grid and --analysis agree; the analysis the command runs goes into the given settings.
void choose_analysis(SliceCmd& c) {
  const Setting* s = find_setting(c.settings.table, "analysis", "analysis");
  if (!s) throw std::logic_error("settings table has no analysis row");
  const auto given = c.settings.raw.find(s);
  if (given == c.settings.raw.end()) {
    c.settings.raw[s] = c.grid ? "grid" : "slice";
    c.settings.flag[s] = c.grid ? "--grid" : "--analysis";
    return;
  }
  if (given->second == "roa")
    throw InputError("--analysis roa: slice computes a region (slice, grid, min_displacement, basin_fraction); "
                     "for ROA' alone use 'roasweep roa'");
  if (c.grid && given->second != "grid")
    throw InputError("give either --grid or --analysis " + given->second + ", not both");
}

// Everything the views need.
struct SliceOutput {
  const ModelSpec& spec;
  const Configured& conf;
  const PointResult& point;
  const ResultSchema& schema;
  const AnalysisRun& run;
  const StateLayout& layout;
  std::optional<CertifiedInterval> certified;  // along the plane's first component (the line's)
  bool on_line = false;                        // the plane's first component is the ROA' line's
  int threads = 1;
};

double milli(double si) { return si * 1e3; }
std::string mu(const StateLayout& l, int c) { return milli_unit(l.units[static_cast<std::size_t>(c)]); }
const std::string& nm(const StateLayout& l, int c) { return l.names[static_cast<std::size_t>(c)]; }

nlohmann::ordered_json counts_json(const OutcomeCounts& c) {
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (int i = 0; i < kNumOutcomes; ++i) o[std::string(outcome_name(static_cast<Outcome>(i)))] = c.n[i];
  return o;
}

std::string counts_text(const OutcomeCounts& c) {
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
  line(os, "area", fmt_num(s.area() * 1e6, "%.6g") + " " + mu(l, a) + "*" + mu(l, b) + " (" +
                       fmt_num(s.area_scaled(), "%.6g") + " in reference magnitudes squared)");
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
    line(os, "certified", "[-" + fmt_num(milli(o.certified->low), "%.3f") + ", " + fmt_num(milli(o.certified->high), "%.3f") +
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
  line(os, "simulations", counts_text(s.counts));
}

void print_grid_text(const SliceOutput& o, const GridSlice& g, std::ostream& os) {
  const StateLayout& l = o.layout;
  const int a = g.opt.plane.comp_a, b = g.opt.plane.comp_b;
  const std::string au = mu(l, a) + "*" + mu(l, b);
  os << " grid in (" << nm(l, a) << ", " << nm(l, b) << "):\n";
  line(os, "box", nm(l, a) + " [" + fmt_num(milli(g.opt.a_lo), "%g") + ", " + fmt_num(milli(g.opt.a_hi), "%g") + "] " +
                      mu(l, a) + ", " + nm(l, b) + " [" + fmt_num(milli(g.opt.b_lo), "%g") + ", " +
                      fmt_num(milli(g.opt.b_hi), "%g") + "] " + mu(l, b));
  const double ca = (g.opt.a_hi - g.opt.a_lo) / g.n, cb = (g.opt.b_hi - g.opt.b_lo) / g.n;
  line(os, "cells", std::to_string(g.opt.coarse) + " coarse per side, " + std::to_string(g.opt.levels) +
                        " levels: finest " + fmt_num(milli(ca), "%.4g") + " " + mu(l, a) + " x " +
                        fmt_num(milli(cb), "%.4g") + " " + mu(l, b) + (g.opt.split_on_outcome ? ", split on Outcome" : ""));
  long boundary = 0;
  for (const GridCell& c : g.leaves) boundary += c.boundary;
  line(os, "leaves", std::to_string(g.leaves.size()) + " (" + std::to_string(boundary) + " on the boundary), " +
                         std::to_string(g.point_outcome.size()) + " vertices in " + std::to_string(g.rounds) + " rounds");
  line(os, "area", fmt_num(g.area_estimate() * 1e6, "%.6g") + " " + au + " (inner " +
                       fmt_num(g.area_inner() * 1e6, "%.6g") + ", outer " + fmt_num(g.area_outer() * 1e6, "%.6g") + ")");
  if (o.certified)
    line(os, "certified", "[-" + fmt_num(milli(o.certified->low), "%.3f") + ", " + fmt_num(milli(o.certified->high), "%.3f") +
                              "] " + mu(l, a) + " along " + nm(l, a));
  line(os, "simulations", counts_text(g.counts));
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
    const RayResult& r = m.ray[static_cast<std::size_t>(m.argmin)];
    std::vector<int> comps;
    std::vector<double> off;
    for (int i = 0; i < m.dim; ++i)
      if (m.opt.scales[static_cast<std::size_t>(i)] > 0) {
        comps.push_back(i);
        off.push_back(m.min_offset[static_cast<std::size_t>(i)]);
      }
    line(os, "min radius", fmt_num(m.min_radius, "%.4g") + " reference magnitudes at direction " +
                               std::to_string(m.argmin) + ": " + offset_text(l, comps, off) + ", then " +
                               std::string(outcome_name(r.outcome)));
  }
  if (o.on_line)
    line(os, "ROA'", "[-" + fmt_num(milli(o.point.roa.low.boundary), "%.3f") + ", " +
                         fmt_num(milli(o.point.roa.high.boundary), "%.3f") + "] " + mu(l, l.line_component) + " = " +
                         fmt_num(std::min(o.point.roa.low.boundary, o.point.roa.high.boundary) /
                                     m.opt.scales[static_cast<std::size_t>(l.line_component)], "%.4g") +
                         " reference magnitudes on its shorter side");
  line(os, "simulations", counts_text(m.counts));
}

void print_basin_text(const SliceOutput& o, const BasinResult& b, std::ostream& os) {
  const StateLayout& l = o.layout;
  os << " basin-stability fraction:\n";
  std::string box;
  for (std::size_t i = 0; i < b.opt.low.size(); ++i)
    box += (i ? ", " : "") + nm(l, static_cast<int>(i)) + " [" + fmt_num(milli(b.opt.low[i]), "%g") + ", " +
           fmt_num(milli(b.opt.high[i]), "%g") + "] " + mu(l, static_cast<int>(i));
  line(os, "box", box);
  line(os, "samples", std::to_string(b.samples()) + " (Philox4x32-10, seed " + std::to_string(b.opt.seed) + ")");
  line(os, "fraction", fmt_num(b.fraction(), "%.4g") + " (" + std::to_string(b.converged()) + " converged; Wilson 95 % [" +
                           fmt_num(b.wilson_low(), "%.4g") + ", " + fmt_num(b.wilson_high(), "%.4g") + "])");
  line(os, "simulations", counts_text(b.counts));
}

nlohmann::ordered_json analysis_json(const SliceOutput& o) {
  const StateLayout& l = o.layout;
  nlohmann::ordered_json j;
  auto unit_key = [&](const std::string& n, int c) { return qualified_key(n, mu(l, c)); };
  if (o.run.slice) {
    const RaySlice& s = *o.run.slice;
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
    if (o.certified) {
      v[unit_key("certified_low", a)] = milli(o.certified->low);
      v[unit_key("certified_high", a)] = milli(o.certified->high);
    }
    v["simulations"] = s.counts.total();
    v["outcomes"] = counts_json(s.counts);
    j["slice"] = v;
  }
  if (o.run.grid) {
    const GridSlice& g = *o.run.grid;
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
    v[qualified_key("area", au)] = g.area_estimate() * 1e6;
    v[qualified_key("area_inner", au)] = g.area_inner() * 1e6;
    v[qualified_key("area_outer", au)] = g.area_outer() * 1e6;
    v["simulations"] = g.counts.total();
    v["outcomes"] = counts_json(g.counts);
    j["grid"] = v;
  }
  if (o.run.min_displacement) {
    const MinDisplacement& m = *o.run.min_displacement;
    nlohmann::ordered_json v;
    v["directions"] = m.directions();
    v["min_radius"] = m.min_radius;
    v["argmin"] = m.argmin;
    if (m.argmin >= 0) {
      v["outcome"] = std::string(outcome_name(m.ray[static_cast<std::size_t>(m.argmin)].outcome));
      nlohmann::ordered_json off;
      for (int i = 0; i < m.dim; ++i) off[unit_key(nm(l, i), i)] = milli(m.min_offset[static_cast<std::size_t>(i)]);
      v["min_offset"] = off;
    }
    nlohmann::ordered_json sc;
    for (int i = 0; i < m.dim; ++i) sc[unit_key(nm(l, i), i)] = milli(m.opt.scales[static_cast<std::size_t>(i)]);
    v["scales"] = sc;
    v["simulations"] = m.counts.total();
    v["outcomes"] = counts_json(m.counts);
    j["min_displacement"] = v;
  }
  if (o.run.basin) {
    const BasinResult& b = *o.run.basin;
    nlohmann::ordered_json v, lo, hi;
    for (std::size_t i = 0; i < b.opt.low.size(); ++i) {
      lo[unit_key(nm(l, static_cast<int>(i)), static_cast<int>(i))] = milli(b.opt.low[i]);
      hi[unit_key(nm(l, static_cast<int>(i)), static_cast<int>(i))] = milli(b.opt.high[i]);
    }
    v["low"] = lo;
    v["high"] = hi;
    v["samples"] = b.samples();
    v["seed"] = b.opt.seed;
    v["converged"] = b.converged();
    v["fraction"] = b.fraction();
    v["wilson_low"] = b.wilson_low();
    v["wilson_high"] = b.wilson_high();
    v["outcomes"] = counts_json(b.counts);
    j["basin"] = v;
  }
  return j;
}

RegionFile region_file(const SliceOutput& o, const ClosedLoop& loop, const SliceCmd& c) {
  RegionFile f;
  std::string given;
  for (const auto& [s, text] : c.settings.raw) given += (given.empty() ? "" : " ") + c.settings.flag.at(s) + " " + text;
  f.root = {
      ResultAttr::txt("program", "roasweep slice"),
      ResultAttr::txt("program_version", kVersion),
      ResultAttr::txt("git_commit", kGitCommit),
      ResultAttr::txt("date_utc", utc_now()),
      ResultAttr::txt("host", host_name()),
      ResultAttr::integer("threads", o.threads),
      ResultAttr::txt("model", o.spec.name),
      ResultAttr::txt("model_source", o.spec.source),
      ResultAttr::txt("settings", given),
      ResultAttr::txt("analysis", analysis_name(o.run.plan.kind)),
      ResultAttr::real("roa_tol_m", o.conf.solve.roa.tol),
      ResultAttr::txt("status", status_text(o.point.status)),
  };
  if (o.spec.tuning) {
    f.root.push_back(ResultAttr::txt("tuning_name", o.spec.tuning->name));
    f.root.push_back(ResultAttr::real("tuning", o.point.tuning));
    f.root.push_back(ResultAttr::txt("tuning_mode", o.point.optimized ? "optimize" : "fixed"));
  }
  for (const ParamSpec& p : o.spec.params) {
    if (!o.conf.params.has(p.name)) continue;
    if (p.kind == ParamSpec::Kind::text) {
      f.model.push_back(ResultAttr::txt(p.name, o.conf.params.text(p.name)));
    } else {
      f.model.push_back(ResultAttr::real(p.name, o.conf.params.number(p.name)));
      f.model.push_back(ResultAttr::txt(p.name + "_units", p.si_unit.empty() ? "1" : p.si_unit));
    }
  }
  set_state(f, loop);
  if (o.run.slice) f.slice = &*o.run.slice;
  if (o.run.grid) f.grid = &*o.run.grid;
  if (o.run.min_displacement) f.min_displacement = &*o.run.min_displacement;
  if (o.run.basin) f.basin = &*o.run.basin;
  if (o.on_line && (o.run.slice || o.run.grid)) {
    f.line.roa_x_L = o.point.roa.low.boundary;
    f.line.roa_x_H = o.point.roa.high.boundary;
    if (o.certified) {
      f.line.certified_low = o.certified->low;
      f.line.certified_high = o.certified->high;
    }
  }
  return f;
}

int run_slice(SliceCmd& c, const CLI::App& sub, const ModelSpec& spec) {
  const auto t0 = std::chrono::steady_clock::now();
  choose_analysis(c);
  if (!c.out.empty()) {
    if (file_exists(c.out) && !c.force) throw InputError("-o " + c.out + " exists; give --force to overwrite it");
    check_output_path(c.out, "", "-o: ");
  }
  const Configured conf = resolve_settings(c.settings, sub);
  FileDataSource data;
  Integrator integ;
  // The point as roa solves it (tuning, ROA'); the analysis runs below on all threads.
  SolveSettings st = conf.solve;
  st.analysis.kind = AnalysisKind::roa;
  PointResult point = solve_point(spec, conf.params, data, st, integ);
  const auto system = spec.build(conf.params, data);
  const auto loop = conf.solve.gains.empty() ? system->close(point.tuning) : system->close_gains(conf.solve.gains);
  const int threads = c.threads > 0 ? c.threads : omp_get_max_threads();
  // Runs classified as the ROA' search classifies them (undecided runs extended).
  const AnalysisRun run = run_analysis(*loop, conf.solve.analysis, classifying_options(conf.solve.integ, conf.solve.roa),
                                       RegionExec{threads, nullptr});
  point.region = run.summary;
  flag_analysis(run.summary, point);
  const StateLayout layout = layout_of(*loop);
  const bool on_line = run.plan.slice.plane.comp_a == loop->line_component();
  std::optional<CertifiedInterval> certified;
  if (on_line && (run.slice || run.grid)) certified = loop->certified_interval();
  point.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const ResultSchema schema = result_schema(spec, point.derived, conf.solve);
  const SliceOutput o{spec, conf, point, schema, run, layout, certified, on_line, threads};
  if (!c.out.empty()) write_region_file(c.out, region_file(o, *loop, c));
  const PointView v{spec, conf.params, conf.solve, point};
  if (c.json) {
    nlohmann::ordered_json j = point_json(schema, v);
    const nlohmann::ordered_json details = analysis_json(o);
    for (const auto& [k, val] : details.items()) j[k] = val;
    j["threads"] = threads;
    if (!c.out.empty()) j["out"] = c.out;
    std::cout << j.dump(2) << "\n";
  } else {
    std::ostringstream head;
    print_point_text(schema, v, head);
    std::string text = head.str();
    if (text.rfind("roasweep roa:", 0) == 0) text.replace(0, 13, "roasweep slice:");
    std::cout << text;
    if (run.slice) print_slice_text(o, *run.slice, std::cout);
    if (run.grid) print_grid_text(o, *run.grid, std::cout);
    if (run.min_displacement) print_min_text(o, *run.min_displacement, std::cout);
    if (run.basin) print_basin_text(o, *run.basin, std::cout);
    line(std::cout, "threads", std::to_string(threads) + " (results do not depend on it)");
    if (!c.out.empty()) line(std::cout, "output", c.out + " (outputs/plot/plot_slice.py draws it)");
  }
  return point.status != kStatusOk ? 1 : 0;
}

}  // namespace

void add_slice_command(CLI::App& app, std::function<int()>& action, const ModelSpec& spec) {
  auto cmd = std::make_shared<SliceCmd>();
  CLI::App* sub = app.add_subcommand(
      "slice", "the region of attraction in a plane through the equilibrium (rays, or --grid), or another "
               "[analysis] (min_displacement, basin_fraction), at the tuning 'roa' would use");
  sub->allow_extras();
  add_settings_options(*sub, cmd->settings, spec);
  const std::string g = "Slice output";
  sub->add_flag("--grid", cmd->grid, "the quadtree grid in --plane instead of rays (the same as --analysis grid)")
      ->group(g);
  sub->add_option("-o,--output", cmd->out,
                  "write the region file (HDF5, format roasweep-region: outputs/slice_file.h) to this path")
      ->type_name("OUT.h5")->group(g);
  sub->add_flag("--force", cmd->force, "overwrite an existing -o file")->group(g);
  sub->add_flag("--json", cmd->json, "print one JSON object: the keys of 'roa --json' and the analysis's details")
      ->group(g);
  sub->add_option("--threads", cmd->threads,
                  "worker threads (OpenMP), one ray, vertex or block of samples per job; results do not depend "
                  "on it [default: all cores, OMP_NUM_THREADS if set]")
      ->check(CLI::Range(1, 4096))->group(g);
  sub->footer("Plane and state quantities in thousandths of the SI unit of each component (mm, mm/s, mA, mm*s); "
              "radii in reference magnitudes (--scales).\nExit status: 0 ok, 1 a result that carries a status "
              "flag (as roa; solver failures of the analysis too), 2 bad input.");
  sub->callback([cmd, &action, sub, &spec] {
    action = [cmd, sub, &spec]() -> int { return run_slice(*cmd, *sub, spec); };
  });
}

}  // namespace roasweep
