// The ray search along a direction of the state space (engine/line_search.h), the ray
// slices of a plane and the smallest lost displacement over directions of the sphere.
#include "engine/region.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/line_search.h"
#include "engine/region_jobs.h"

namespace roasweep {

using namespace region_detail;

namespace {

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

}  // namespace

// ------------------------------------------------------------------------- one ray --

double RaySearchOptions::scan_point(long k) const {
  if (scan_growth <= 0) return static_cast<double>(k) * scan_step;
  const long linear = static_cast<long>(std::floor(1.0 / scan_growth));  // steps before growing
  if (k <= linear) return static_cast<double>(k) * scan_step;
  return static_cast<double>(linear) * scan_step * std::pow(1.0 + scan_growth, static_cast<double>(k - linear));
}

const std::vector<OptionField<RaySearchOptions>>& RaySearchOptions::fields() {
  using O = RaySearchOptions;
  static const std::vector<OptionField<O>> f = {
      {"scan_step", &O::scan_step, {0, 1e3, true}},
      {"scan_growth", &O::scan_growth, {0, 1}},
      {"scan_max", &O::scan_max, {0, 1e7, true}},
      {"tol", &O::tol, {1e-9, 1e3}},
      {"beyond_factor", &O::beyond_factor, {1, 100}},
  };
  return f;
}

std::optional<OptionViolation> RaySearchOptions::IsValid() const {
  constexpr const char* owner = "RaySearchOptions";
  if (auto v = check_fields(*this, fields(), owner)) return v;
  using R = OptionViolation::Rule;
  if (tol > scan_step)
    return OptionViolation{.owner = owner, .rule = R::at_most, .field = "tol", .value = tol, .other = "scan_step",
                           .other_value = scan_step};
  if (scan_step > scan_max)
    return OptionViolation{.owner = owner, .rule = R::at_most, .field = "scan_step", .value = scan_step,
                           .other = "scan_max", .other_value = scan_max};
  if (scan_max / scan_step > 1e7)
    return OptionViolation{.owner = owner, .rule = R::ratio, .field = "scan_max", .value = scan_max / scan_step,
                           .other = "scan_step", .other_value = scan_step, .limit = 1e7,
                           .what = "scan steps to scan_max"};
  return std::nullopt;
}

void RaySearchOptions::validate() const { require_valid(*this); }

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

double RaySlice::area() const { return shoelace(boundary_a, boundary_b); }

double RaySlice::area_scaled() const { return area() / (plane.scale_a * plane.scale_b); }

RaySlice ray_slice(const ClosedLoop& loop, const IntegratorOptions& iopt, const SliceOptions& opt,
                   const RegionExec& exec) {
  const int dim = loop.dim();
  opt.validate(dim);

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

// --------------------------------------------------- smallest lost displacement --

const std::vector<OptionField<MinDisplacementOptions>>& MinDisplacementOptions::fields() {
  using O = MinDisplacementOptions;
  static const std::vector<OptionField<O>> f = {
      {"directions", &O::directions, {0, 1e6}},
      {"refine_starts", &O::refine_starts, {0, 1000}},
      {"refine_step", &O::refine_step, {0, 0.5 * std::numbers::pi, true}, "rad"},
      {"refine_max_probes", &O::refine_max_probes, {1, 1e6}},
  };
  return f;
}

std::optional<OptionViolation> MinDisplacementOptions::IsValid() const {
  if (auto v = check_fields(*this, fields(), "MinDisplacementOptions")) return v;
  if (auto v = search.IsValid()) return v->within("MinDisplacementOptions", "search");
  return std::nullopt;
}

void MinDisplacementOptions::validate(int dim) const {
  require_valid(*this);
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
  if (directions == 0 && !include_axes)
    throw InputError("min_displacement directions = 0 without the axes: no direction to search");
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

// An orthonormal basis of the tangent space at the unit direction d of the sphere of the
// components `comps` (m - 1 vectors of n values, zero off comps): the unit vectors e_c in
// the order of comps, each with d and the vectors before it projected out (Gram-Schmidt),
// those nearly in their span skipped.
std::vector<std::vector<double>> tangent_basis(const std::vector<int>& comps, std::size_t n,
                                               const std::vector<double>& d) {
  const std::size_t m = comps.size();
  std::vector<std::vector<double>> basis;
  for (int c : comps) {
    if (basis.size() + 1 >= m) break;
    std::vector<double> t(n, 0.0);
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
  return basis;
}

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
  while (h * out.ray.radius > opt.search.tol && probes < opt.refine_max_probes) {
    const std::vector<std::vector<double>> basis = tangent_basis(comps, un, out.direction);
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

}  // namespace roasweep
