// The quadtree grid slice of a plane (engine/region.h).
#include "engine/region.h"

#include <unordered_map>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/line_search.h"
#include "engine/region_jobs.h"

namespace roasweep {

using namespace region_detail;

// ---------------------------------------------------------------- quadtree grid --

const std::vector<OptionField<GridOptions>>& GridOptions::fields() {
  using O = GridOptions;
  static const std::vector<OptionField<O>> f = {
      {"a_lo", &O::a_lo, {}},
      {"a_hi", &O::a_hi, {}},
      {"b_lo", &O::b_lo, {}},
      {"b_hi", &O::b_hi, {}},
      {"coarse", &O::coarse, {1, 1024}},
      {"levels", &O::levels, {0, 12}},
  };
  return f;
}

std::optional<OptionViolation> GridOptions::IsValid() const {
  constexpr const char* owner = "GridOptions";
  if (auto v = check_fields(*this, fields(), owner)) return v;
  using R = OptionViolation::Rule;
  if (!(a_lo < a_hi))
    return OptionViolation{.owner = owner, .rule = R::below, .field = "a_lo", .value = a_lo, .other = "a_hi",
                           .other_value = a_hi};
  if (!(b_lo < b_hi))
    return OptionViolation{.owner = owner, .rule = R::below, .field = "b_lo", .value = b_lo, .other = "b_hi",
                           .other_value = b_hi};
  // The finest lattice has coarse·2^levels ≤ 65536 cells per side: levels ≤ log2(65536 / coarse).
  int max_levels = 0;
  while (max_levels < 12 && (static_cast<long>(coarse) << (max_levels + 1)) <= 65536) ++max_levels;
  if (levels > max_levels)
    return OptionViolation{.owner = owner, .rule = R::range, .field = "levels", .value = static_cast<double>(levels),
                           .range = {0, static_cast<double>(max_levels)},
                           .unit = "(coarse = " + std::to_string(coarse) + ": coarse * 2^levels <= 65536)"};
  if (auto v = plane.IsValid()) return v->within(owner, "plane");
  return std::nullopt;
}

void GridOptions::validate(int dim) const {
  require_valid(*this);
  plane.validate(dim);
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

namespace {

// The refinement of GridOptions (region.h) on the finest lattice: vertices by key
// i·(n + 1) + j, each evaluated once, round by round (sorted within a round).
class GridBuilder {
 public:
  GridBuilder(const ClosedLoop& loop, const IntegratorOptions& iopt, const GridOptions& opt,
              const RegionExec& exec, GridSlice& g)
      : loop_(loop), iopt_(iopt), opt_(opt), exec_(exec), g_(g),
        S_(std::int32_t{1} << opt.levels), stride_(static_cast<std::uint64_t>(opt.coarse * S_) + 1) {
    g_.opt = opt;
    g_.n = opt.coarse * S_;
  }

  void run() {
    std::vector<std::uint64_t> keys;
    for (std::int32_t j = 0; j <= opt_.coarse; ++j)
      for (std::int32_t i = 0; i <= opt_.coarse; ++i) keys.push_back(key(i * S_, j * S_));
    evaluate(keys);
    std::vector<GridCell> leaves;
    for (std::int32_t j = 0; j < opt_.coarse; ++j)
      for (std::int32_t i = 0; i < opt_.coarse; ++i) leaves.push_back({i * S_, j * S_, S_});
    g_.rounds = 1;
    while (refine(leaves)) ++g_.rounds;
    for (GridCell& c : leaves) classify(c);
    std::sort(leaves.begin(), leaves.end(), [](const GridCell& x, const GridCell& y) {
      return x.j != y.j ? x.j < y.j : x.i < y.i;
    });
    g_.leaves = std::move(leaves);
    for (const OutcomeCounts& c : point_counts_) g_.counts += c;
  }

 private:
  std::uint64_t key(std::int32_t i, std::int32_t j) const {
    return static_cast<std::uint64_t>(i) * stride_ + static_cast<std::uint64_t>(j);
  }

  // Simulates the new vertices `keys` (one job each), appended in sorted order.
  void evaluate(std::vector<std::uint64_t> keys) {
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    const std::size_t base = g_.point_i.size();
    g_.point_i.resize(base + keys.size());
    g_.point_j.resize(base + keys.size());
    g_.point_outcome.resize(base + keys.size());
    point_counts_.resize(base + keys.size());
    for (std::size_t k = 0; k < keys.size(); ++k) {
      g_.point_i[base + k] = static_cast<std::int32_t>(keys[k] / stride_);
      g_.point_j[base + k] = static_cast<std::int32_t>(keys[k] % stride_);
    }
    const int dim = loop_.dim();
    for_each_job(keys.size(), exec_, [&](std::size_t k, Integrator& integ) {
      std::vector<double> offset(static_cast<std::size_t>(dim), 0.0), x0(static_cast<std::size_t>(dim));
      offset[static_cast<std::size_t>(opt_.plane.comp_a)] = g_.a_of(g_.point_i[base + k]);
      offset[static_cast<std::size_t>(opt_.plane.comp_b)] = g_.b_of(g_.point_j[base + k]);
      g_.point_outcome[base + k] =
          simulate_offset(loop_, integ, iopt_, offset.data(), x0.data(), point_counts_[base + k]);
    });
    for (std::size_t k = 0; k < keys.size(); ++k) seen_.emplace(keys[k], g_.point_outcome[base + k]);
  }

  // Visits every evaluated lattice vertex on the perimeter of cell c.
  template <class F>
  void for_perimeter(const GridCell& c, F&& f) const {
    for (std::int32_t t = 0; t <= c.size; ++t) {
      const std::int32_t pts[4][2] = {
          {c.i + t, c.j}, {c.i + t, c.j + c.size}, {c.i, c.j + t}, {c.i + c.size, c.j + t}};
      for (const auto& p : pts) {
        const auto it = seen_.find(key(p[0], p[1]));
        if (it != seen_.end()) f(it->second);
      }
    }
  }

  // Whether the perimeter samples of c differ (converged or not; with split_on_outcome, by
  // Outcome).
  bool mixed(const GridCell& c) const {
    int first = -1;
    bool differ = false;
    for_perimeter(c, [&](Outcome o) {
      const int k = opt_.split_on_outcome ? static_cast<int>(o) : (o == Outcome::converged ? 0 : 1);
      if (first < 0) first = k;
      else if (k != first) differ = true;
    });
    return differ;
  }

  // One round: every mixed leaf larger than the finest cell split in four, its new vertices
  // evaluated; false when no leaf was split.
  bool refine(std::vector<GridCell>& leaves) {
    std::vector<GridCell> next;
    std::vector<std::uint64_t> keys;
    bool split = false;
    for (const GridCell& c : leaves) {
      if (!(c.size > 1 && mixed(c))) {
        next.push_back(c);
        continue;
      }
      split = true;
      const std::int32_t h = c.size / 2;
      for (std::int32_t dj = 0; dj < 2; ++dj)
        for (std::int32_t di = 0; di < 2; ++di) next.push_back({c.i + di * h, c.j + dj * h, h});
      for (std::int32_t dj = 0; dj <= 2; ++dj)
        for (std::int32_t di = 0; di <= 2; ++di) {
          const std::uint64_t k = key(c.i + di * h, c.j + dj * h);
          if (!seen_.count(k)) keys.push_back(k);
        }
    }
    if (!split) return false;
    leaves = std::move(next);
    evaluate(keys);
    return true;
  }

  // A final leaf: the Outcome its perimeter shares, whether it holds the boundary, and its
  // converged corners.
  void classify(GridCell& c) const {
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
        conv += seen_.at(key(c.i + di * c.size, c.j + dj * c.size)) == Outcome::converged;
    c.converged_corners = static_cast<std::int8_t>(conv);
  }

  const ClosedLoop& loop_;
  const IntegratorOptions& iopt_;
  const GridOptions& opt_;
  const RegionExec& exec_;
  GridSlice& g_;
  const std::int32_t S_;        // coarse cell edge, finest units
  const std::uint64_t stride_;  // n + 1
  std::unordered_map<std::uint64_t, Outcome> seen_;
  std::vector<OutcomeCounts> point_counts_;  // per evaluated point, in evaluation order
};

}  // namespace

GridSlice grid_slice(const ClosedLoop& loop, const IntegratorOptions& iopt, const GridOptions& opt,
                     const RegionExec& exec) {
  opt.validate(loop.dim());
  GridSlice g;
  GridBuilder(loop, iopt, opt, exec, g).run();
  return g;
}

}  // namespace roasweep
