#include "engine/region.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "engine/error.h"
#include "engine/line_search.h"
#include "engine/scheduler.h"
#include "engine/text.h"

namespace roasweep {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

bool positive(double v) { return std::isfinite(v) && v > 0; }

// The jobs 0..n−1 of one analysis: serially on exec.integrator, or over the scheduler's
// threads. job(i, integ) writes its own result slot i (distinct slots: no data race).
template <class Job>
void for_each_job(std::size_t n, const RegionExec& exec, Job&& job) {
  if (exec.integrator) {
    for (std::size_t i = 0; i < n; ++i) job(i, *exec.integrator);
    return;
  }
  run_jobs(
      n, exec.threads,
      [&](std::size_t i, Integrator& integ) {
        job(i, integ);
        return 0;
      },
      [](std::size_t, int) {}, [] { return false; });
}

// One simulation from equilibrium + offset.
Outcome simulate_offset(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                        const double* offset, double* x0, OutcomeCounts& counts) {
  loop.offset_state(offset, x0);
  const RunResult r = integ.run(loop, x0, iopt);
  counts.add(r.outcome, r.message);
  return r.outcome;
}

// The ray search of RaySearchOptions; probe(r) simulates the start at scaled radius r.
template <class Probe>
RayResult search_ray(Probe&& probe, const RaySearchOptions& o) {
  namespace ls = line_search;
  RayResult res;
  Outcome last = Outcome::converged, outside = Outcome::converged;
  auto converges = [&](double r) {
    last = probe(r, res.counts);
    if (last == Outcome::solver_failure) res.flags |= kRaySolverFailure;
    return last == Outcome::converged;
  };
  auto keep = [&] { outside = last; };
  // Outward scan: every scan point inside the boundary converges (the inside half of the
  // interval check), as in find_roa_side's plain path.
  long k_out = 0;  // index of the first failing scan point
  ls::Bracket<double> b = ls::scan(converges, [&](long k) { return o.scan_point(k); }, 1, 0.0, o.scan_max, keep, &k_out);
  if (!b.found) {
    res.radius = b.lo;
    res.flags |= kRayLimited;
    res.outcome = Outcome::converged;
    return res;
  }
  ls::bisect(converges, b, o.tol, keep);
  res.radius = b.lo;
  res.lost = b.hi;
  res.outcome = outside;
  // Second crossing: scan points beyond the boundary up to beyond_factor × boundary.
  const double end = std::min(o.scan_max, o.beyond_factor * std::max(res.radius, o.scan_step));
  long k = k_out;
  if (const auto gap = ls::first_converging_beyond(converges, o.scan_point(k),
                                                   [&](double) { return o.scan_point(++k); }, end, b.hi)) {
    res.flags |= kRayNotInterval;
    res.gap = *gap;
  }
  return res;
}

// The search along the scaled unit vector dir (dim values) with per-component scales.
RayResult search_direction(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                           const double* dir, const double* scale, const RaySearchOptions& o) {
  const int n = loop.dim();
  std::vector<double> offset(static_cast<std::size_t>(n)), x0(static_cast<std::size_t>(n));
  return search_ray(
      [&](double r, OutcomeCounts& counts) {
        for (int i = 0; i < n; ++i) offset[static_cast<std::size_t>(i)] = r * dir[i] * scale[i];
        return simulate_offset(loop, integ, iopt, offset.data(), x0.data(), counts);
      },
      o);
}

double shoelace(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  const std::size_t n = a.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t m = (k + 1) % n;
    s += a[k] * b[m] - a[m] * b[k];
  }
  return 0.5 * std::abs(s);
}

// ---- quasi-random directions.
double radical_inverse(unsigned base, long index) {
  double f = 1.0, r = 0.0;
  for (long i = index; i > 0; i /= base) {
    f /= base;
    r += f * static_cast<double>(i % base);
  }
  return r;
}

constexpr unsigned kPrimes[] = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53,
                                59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103, 107, 109, 113, 127, 131};
constexpr int kMaxSphereDims = 32;

// ---- Philox-based uniform numbers.
double u01(std::uint32_t hi, std::uint32_t lo) {
  const std::uint64_t w = (static_cast<std::uint64_t>(hi) << 32) | lo;
  return static_cast<double>(w >> 11) * 0x1.0p-53;  // [0, 1), 53 bits
}

void check_box_extent(const char* what, const char* lo_name, double lo, const char* hi_name,
                      double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi))
    throw InputError(std::string(what) + ": " + lo_name + " = " + num(lo) + " and " + hi_name +
                     " = " + num(hi) + " must be finite");
  if (!(lo < hi))
    throw InputError(std::string(what) + ": " + lo_name + " = " + num(lo) + " must be < " +
                     hi_name + " = " + num(hi) + " (an empty box)");
}

}  // namespace

// ------------------------------------------------------------------------- one ray --

double RaySearchOptions::scan_point(long k) const {
  if (scan_growth <= 0) return static_cast<double>(k) * scan_step;
  const long linear = static_cast<long>(std::floor(1.0 / scan_growth));  // steps before growing
  if (k <= linear) return static_cast<double>(k) * scan_step;
  return static_cast<double>(linear) * scan_step * std::pow(1.0 + scan_growth, static_cast<double>(k - linear));
}

void RaySearchOptions::validate() const {
  if (!positive(scan_step))
    throw InputError("ray scan_step = " + num(scan_step) + ": must be finite and > 0 (scaled units)");
  if (!std::isfinite(scan_growth) || scan_growth < 0 || scan_growth > 1)
    throw InputError("ray scan_growth = " + num(scan_growth) + ": must be in [0, 1]");
  if (!positive(tol) || tol > scan_step)
    throw InputError("ray tol = " + num(tol) + ": must be in (0, scan_step = " + num(scan_step) + "]");
  if (!std::isfinite(scan_max) || scan_max < scan_step || scan_max / scan_step > 1e7)
    throw InputError("ray scan_max = " + num(scan_max) + ": must be in [scan_step, 1e7 scan_step] = [" +
                     num(scan_step) + ", " + num(1e7 * scan_step) + "]");
  if (!std::isfinite(beyond_factor) || beyond_factor < 1.0 || beyond_factor > 100.0)
    throw InputError("ray beyond_factor = " + num(beyond_factor) + ": must be in [1, 100]");
}

std::string ray_flags_text(std::uint8_t flags) {
  std::string s;
  auto add = [&](std::uint8_t bit, const char* name) {
    if (flags & bit) s += (s.empty() ? "" : "+") + std::string(name);
  };
  add(kRayLimited, "limited");
  add(kRayNotInterval, "not_interval");
  add(kRaySolverFailure, "solver_failure");
  return s.empty() ? "ok" : s;
}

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

void PlaneSpec::validate(int dim) const {
  const std::string range = "[0, " + std::to_string(dim - 1) + "]";
  if (comp_a < 0 || comp_a >= dim)
    throw InputError("plane: component index " + std::to_string(comp_a) + " out of range " + range);
  if (comp_b < 0 || comp_b >= dim)
    throw InputError("plane: component index " + std::to_string(comp_b) + " out of range " + range);
  if (comp_a == comp_b)
    throw InputError("plane: component " + std::to_string(comp_a) +
                     " given twice; a plane needs two different state components in " + range);
  if (!positive(scale_a))
    throw InputError("plane: reference scale of component " + std::to_string(comp_a) + " = " +
                     num(scale_a) + ": must be finite and > 0");
  if (!positive(scale_b))
    throw InputError("plane: reference scale of component " + std::to_string(comp_b) + " = " +
                     num(scale_b) + ": must be finite and > 0");
}

double RaySlice::area() const { return shoelace(boundary_a, boundary_b); }

double RaySlice::area_scaled() const { return area() / (plane.scale_a * plane.scale_b); }

RaySlice ray_slice(const ClosedLoop& loop, const IntegratorOptions& iopt, const SliceOptions& opt,
                   const RegionExec& exec) {
  const int dim = loop.dim();
  opt.plane.validate(dim);
  if (opt.rays < 4 || opt.rays > 100000)
    throw InputError("rays = " + std::to_string(opt.rays) + ": must be in [4, 100000]");
  opt.search.validate();

  RaySlice s;
  s.plane = opt.plane;
  s.search = opt.search;
  const std::size_t n = static_cast<std::size_t>(opt.rays);
  s.angle.resize(n);
  s.ray.resize(n);
  std::vector<double> ca(n), sa(n);
  for (std::size_t k = 0; k < n; ++k) {
    s.angle[k] = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    // The axes exactly (cos π is −1 but sin π is 1.2e-16): ±a, ±b carry no other component.
    const std::size_t q4 = 4 * k;
    if (q4 % n == 0) {
      const std::size_t quad = q4 / n;
      ca[k] = quad == 0 ? 1.0 : quad == 2 ? -1.0 : 0.0;
      sa[k] = quad == 1 ? 1.0 : quad == 3 ? -1.0 : 0.0;
    } else {
      ca[k] = std::cos(s.angle[k]);
      sa[k] = std::sin(s.angle[k]);
    }
  }
  std::vector<double> scale(static_cast<std::size_t>(dim), 0.0);
  scale[static_cast<std::size_t>(opt.plane.comp_a)] = opt.plane.scale_a;
  scale[static_cast<std::size_t>(opt.plane.comp_b)] = opt.plane.scale_b;
  for_each_job(n, exec, [&](std::size_t k, Integrator& integ) {
    std::vector<double> dir(static_cast<std::size_t>(dim), 0.0);
    dir[static_cast<std::size_t>(opt.plane.comp_a)] = ca[k];
    dir[static_cast<std::size_t>(opt.plane.comp_b)] = sa[k];
    s.ray[k] = search_direction(loop, integ, iopt, dir.data(), scale.data(), opt.search);
  });
  s.boundary_a.resize(n);
  s.boundary_b.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    s.boundary_a[k] = s.ray[k].radius * ca[k] * opt.plane.scale_a;
    s.boundary_b[k] = s.ray[k].radius * sa[k] * opt.plane.scale_b;
    s.counts += s.ray[k].counts;
  }
  return s;
}

// ---------------------------------------------------------------- quadtree grid --

void GridOptions::validate(int dim) const {
  plane.validate(dim);
  check_box_extent("grid box", "a_lo", a_lo, "a_hi", a_hi);
  check_box_extent("grid box", "b_lo", b_lo, "b_hi", b_hi);
  if (coarse < 1 || coarse > 1024)
    throw InputError("grid coarse = " + std::to_string(coarse) + ": must be in [1, 1024] cells per side");
  if (levels < 0 || levels > 12)
    throw InputError("grid levels = " + std::to_string(levels) + ": must be in [0, 12]");
  if (static_cast<long>(coarse) << levels > 65536)
    throw InputError("grid coarse * 2^levels = " + std::to_string(static_cast<long>(coarse) << levels) +
                     ": must be <= 65536");
}

int grid_levels_for_resolution(const GridOptions& opt, double res_a, double res_b) {
  if (!positive(res_a) || !positive(res_b))
    throw InputError("grid resolution (" + num(res_a) + ", " + num(res_b) + "): must be finite and > 0");
  const double ca = (opt.a_hi - opt.a_lo) / opt.coarse, cb = (opt.b_hi - opt.b_lo) / opt.coarse;
  for (int l = 0; l <= 12; ++l)
    if (std::ldexp(ca, -l) <= res_a && std::ldexp(cb, -l) <= res_b) return l;
  throw InputError("grid resolution (" + num(res_a) + ", " + num(res_b) + "): needs more than 12 "
                   "refinement levels of the coarse cell (" + num(ca) + ", " + num(cb) + ")");
}

double GridSlice::a_of(std::int32_t i) const {
  return opt.a_lo + (opt.a_hi - opt.a_lo) * (static_cast<double>(i) / n);
}
double GridSlice::b_of(std::int32_t j) const {
  return opt.b_lo + (opt.b_hi - opt.b_lo) * (static_cast<double>(j) / n);
}
double GridSlice::cell_area(const GridCell& c) const {
  return (opt.a_hi - opt.a_lo) * (opt.b_hi - opt.b_lo) * (static_cast<double>(c.size) / n) *
         (static_cast<double>(c.size) / n);
}
double GridSlice::area_inner() const {
  double s = 0;
  for (const GridCell& c : leaves)
    if (c.outcome == static_cast<int>(Outcome::converged)) s += cell_area(c);
  return s;
}
double GridSlice::area_outer() const {
  double s = 0;
  for (const GridCell& c : leaves)
    if (c.outcome == static_cast<int>(Outcome::converged) || c.boundary) s += cell_area(c);
  return s;
}
long GridSlice::clipped_vertices() const {
  long k = 0;
  for (std::size_t p = 0; p < point_outcome.size(); ++p)
    if (point_outcome[p] == Outcome::converged &&
        (point_i[p] == 0 || point_i[p] == n || point_j[p] == 0 || point_j[p] == n))
      ++k;
  return k;
}
double GridSlice::area_estimate() const {
  double s = 0;
  for (const GridCell& c : leaves) s += cell_area(c) * c.converged_corners / 4.0;
  return s;
}

GridSlice grid_slice(const ClosedLoop& loop, const IntegratorOptions& iopt, const GridOptions& opt,
                     const RegionExec& exec) {
  const int dim = loop.dim();
  opt.validate(dim);
  GridSlice g;
  g.opt = opt;
  const std::int32_t S = std::int32_t{1} << opt.levels;  // coarse cell edge, finest units
  g.n = opt.coarse * S;
  const std::uint64_t stride = static_cast<std::uint64_t>(g.n) + 1;
  auto key = [&](std::int32_t i, std::int32_t j) {
    return static_cast<std::uint64_t>(i) * stride + static_cast<std::uint64_t>(j);
  };
  std::unordered_map<std::uint64_t, Outcome> seen;
  std::vector<OutcomeCounts> point_counts;  // per evaluated point, in evaluation order

  auto evaluate = [&](std::vector<std::uint64_t> keys) {
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    const std::size_t base = g.point_i.size();
    g.point_i.resize(base + keys.size());
    g.point_j.resize(base + keys.size());
    g.point_outcome.resize(base + keys.size());
    point_counts.resize(base + keys.size());
    for (std::size_t k = 0; k < keys.size(); ++k) {
      g.point_i[base + k] = static_cast<std::int32_t>(keys[k] / stride);
      g.point_j[base + k] = static_cast<std::int32_t>(keys[k] % stride);
    }
    for_each_job(keys.size(), exec, [&](std::size_t k, Integrator& integ) {
      std::vector<double> offset(static_cast<std::size_t>(dim), 0.0), x0(static_cast<std::size_t>(dim));
      offset[static_cast<std::size_t>(opt.plane.comp_a)] = g.a_of(g.point_i[base + k]);
      offset[static_cast<std::size_t>(opt.plane.comp_b)] = g.b_of(g.point_j[base + k]);
      g.point_outcome[base + k] =
          simulate_offset(loop, integ, iopt, offset.data(), x0.data(), point_counts[base + k]);
    });
    for (std::size_t k = 0; k < keys.size(); ++k) seen.emplace(keys[k], g.point_outcome[base + k]);
  };

  auto cls = [&](Outcome o) {
    return opt.split_on_outcome ? static_cast<int>(o) : (o == Outcome::converged ? 0 : 1);
  };
  // Visits every evaluated lattice vertex on the perimeter of cell c.
  auto for_perimeter = [&](const GridCell& c, auto&& f) {
    for (std::int32_t t = 0; t <= c.size; ++t) {
      const std::int32_t pts[4][2] = {
          {c.i + t, c.j}, {c.i + t, c.j + c.size}, {c.i, c.j + t}, {c.i + c.size, c.j + t}};
      for (const auto& p : pts) {
        const auto it = seen.find(key(p[0], p[1]));
        if (it != seen.end()) f(it->second);
      }
    }
  };
  auto mixed = [&](const GridCell& c) {
    int first = -1;
    bool differ = false;
    for_perimeter(c, [&](Outcome o) {
      const int k = cls(o);
      if (first < 0) first = k;
      else if (k != first) differ = true;
    });
    return differ;
  };

  std::vector<std::uint64_t> keys;
  for (std::int32_t j = 0; j <= opt.coarse; ++j)
    for (std::int32_t i = 0; i <= opt.coarse; ++i) keys.push_back(key(i * S, j * S));
  evaluate(keys);
  std::vector<GridCell> leaves;
  for (std::int32_t j = 0; j < opt.coarse; ++j)
    for (std::int32_t i = 0; i < opt.coarse; ++i) leaves.push_back({i * S, j * S, S});
  g.rounds = 1;
  for (;;) {
    std::vector<GridCell> next;
    keys.clear();
    bool split = false;
    for (const GridCell& c : leaves) {
      if (c.size > 1 && mixed(c)) {
        split = true;
        const std::int32_t h = c.size / 2;
        for (std::int32_t dj = 0; dj < 2; ++dj)
          for (std::int32_t di = 0; di < 2; ++di) next.push_back({c.i + di * h, c.j + dj * h, h});
        for (std::int32_t dj = 0; dj <= 2; ++dj)
          for (std::int32_t di = 0; di <= 2; ++di) {
            const std::uint64_t k = key(c.i + di * h, c.j + dj * h);
            if (!seen.count(k)) keys.push_back(k);
          }
      } else {
        next.push_back(c);
      }
    }
    if (!split) break;
    leaves = std::move(next);
    evaluate(keys);
    ++g.rounds;
  }
  for (GridCell& c : leaves) {
    int common = -2;
    bool any_conv = false, any_not = false;
    for_perimeter(c, [&](Outcome o) {
      const int k = static_cast<int>(o);
      common = common == -2 ? k : (common == k ? k : -1);
      (o == Outcome::converged ? any_conv : any_not) = true;
    });
    c.outcome = static_cast<std::int8_t>(common);
    c.boundary = any_conv && any_not;
    int conv = 0;
    for (std::int32_t dj = 0; dj < 2; ++dj)
      for (std::int32_t di = 0; di < 2; ++di)
        conv += seen.at(key(c.i + di * c.size, c.j + dj * c.size)) == Outcome::converged;
    c.converged_corners = static_cast<std::int8_t>(conv);
  }
  std::sort(leaves.begin(), leaves.end(), [](const GridCell& x, const GridCell& y) {
    return x.j != y.j ? x.j < y.j : x.i < y.i;
  });
  g.leaves = std::move(leaves);
  for (const OutcomeCounts& c : point_counts) g.counts += c;
  return g;
}

// --------------------------------------------------- smallest lost displacement --

void MinDisplacementOptions::validate(int dim) const {
  if (static_cast<int>(scales.size()) != dim)
    throw InputError("min_displacement scales: " + std::to_string(scales.size()) +
                     " values given, the model has " + std::to_string(dim) + " state components");
  int displaced = 0;
  for (std::size_t i = 0; i < scales.size(); ++i) {
    if (!std::isfinite(scales[i]) || scales[i] < 0)
      throw InputError("min_displacement scale of component " + std::to_string(i) + " = " +
                       num(scales[i]) + ": must be finite and >= 0 (0: not displaced)");
    displaced += scales[i] > 0;
  }
  if (displaced == 0)
    throw InputError("min_displacement scales: every scale is 0; at least one component must be displaced");
  if (displaced > kMaxSphereDims)
    throw InputError("min_displacement: " + std::to_string(displaced) + " displaced components, at most " +
                     std::to_string(kMaxSphereDims));
  if (directions < 0 || directions > 1000000)
    throw InputError("min_displacement directions = " + std::to_string(directions) +
                     ": must be in [0, 1000000]");
  if (directions == 0 && !include_axes)
    throw InputError("min_displacement directions = 0 without the axes: no direction to search");
  if (refine_starts < 0 || refine_starts > 1000)
    throw InputError("min_displacement refine_starts = " + std::to_string(refine_starts) + ": must be in [0, 1000]");
  if (!positive(refine_step) || refine_step > 0.5 * std::numbers::pi)
    throw InputError("min_displacement refine_step = " + num(refine_step) + ": must be in (0, pi/2] rad");
  if (refine_max_probes < 1 || refine_max_probes > 1000000)
    throw InputError("min_displacement refine_max_probes = " + std::to_string(refine_max_probes) +
                     ": must be in [1, 1000000]");
  search.validate();
}

std::vector<double> sphere_directions(const MinDisplacementOptions& opt, int dim) {
  opt.validate(dim);
  std::vector<int> comps;
  for (int i = 0; i < dim; ++i)
    if (opt.scales[static_cast<std::size_t>(i)] > 0) comps.push_back(i);
  const std::size_t m = comps.size();
  std::vector<double> dirs;
  auto row = [&]() -> double* {
    dirs.resize(dirs.size() + static_cast<std::size_t>(dim), 0.0);
    return dirs.data() + dirs.size() - static_cast<std::size_t>(dim);
  };
  if (opt.include_axes)
    for (int c : comps) {
      row()[c] = 1.0;
      row()[c] = -1.0;
    }
  std::vector<double> gauss(m + 1);
  for (long k = 1; k <= opt.directions; ++k) {
    // Box–Muller on consecutive pairs of Halton coordinates (bases 2,3 | 5,7 | ...).
    for (std::size_t p = 0; 2 * p < m; ++p) {
      const double u0 = radical_inverse(kPrimes[2 * p], k);      // in (0, 1) for k ≥ 1
      const double u1 = radical_inverse(kPrimes[2 * p + 1], k);
      const double rad = std::sqrt(-2.0 * std::log(u0));
      gauss[2 * p] = rad * std::cos(2.0 * std::numbers::pi * u1);
      gauss[2 * p + 1] = rad * std::sin(2.0 * std::numbers::pi * u1);
    }
    double norm = 0;
    for (std::size_t q = 0; q < m; ++q) norm += gauss[q] * gauss[q];
    norm = std::sqrt(norm);
    double* d = row();
    for (std::size_t q = 0; q < m; ++q) d[comps[q]] = gauss[q] / norm;
  }
  return dirs;
}

namespace {

// The pattern search on the sphere of MinDisplacementOptions (region.h) from direction d0
// with its ray search r0. Deterministic: polls in a fixed order, first improvement.
RefinedDirection refine_direction(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                                  const MinDisplacementOptions& opt, const double* d0, const RayResult& r0) {
  const int n = loop.dim();
  const auto un = static_cast<std::size_t>(n);
  std::vector<int> comps;
  for (int i = 0; i < n; ++i)
    if (opt.scales[static_cast<std::size_t>(i)] > 0) comps.push_back(i);
  RefinedDirection out;
  out.direction.assign(d0, d0 + n);
  out.ray = r0;
  double h = opt.refine_step;
  long probes = 0;
  std::vector<double> offset(un), x0(un), cand(un);
  const std::size_t m = comps.size();
  if (m < 2 || (out.ray.flags & kRayLimited)) {  // a point (1-D) or nothing lost: nothing to refine
    out.step = h;
    out.converged = true;
    return out;
  }
  std::vector<std::vector<double>> basis;
  auto tangent_basis = [&](const std::vector<double>& d) {
    basis.clear();
    for (int c : comps) {
      if (basis.size() + 1 >= m) break;
      std::vector<double> t(un, 0.0);
      t[static_cast<std::size_t>(c)] = 1.0;
      auto project_out = [&](const std::vector<double>& u) {
        double dot = 0;
        for (int q : comps) dot += t[static_cast<std::size_t>(q)] * u[static_cast<std::size_t>(q)];
        for (int q : comps) t[static_cast<std::size_t>(q)] -= dot * u[static_cast<std::size_t>(q)];
      };
      project_out(d);
      for (const auto& b : basis) project_out(b);
      double norm = 0;
      for (int q : comps) norm += t[static_cast<std::size_t>(q)] * t[static_cast<std::size_t>(q)];
      norm = std::sqrt(norm);
      if (norm < 1e-6) continue;
      for (int q : comps) t[static_cast<std::size_t>(q)] /= norm;
      basis.push_back(std::move(t));
    }
  };
  while (h * out.ray.radius > opt.search.tol && probes < opt.refine_max_probes) {
    tangent_basis(out.direction);
    bool moved = false;
    for (std::size_t j = 0; j < basis.size() && !moved && probes < opt.refine_max_probes; ++j)
      for (double sign : {1.0, -1.0}) {
        double norm = 0;
        for (int q : comps) {
          const auto uq = static_cast<std::size_t>(q);
          cand[uq] = std::cos(h) * out.direction[uq] + sign * std::sin(h) * basis[j][uq];
          norm += cand[uq] * cand[uq];
        }
        norm = std::sqrt(norm);
        for (int q : comps) cand[static_cast<std::size_t>(q)] /= norm;
        // One start at the current radius: if it converges the poll is no improvement
        // (for a converging set that is an interval along the poll).
        const double r = out.ray.radius;
        for (int i = 0; i < n; ++i)
          offset[static_cast<std::size_t>(i)] = r * cand[static_cast<std::size_t>(i)] * opt.scales[static_cast<std::size_t>(i)];
        ++probes;
        if (simulate_offset(loop, integ, iopt, offset.data(), x0.data(), out.counts) == Outcome::converged) continue;
        const RayResult rr = search_direction(loop, integ, iopt, cand.data(), opt.scales.data(), opt.search);
        probes += rr.counts.total();
        out.counts += rr.counts;
        if (rr.radius < out.ray.radius) {
          OutcomeCounts keep = rr.counts;
          out.ray = rr;
          out.ray.counts = keep;
          out.direction = cand;
          ++out.moves;
          moved = true;
          break;
        }
        if (probes >= opt.refine_max_probes) break;
      }
    if (!moved) h *= 0.5;
  }
  out.step = h;
  out.converged = h * out.ray.radius <= opt.search.tol;
  return out;
}

}  // namespace

MinDisplacement min_displacement(const ClosedLoop& loop, const IntegratorOptions& iopt,
                                 const MinDisplacementOptions& opt, const RegionExec& exec) {
  const int dim = loop.dim();
  MinDisplacement md;
  md.opt = opt;
  md.dim = dim;
  md.direction = sphere_directions(opt, dim);
  const std::size_t n = md.direction.size() / static_cast<std::size_t>(dim);
  md.ray.resize(n);
  for_each_job(n, exec, [&](std::size_t k, Integrator& integ) {
    md.ray[k] = search_direction(loop, integ, iopt, md.direction.data() + k * static_cast<std::size_t>(dim),
                                 opt.scales.data(), opt.search);
  });
  for (std::size_t k = 0; k < n; ++k) {
    md.counts += md.ray[k].counts;
    if (md.argmin < 0 || md.ray[k].radius < md.sample_min_radius) {
      md.argmin = static_cast<int>(k);
      md.sample_min_radius = md.ray[k].radius;
    }
  }
  const auto udim = static_cast<std::size_t>(dim);
  md.min_radius = md.sample_min_radius;
  md.min_ray = md.ray[static_cast<std::size_t>(md.argmin)];
  md.min_direction.assign(md.direction.begin() + static_cast<long>(static_cast<std::size_t>(md.argmin) * udim),
                          md.direction.begin() + static_cast<long>((static_cast<std::size_t>(md.argmin) + 1) * udim));
  // Local searches from the best sampled directions (ties: lower index), one job each.
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return md.ray[a].radius < md.ray[b].radius; });
  const std::size_t starts = std::min(n, static_cast<std::size_t>(opt.refine_starts));
  md.refined.resize(starts);
  for_each_job(starts, exec, [&](std::size_t j, Integrator& integ) {
    const std::size_t k = order[j];
    md.refined[j] = refine_direction(loop, integ, iopt, opt, md.direction.data() + k * udim, md.ray[k]);
    md.refined[j].start = static_cast<int>(k);
  });
  for (std::size_t j = 0; j < starts; ++j) {
    md.counts += md.refined[j].counts;
    if (md.refined[j].ray.radius < md.min_radius) {
      md.min_refined = static_cast<int>(j);
      md.min_radius = md.refined[j].ray.radius;
      md.min_ray = md.refined[j].ray;
      md.min_direction = md.refined[j].direction;
    }
  }
  md.min_offset.resize(udim);
  for (std::size_t i = 0; i < udim; ++i)
    md.min_offset[i] = md.min_radius * md.min_direction[i] * opt.scales[i];
  return md;
}

// ----------------------------------------------------------- basin stability --

std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> c, std::array<std::uint32_t, 2> k) {
  constexpr std::uint32_t M0 = 0xD2511F53u, M1 = 0xCD9E8D57u, W0 = 0x9E3779B9u, W1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += W0;
      k[1] += W1;
    }
    const std::uint64_t p0 = static_cast<std::uint64_t>(M0) * c[0];
    const std::uint64_t p1 = static_cast<std::uint64_t>(M1) * c[2];
    const auto hi0 = static_cast<std::uint32_t>(p0 >> 32), lo0 = static_cast<std::uint32_t>(p0);
    const auto hi1 = static_cast<std::uint32_t>(p1 >> 32), lo1 = static_cast<std::uint32_t>(p1);
    c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
  }
  return c;
}

void BasinOptions::validate(int dim) const {
  if (static_cast<int>(low.size()) != dim || static_cast<int>(high.size()) != dim)
    throw InputError("basin box: " + std::to_string(low.size()) + " low and " + std::to_string(high.size()) +
                     " high values given, the model has " + std::to_string(dim) + " state components");
  bool volume = false;
  for (std::size_t i = 0; i < low.size(); ++i) {
    if (!std::isfinite(low[i]) || !std::isfinite(high[i]))
      throw InputError("basin box: component " + std::to_string(i) + " [" + num(low[i]) + ", " +
                       num(high[i]) + "] must be finite");
    if (low[i] > high[i])
      throw InputError("basin box: component " + std::to_string(i) + " low = " + num(low[i]) +
                       " > high = " + num(high[i]) + " (an empty box)");
    volume = volume || low[i] < high[i];
  }
  if (!volume)
    throw InputError("basin box: every component has low = high (an empty box: no volume to sample)");
  if (samples < 1 || samples > 1000000000L)
    throw InputError("basin samples = " + std::to_string(samples) + ": must be in [1, 1e9]");
}

void basin_sample(const BasinOptions& opt, long index, double* offset) {
  const std::array<std::uint32_t, 2> key = {static_cast<std::uint32_t>(opt.seed),
                                            static_cast<std::uint32_t>(opt.seed >> 32)};
  const auto k = static_cast<std::uint64_t>(index);
  std::array<std::uint32_t, 4> out{};
  for (std::size_t i = 0; i < opt.low.size(); ++i) {
    if (i % 2 == 0)
      out = philox4x32_10({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k >> 32),
                           static_cast<std::uint32_t>(i / 2), 0u},
                          key);
    const std::size_t w = 2 * (i % 2);
    const double u = u01(out[w], out[w + 1]);
    offset[i] = opt.low[i] == opt.high[i] ? opt.low[i] : opt.low[i] + u * (opt.high[i] - opt.low[i]);
  }
}

WilsonInterval wilson_interval(long successes, long n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(successes) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2 * nn)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denom;
  // The ends are exactly 0 and 1 when no / every sample succeeded (centre ∓ half analytically).
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half), successes == n ? 1.0 : std::min(1.0, centre + half)};
}

double BasinResult::fraction() const {
  return samples() > 0 ? static_cast<double>(converged()) / static_cast<double>(samples()) : kRegionNaN;
}
double BasinResult::wilson_low() const { return wilson_interval(converged(), samples()).low; }
double BasinResult::wilson_high() const { return wilson_interval(converged(), samples()).high; }

BasinResult basin_fraction(const ClosedLoop& loop, const IntegratorOptions& iopt, const BasinOptions& opt,
                           const RegionExec& exec, long begin, long end) {
  const int dim = loop.dim();
  opt.validate(dim);
  if (end < 0) end = opt.samples;
  if (begin < 0 || begin > end || end > opt.samples)
    throw InputError("basin sample range [" + std::to_string(begin) + ", " + std::to_string(end) +
                     "): must lie in [0, " + std::to_string(opt.samples) + "] with begin <= end");
  BasinResult b;
  b.opt = opt;
  b.begin = begin;
  b.end = end;
  b.outcome.resize(static_cast<std::size_t>(end - begin));
  // Blocks of samples aligned to multiples of kBlock of the sample index, so the work of a
  // sample never depends on the range it was asked with.
  constexpr long kBlock = 64;
  const long first_block = begin / kBlock, last_block = end == begin ? first_block : (end - 1) / kBlock + 1;
  const std::size_t nblocks = static_cast<std::size_t>(last_block - first_block);
  std::vector<OutcomeCounts> block_counts(nblocks);
  for_each_job(nblocks, exec, [&](std::size_t jb, Integrator& integ) {
    std::vector<double> offset(static_cast<std::size_t>(dim)), x0(static_cast<std::size_t>(dim));
    const long lo = std::max(begin, (first_block + static_cast<long>(jb)) * kBlock);
    const long hi = std::min(end, (first_block + static_cast<long>(jb) + 1) * kBlock);
    for (long k = lo; k < hi; ++k) {
      basin_sample(opt, k, offset.data());
      b.outcome[static_cast<std::size_t>(k - begin)] =
          simulate_offset(loop, integ, iopt, offset.data(), x0.data(), block_counts[jb]);
    }
  });
  for (const OutcomeCounts& c : block_counts) b.counts += c;
  return b;
}

BasinResult merge_basin(std::vector<BasinResult> parts) {
  std::sort(parts.begin(), parts.end(),
            [](const BasinResult& x, const BasinResult& y) { return x.begin < y.begin; });
  BasinResult m;
  if (parts.empty()) return m;
  m.opt = parts.front().opt;
  m.begin = m.end = parts.front().begin;
  for (const BasinResult& p : parts) {
    if (p.opt.low != m.opt.low || p.opt.high != m.opt.high || p.opt.samples != m.opt.samples ||
        p.opt.seed != m.opt.seed)
      throw InputError("basin merge: sample range [" + std::to_string(p.begin) + ", " + std::to_string(p.end) +
                       ") is of another box, sample count or seed (seed " + std::to_string(p.opt.seed) +
                       " vs " + std::to_string(m.opt.seed) + ")");
    if (p.begin != m.end)
      throw InputError("basin merge: sample range [" + std::to_string(p.begin) + ", " + std::to_string(p.end) +
                       ") does not start where the previous ends (" + std::to_string(m.end) +
                       "): a gap or an overlap");
    m.outcome.insert(m.outcome.end(), p.outcome.begin(), p.outcome.end());
    m.counts += p.counts;
    m.end = p.end;
  }
  return m;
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
