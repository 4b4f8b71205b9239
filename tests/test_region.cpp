// ROA slices by rays and by a quadtree grid, the smallest lost displacement and
// basin-stability fractions (engine/region.h), on test systems whose regions of attraction
// are known analytically, and on the seed 000 loop against the ROA' line search
// (engine/roa_search.h) at the same settings. Also: the closed-loop seam's arbitrary
// initial states for every registered model, thread-count and shard independence, the
// Philox generator's published known answers, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/error.h"
#include "engine/integrator.h"
#include "engine/region.h"
#include "engine/roa_search.h"
#include "outputs/h5.h"
#include "outputs/slice_file.h"
#include "sweeps/schema/region_schema.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

namespace {

using A = EventSpec::Action;

// ẋ = −x + x³ (1-D): equilibria 0 (stable), ±1 (unstable); the region of attraction of 0 is
// exactly (−1, 1). |x| ≥ 2 ends as escaped (the solution then blows up in finite time).
class Cubic1D final : public ClosedLoop {
 public:
  int dim() const override { return 1; }
  void rhs(const double* x, double* dx) const override { dx[0] = -x[0] + x[0] * x[0] * x[0]; }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override { g[0] = x[0] * x[0] - 4.0; }
  bool converged(const double* x) const override { return std::abs(x[0]) < 0.1; }
  std::string describe_convergence() const override { return "|x| < 0.1"; }
  void initial_state(double d, double* x) const override { x[0] = d; }
  double stiffness_hint() const override { return 1.0; }
  std::vector<std::string> state_names() const override { return {"x"}; }

 private:
  std::array<EventSpec, 1> events_{EventSpec{"|x| >= 2", A::stop, Outcome::escaped, +1, -1}};
};

// Radial (Hopf-type) system ẋ = −x + x r², ẏ = −y + y r², i.e. ṙ = −r + r³ with the angle
// fixed: the region of attraction is exactly the open unit disk.
class RadialDisk final : public ClosedLoop {
 public:
  int dim() const override { return 2; }
  void rhs(const double* x, double* dx) const override {
    const double r2 = x[0] * x[0] + x[1] * x[1];
    dx[0] = -x[0] + x[0] * r2;
    dx[1] = -x[1] + x[1] * r2;
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override { g[0] = x[0] * x[0] + x[1] * x[1] - 4.0; }
  bool converged(const double* x) const override { return x[0] * x[0] + x[1] * x[1] < 0.01; }
  std::string describe_convergence() const override { return "r < 0.1"; }
  void initial_state(double d, double* x) const override {
    x[0] = d;
    x[1] = 0;
  }
  double stiffness_hint() const override { return 1.0; }
  std::vector<std::string> state_names() const override { return {"x", "y"}; }
  std::vector<std::string> state_units() const override { return {"m", "m/s"}; }

 private:
  std::array<EventSpec, 1> events_{EventSpec{"r >= 2", A::stop, Outcome::escaped, +1, -1}};
};

// Decoupled ẋ = −x + x³, ẏ = −y + y³: the region of attraction is exactly the open square
// (−1, 1)²; along the ray at angle θ its boundary is at r = 1/max(|cos θ|, |sin θ|).
class DecoupledSquare final : public ClosedLoop {
 public:
  int dim() const override { return 2; }
  void rhs(const double* x, double* dx) const override {
    dx[0] = -x[0] + x[0] * x[0] * x[0];
    dx[1] = -x[1] + x[1] * x[1] * x[1];
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override {
    g[0] = x[0] * x[0] - 4.0;
    g[1] = x[1] * x[1] - 4.0;
  }
  bool converged(const double* x) const override { return x[0] * x[0] + x[1] * x[1] < 0.01; }
  std::string describe_convergence() const override { return "r < 0.1"; }
  void initial_state(double d, double* x) const override {
    x[0] = d;
    x[1] = 0;
  }
  double stiffness_hint() const override { return 1.0; }

 private:
  std::array<EventSpec, 2> events_{EventSpec{"|x| >= 2", A::stop, Outcome::escaped, +1, -1},
                                   EventSpec{"|y| >= 2", A::stop, Outcome::escaped, +1, -1}};
};

// ẋ = −x, ẏ = −2y (every start converges), with a trap: entering the disk of radius 0.1 about
// (0.5, 0.5) ends as captured (a start inside it at t = 0). Solutions are y = (y0/x0²) x².
// Along the 45° ray the disk begins at r = √0.5 − 0.1 (starts below move away from it), and
// the start at r = 2 follows y = x²/√2, whose distance to (0.5, 0.5) stays above 0.24: the
// converging set along that ray is not an interval.
class Trap final : public ClosedLoop {
 public:
  int dim() const override { return 2; }
  void rhs(const double* x, double* dx) const override {
    dx[0] = -x[0];
    dx[1] = -2.0 * x[1];
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override {
    g[0] = (x[0] - 0.5) * (x[0] - 0.5) + (x[1] - 0.5) * (x[1] - 0.5) - 0.01;
  }
  bool converged(const double* x) const override { return x[0] * x[0] + x[1] * x[1] < 1e-4; }
  std::string describe_convergence() const override { return "r < 0.01"; }
  void initial_state(double d, double* x) const override {
    x[0] = d;
    x[1] = 0;
  }
  double stiffness_hint() const override { return 2.0; }

 private:
  std::array<EventSpec, 1> events_{EventSpec{"trap", A::stop, Outcome::captured, -1, +1}};
};

IntegratorOptions tight(double horizon = 40.0) {
  IntegratorOptions o;
  o.rtol = 1e-9;
  o.atol = 1e-12;
  o.horizon_s = horizon;
  return o;
}

RaySearchOptions unit_search() {
  RaySearchOptions s;
  s.scan_step = 0.25;
  s.tol = 1e-3;
  s.scan_max = 5.0;
  return s;
}

std::shared_ptr<const pm::PmClosedLoop> region_pm_loop(double beta = 1e-6) {
  const pm::Plant plant = pm_plant();
  return std::make_shared<pm::PmClosedLoop>(plant, pm::lqr_gains(plant.a1, plant.sigma, plant.p, beta).K);
}

template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace

// ------------------------------------------------------------------------- rays --

// The scan points of RaySearchOptions: k·step for the first 1/growth steps, then geometric.
TEST(RaySearch, ScanPoints) {
  RaySearchOptions o;  // step 0.25, growth 0.1
  EXPECT_EQ(o.scan_point(1), 0.25);
  EXPECT_EQ(o.scan_point(10), 2.5);
  EXPECT_DOUBLE_EQ(o.scan_point(11), 2.75);
  EXPECT_DOUBLE_EQ(o.scan_point(12), 2.5 * 1.1 * 1.1);
  o.scan_growth = 0;
  EXPECT_EQ(o.scan_point(200), 200 * 0.25);
}

// Every ray of the unit disk ends at r = 1 (analytic) within the bisection tolerance, below it
// (the returned radius is the last converging start), decided by escape; the polygon of N
// rays of radius 1 has area (N/2) sin(2π/N).
TEST(RaySlice, UnitDiskRadiusOneOnEveryRay) {
  RadialDisk loop;
  SliceOptions o;
  o.plane = {0, 1, 1.0, 1.0};
  o.rays = 16;
  o.search = unit_search();
  o.search.scan_step = 0.3;  // no scan or bisection point exactly on the unstable circle r = 1
  const RaySlice s = ray_slice(loop, tight(), o, {2});
  ASSERT_EQ(s.ray.size(), 16u);
  for (const RayResult& r : s.ray) {
    EXPECT_LE(r.radius, 1.0);
    EXPECT_GT(r.radius, 1.0 - o.search.tol);
    EXPECT_EQ(r.outcome, Outcome::escaped);
    EXPECT_EQ(r.flags, 0) << ray_flags_text(r.flags);
  }
  EXPECT_NEAR(s.area(), 8.0 * std::sin(2 * std::numbers::pi / 16), 2 * 8.0 * std::sin(2 * std::numbers::pi / 16) * o.search.tol);
  EXPECT_EQ(s.boundary_b[0], 0.0);  // ray 0 is exactly +a
  EXPECT_EQ(s.boundary_a[4], 0.0);  // ray 4 is exactly +b
}

// The square (−1, 1)²: r(θ) = 1/max(|cos θ|, |sin θ|) (analytic) within the tolerance, with
// anisotropic reference scales (0.5 and 2): the scaled radius is r_SI / (its scale mix).
TEST(RaySlice, DecoupledSquareMatchesAnalyticBoundary) {
  DecoupledSquare loop;
  SliceOptions o;
  o.plane = {0, 1, 0.5, 2.0};
  o.rays = 12;
  o.search = unit_search();
  const RaySlice s = ray_slice(loop, tight(), o, {2});
  for (std::size_t k = 0; k < s.ray.size(); ++k) {
    // In scaled coordinates the square is |z_a| < 2, |z_b| < 0.5.
    const double c = std::abs(std::cos(s.angle[k])), sn = std::abs(std::sin(s.angle[k]));
    const double exact = std::min(c > 1e-12 ? 2.0 / c : INFINITY, sn > 1e-12 ? 0.5 / sn : INFINITY);
    EXPECT_LE(s.ray[k].radius, exact + 1e-9) << "ray " << k;
    EXPECT_GT(s.ray[k].radius, exact - o.search.tol) << "ray " << k;
    // The polygon vertex lies on the square's boundary (SI).
    EXPECT_NEAR(std::max(std::abs(s.boundary_a[k]), std::abs(s.boundary_b[k])), 1.0, 2 * o.search.tol) << k;
  }
}

// A ray whose converging set is not an interval (Trap) is flagged, with the gap beyond the
// trap; the ray on the other side of the origin is not.
TEST(RaySlice, SecondCrossingIsFlagged) {
  Trap loop;
  SliceOptions o;
  o.plane = {0, 1, 1.0, 1.0};
  o.rays = 8;  // ray 1 at 45°, ray 5 at 225°
  o.search = unit_search();
  o.search.beyond_factor = 4.0;
  const RaySlice s = ray_slice(loop, tight(), o, {2});
  const RayResult& r = s.ray[1];
  EXPECT_NEAR(r.radius, std::sqrt(0.5) - 0.1, o.search.tol);
  EXPECT_LE(r.radius, std::sqrt(0.5) - 0.1);
  EXPECT_EQ(r.outcome, Outcome::captured);
  EXPECT_TRUE(r.flags & kRayNotInterval) << ray_flags_text(r.flags);
  EXPECT_GT(r.gap, std::sqrt(0.5) + 0.1);  // beyond the disk
  EXPECT_LE(r.gap, 2.0 + o.search.scan_step);
  EXPECT_EQ(s.ray[5].flags, kRayLimited);  // away from the trap: converges up to scan_max
  EXPECT_EQ(s.ray[5].radius, o.search.scan_max);
}

// The rays along +x and −x of the (x, v_x) slice of the seed 000 vacuum
// loop (β = 1e-6) equal x_H and x_L of find_roa at the same settings (0.25 mm scan, 0.01 mm
// bisection, interval check to 2× the boundary) within the bisection tolerance, with the
// same deciding Outcome.
TEST(RaySlice, AxisRaysEqualRoaLineOfPmVacuum) {
  const auto loop = region_pm_loop(1e-6);
  IntegratorOptions io;
  Integrator integ;
  const RoaResult roa = find_roa(*loop, integ, io, RoaOptions{});
  SliceOptions o;
  o.plane = {0, 1, 1e-3, 1e-2};
  o.rays = 8;
  const RaySlice s = ray_slice(*loop, io, o, {2});
  const double tol_m = o.search.tol * o.plane.scale_a;  // 0.01 mm = RoaOptions{}.tol
  EXPECT_NEAR(s.ray[0].radius * 1e-3, roa.high.boundary, tol_m);
  EXPECT_NEAR(s.ray[4].radius * 1e-3, roa.low.boundary, tol_m);
  EXPECT_EQ(s.ray[0].outcome, roa.high.outside_outcome);
  EXPECT_EQ(s.ray[4].outcome, roa.low.outside_outcome);
  EXPECT_EQ(!(s.ray[0].flags & kRayNotInterval), roa.high.interval.value());
  EXPECT_EQ(!(s.ray[4].flags & kRayNotInterval), roa.low.interval.value());
  EXPECT_DOUBLE_EQ(s.boundary_a[4], -s.ray[4].radius * 1e-3);
  // Sanity of the seed 000 numbers: the README's ROA' at this β is about [−1.3, 1.5] mm.
  EXPECT_GT(roa.low.boundary, 1e-3);
  EXPECT_GT(roa.high.boundary, 1e-3);
}

TEST(RaySlice, BitIdenticalForOneAndTwoThreads) {
  const auto loop = region_pm_loop(1e-6);
  SliceOptions o;
  o.plane = {0, 1, 1e-3, 1e-2};
  o.rays = 8;
  const RaySlice s1 = ray_slice(*loop, {}, o, {1});
  const RaySlice s2 = ray_slice(*loop, {}, o, {2});
  Integrator integ;
  const RaySlice s0 = ray_slice(*loop, {}, o, {0, &integ});  // serially on a given integrator
  for (std::size_t k = 0; k < s1.ray.size(); ++k) {
    EXPECT_EQ(s1.ray[k].radius, s2.ray[k].radius) << k;
    EXPECT_EQ(s1.ray[k].radius, s0.ray[k].radius) << k;
    EXPECT_EQ(s1.ray[k].outcome, s2.ray[k].outcome) << k;
    EXPECT_EQ(s1.ray[k].flags, s2.ray[k].flags) << k;
  }
  EXPECT_EQ(s1.counts.n, s2.counts.n);
  EXPECT_EQ(s1.area(), s2.area());
}

// ---------------------------------------------------------------------- grid --

// The square (−1, 1)² on a box that no lattice line hits at ±1: the area 4 lies between the
// grid's inner and outer areas, every boundary leaf is of the finest size and touches the
// square's boundary, uniform converged leaves lie inside the closed square.
TEST(GridSlice, DecoupledSquareWithinResolution) {
  DecoupledSquare loop;
  GridOptions o;
  o.plane = {0, 1, 1.0, 1.0};
  o.a_lo = o.b_lo = -1.45;
  o.a_hi = o.b_hi = 1.55;
  o.coarse = 6;
  o.levels = 4;
  const GridSlice g = grid_slice(loop, tight(), o, {2});
  const double h = 3.0 / g.n;  // finest cell edge
  EXPECT_EQ(g.n, 96);
  EXPECT_LE(g.area_inner(), 4.0);
  EXPECT_GE(g.area_outer(), 4.0);
  EXPECT_LE(g.area_outer() - g.area_inner(), 2 * 8.0 * h);  // a strip of ≤ 2 cells along the perimeter
  EXPECT_NEAR(g.area_estimate(), 4.0, g.area_outer() - g.area_inner());
  int boundary = 0;
  for (const GridCell& c : g.leaves) {
    const double a0 = g.a_of(c.i), a1 = g.a_of(c.i + c.size), b0 = g.b_of(c.j), b1 = g.b_of(c.j + c.size);
    if (c.boundary) {
      ++boundary;
      EXPECT_EQ(c.size, 1);
      const bool crosses_a = (a0 < 1 && a1 > 1) || (a0 < -1 && a1 > -1);
      const bool crosses_b = (b0 < 1 && b1 > 1) || (b0 < -1 && b1 > -1);
      EXPECT_TRUE(crosses_a || crosses_b) << a0 << " " << b0;
    } else if (c.outcome == static_cast<int>(Outcome::converged)) {
      EXPECT_TRUE(a0 >= -1 && a1 <= 1 && b0 >= -1 && b1 <= 1) << a0 << " " << b0;
    }
  }
  EXPECT_GT(boundary, 4 * 2 * 64 / 3);  // the four sides of length 2 at cell edge 3/96
  EXPECT_LT(static_cast<long>(g.point_i.size()), (g.n + 1L) * (g.n + 1L) / 2);  // refined, not full
}

// The unit disk: rays and the grid agree with π within their resolutions.
TEST(GridSlice, UnitDiskAreaBracketsPi) {
  RadialDisk loop;
  GridOptions o;
  o.plane = {0, 1, 1.0, 1.0};
  o.a_lo = o.b_lo = -1.3;
  o.a_hi = o.b_hi = 1.37;
  o.coarse = 4;
  o.levels = 5;
  const GridSlice g = grid_slice(loop, tight(), o, {2});
  EXPECT_LE(g.area_inner(), std::numbers::pi);
  EXPECT_GE(g.area_outer(), std::numbers::pi);
  EXPECT_NEAR(g.area_estimate(), std::numbers::pi, 0.5 * (g.area_outer() - g.area_inner()));
  GridOptions bad = o;
  bad.levels = 0;
  EXPECT_EQ(grid_levels_for_resolution(bad, 1.01 * 2.67 / 4 / 32, 1.01 * 2.67 / 4 / 32), 5);
  EXPECT_EQ(grid_levels_for_resolution(bad, 0.99 * 2.67 / 4 / 32, 1.01 * 2.67 / 4 / 32), 6);
}

TEST(GridSlice, BitIdenticalForOneAndTwoThreads) {
  Trap loop;  // a region that is not star-shaped
  GridOptions o;
  o.plane = {0, 1, 1.0, 1.0};
  o.a_lo = o.b_lo = -0.2;
  o.a_hi = o.b_hi = 1.5;
  o.coarse = 8;
  o.levels = 3;
  o.split_on_outcome = true;
  const GridSlice g1 = grid_slice(loop, tight(), o, {1});
  const GridSlice g2 = grid_slice(loop, tight(), o, {2});
  EXPECT_EQ(g1.point_i, g2.point_i);
  EXPECT_EQ(g1.point_j, g2.point_j);
  EXPECT_EQ(g1.point_outcome, g2.point_outcome);
  ASSERT_EQ(g1.leaves.size(), g2.leaves.size());
  EXPECT_EQ(g1.area_estimate(), g2.area_estimate());
  // The trap disk itself (area π 0.01) is not converged: the converged area misses it.
  EXPECT_LE(g1.area_inner(), 1.7 * 1.7 - std::numbers::pi * 0.01);
}

// --------------------------------------------------- smallest lost displacement --

// 1-D ẋ = −x + x³: both directions end at 1 (analytic).
TEST(MinDisplacement, Cubic1DIsOne) {
  Cubic1D loop;
  MinDisplacementOptions o;
  o.scales = {1.0};
  o.directions = 4;
  o.search = unit_search();
  const MinDisplacement m = min_displacement(loop, tight(), o, {2});
  EXPECT_EQ(m.directions(), 6);  // ±e_0 and 4 quasi-random (also ±1 in 1-D)
  EXPECT_LE(m.min_radius, 1.0);
  EXPECT_GT(m.min_radius, 1.0 - o.search.tol);
  EXPECT_NEAR(std::abs(m.min_offset[0]), 1.0, o.search.tol);
}

// The square (−1, 1)² with scales (1, 2): in scaled coordinates |z_a| < 1, |z_b| < 0.5, so
// along a unit direction d the boundary is min(1/|d_a|, 0.5/|d_b|) (analytic), and the
// minimum, 0.5, is on ±e_b.
TEST(MinDisplacement, AnisotropicSquareEveryDirectionAndTheMinimum) {
  DecoupledSquare loop;
  MinDisplacementOptions o;
  o.scales = {1.0, 2.0};
  o.directions = 24;
  o.search = unit_search();
  const MinDisplacement m = min_displacement(loop, tight(), o, {2});
  ASSERT_EQ(m.directions(), 28);
  for (int k = 0; k < m.directions(); ++k) {
    const double da = m.direction[2 * k], db = m.direction[2 * k + 1];
    EXPECT_NEAR(da * da + db * db, 1.0, 1e-12);
    const double exact =
        std::min(std::abs(da) > 1e-12 ? 1.0 / std::abs(da) : INFINITY, std::abs(db) > 1e-12 ? 0.5 / std::abs(db) : INFINITY);
    if (exact < o.search.scan_max) {
      EXPECT_LE(m.ray[k].radius, exact + 1e-9) << k;
      EXPECT_GT(m.ray[k].radius, exact - o.search.tol) << k;
    }
  }
  EXPECT_TRUE(m.argmin == 2 || m.argmin == 3) << m.argmin;  // +e_b or −e_b
  EXPECT_GT(m.min_radius, 0.5 - o.search.tol);
  EXPECT_NEAR(std::abs(m.min_offset[1]), 1.0, 2 * o.search.tol);  // SI: y = ±1
  EXPECT_EQ(m.min_offset[0], 0.0);
  // 1 thread gives the same rays bit for bit.
  const MinDisplacement m1 = min_displacement(loop, tight(), o, {1});
  for (int k = 0; k < m.directions(); ++k) EXPECT_EQ(m1.ray[k].radius, m.ray[k].radius) << k;
  EXPECT_EQ(m1.counts.n, m.counts.n);
}

// ẋ = −x (1 − V(x)), V = xᵀQx with Q = I/16 + (15/16) u uᵀ, |u| = 1: along any ray
// V̇ = −2V(1 − V), so the region of attraction is exactly the ellipsoid V < 1, the boundary
// along a unit direction d is at r(d) = 1/√(dᵀQd) = 1/√(1/16 + (15/16)(d·u)²), and the
// smallest lost displacement is 1, along ±u (analytic). u = (1, 0.7, −0.4)/‖·‖ is on no
// axis and, with 8 quasi-random directions, near none of the sample.
class TiltedEllipsoid final : public ClosedLoop {
 public:
  TiltedEllipsoid() {
    const double n = std::sqrt(1.0 + 0.49 + 0.16);
    u_ = {1.0 / n, 0.7 / n, -0.4 / n};
  }
  int dim() const override { return 3; }
  double V(const double* x) const {
    double du = 0, xx = 0;
    for (int i = 0; i < 3; ++i) {
      du += u_[static_cast<std::size_t>(i)] * x[i];
      xx += x[i] * x[i];
    }
    return xx / 16.0 + 15.0 / 16.0 * du * du;
  }
  void rhs(const double* x, double* dx) const override {
    const double f = 1.0 - V(x);
    for (int i = 0; i < 3; ++i) dx[i] = -x[i] * f;
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override { g[0] = V(x) - 4.0; }
  bool converged(const double* x) const override { return V(x) < 0.01; }
  std::string describe_convergence() const override { return "V < 0.01"; }
  void initial_state(double d, double* x) const override {
    x[0] = d;
    x[1] = x[2] = 0;
  }
  double stiffness_hint() const override { return 1.0; }
  double exact_radius(const double* d) const {
    double du = 0;
    for (int i = 0; i < 3; ++i) du += u_[static_cast<std::size_t>(i)] * d[i];
    return 1.0 / std::sqrt(1.0 / 16.0 + 15.0 / 16.0 * du * du);
  }
  std::array<double, 3> u_{};

 private:
  std::array<EventSpec, 1> events_{EventSpec{"V >= 4", A::stop, Outcome::escaped, +1, -1}};
};

// The local searches find the minimum the sample misses: within 1 % of the analytic 1 and
// of a dense sample (2048 directions, no refinement: an independent estimate by the plain
// direction search), never above the sample, and the same for 1 and 2 threads.
TEST(MinDisplacement, RefinementFindsTheTiltedMinimum) {
  TiltedEllipsoid loop;
  MinDisplacementOptions o;
  o.scales = {1.0, 1.0, 1.0};
  o.directions = 8;
  o.search.scan_step = 0.05;
  o.search.scan_growth = 0;
  o.search.tol = 0.002;
  o.search.scan_max = 5;
  o.refine_starts = 0;
  const MinDisplacement sampled = min_displacement(loop, tight(), o, {2});
  o.refine_starts = 3;
  const MinDisplacement m = min_displacement(loop, tight(), o, {2});
  EXPECT_GT(sampled.min_radius, 1.05);  // the sample alone overstates the minimum by > 5 %
  EXPECT_EQ(m.sample_min_radius, sampled.min_radius);
  EXPECT_LE(m.min_radius, sampled.min_radius);
  EXPECT_GE(m.min_radius, 1.0 - o.search.tol);  // a radius that converged is inside
  EXPECT_LE(m.min_radius, 1.01);
  EXPECT_GE(m.min_refined, 0);
  // Its direction is ±u and its ray is the analytic boundary there.
  double du = 0;
  for (int i = 0; i < 3; ++i) du += m.min_direction[static_cast<std::size_t>(i)] * loop.u_[static_cast<std::size_t>(i)];
  EXPECT_GT(std::abs(du), 0.99);
  EXPECT_NEAR(m.min_radius, loop.exact_radius(m.min_direction.data()), o.search.tol);
  EXPECT_NEAR(std::hypot(std::hypot(m.min_offset[0], m.min_offset[1]), m.min_offset[2]), m.min_radius, 1e-12);
  // Dense sample: 2048 directions without refinement.
  MinDisplacementOptions dense = o;
  dense.directions = 2048;
  dense.refine_starts = 0;
  const MinDisplacement d = min_displacement(loop, tight(), dense, {2});
  EXPECT_LE(m.min_radius, d.min_radius * 1.01);
  EXPECT_GE(m.min_radius, d.min_radius * 0.98);
  // Thread-count independent, bit for bit.
  const MinDisplacement m1 = min_displacement(loop, tight(), o, {1});
  EXPECT_EQ(m1.min_radius, m.min_radius);
  EXPECT_EQ(m1.min_direction, m.min_direction);
  EXPECT_EQ(m1.counts.n, m.counts.n);
}

// The quasi-random directions are deterministic and spread over the sphere: on the 4-sphere,
// 512 of them have mean ≈ 0 and second moments ≈ I/4 (uniform sphere), to a few 1/√n.
TEST(MinDisplacement, DirectionsCoverTheSphere) {
  MinDisplacementOptions o;
  o.scales = {1e-3, 1e-2, 1e-3, 1e-2};
  o.directions = 512;
  o.include_axes = false;
  const std::vector<double> d = sphere_directions(o, 4);
  ASSERT_EQ(d.size(), 4u * 512);
  for (int i = 0; i < 4; ++i) {
    double mean = 0, m2 = 0;
    for (int k = 0; k < 512; ++k) {
      mean += d[4 * k + i] / 512;
      m2 += d[4 * k + i] * d[4 * k + i] / 512;
    }
    EXPECT_NEAR(mean, 0.0, 0.05) << i;
    EXPECT_NEAR(m2, 0.25, 0.03) << i;
  }
  EXPECT_EQ(d, sphere_directions(o, 4));
}

// On the seed 000 loop the ±x axis directions are the ROA' line, so the smallest lost
// displacement over the 4-D sphere is at most min(x_L, x_H) (in units of 1 mm).
TEST(MinDisplacement, PmNotLargerThanRoaLine) {
  const auto loop = region_pm_loop(1e-6);
  Integrator integ;
  const RoaResult roa = find_roa(*loop, integ, {}, RoaOptions{});
  MinDisplacementOptions o;
  o.scales = {1e-3, 1e-2, 1e-3, 1e-2};
  o.directions = 8;
  const MinDisplacement m = min_displacement(*loop, {}, o, {2});
  EXPECT_LE(m.min_radius * 1e-3, roa.payoff() + o.search.tol * 1e-3);
  EXPECT_GT(m.min_radius, 0.0);
  EXPECT_NEAR(m.ray[0].radius * 1e-3, roa.high.boundary, o.search.tol * 1e-3);  // +e_x
  EXPECT_NEAR(m.ray[1].radius * 1e-3, roa.low.boundary, o.search.tol * 1e-3);   // −e_x
}

// ----------------------------------------------------------- basin stability --

// Random123's published known answers (tests/kat_vectors, "philox4x32 10" lines).
TEST(Basin, PhiloxKnownAnswers) {
  using W = std::array<std::uint32_t, 4>;
  EXPECT_EQ(philox4x32_10({0, 0, 0, 0}, {0, 0}), (W{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(philox4x32_10({0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, {0xffffffff, 0xffffffff}),
            (W{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
            (W{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

// Wilson score interval, checked against the closed form for 0 of 10 (upper z²/(n+z²)) and
// a symmetric case.
TEST(Basin, WilsonInterval) {
  const double z = 1.959963984540054;
  const WilsonInterval w0 = wilson_interval(0, 10);
  EXPECT_EQ(w0.low, 0.0);
  EXPECT_NEAR(w0.high, z * z / (10 + z * z), 1e-15);
  const WilsonInterval w5 = wilson_interval(50, 100);
  EXPECT_NEAR(0.5 * (w5.low + w5.high), 0.5, 1e-15);
  EXPECT_NEAR(w5.high - 0.5, z * std::sqrt(0.25 / 100 + z * z / 40000) / (1 + z * z / 100), 1e-15);
}

// ẋ = −x + x³ on [−2, 2]: the true fraction is 2/4 = 0.5 (analytic); inside the Wilson 95 %
// interval of 2000 samples.
TEST(Basin, Cubic1DHalfOfBox) {
  Cubic1D loop;
  BasinOptions o;
  o.low = {-2.0};
  o.high = {2.0};
  o.samples = 2000;
  o.seed = 7;
  const BasinResult b = basin_fraction(loop, tight(), o, {2});
  EXPECT_EQ(b.samples(), 2000);
  EXPECT_LT(b.wilson_low(), 0.5);
  EXPECT_GT(b.wilson_high(), 0.5);
  EXPECT_LT(b.wilson_high() - b.wilson_low(), 0.05);
  // Each sample agrees with the analytic basin |x| < 1.
  for (long k = 0; k < b.samples(); k += 97) {
    double x;
    basin_sample(o, k, &x);
    EXPECT_EQ(b.outcome[static_cast<std::size_t>(k)] == Outcome::converged, std::abs(x) < 1.0) << x;
  }
}

// The unit disk in the box [−1, 1]²: true fraction π/4 (analytic).
TEST(Basin, UnitDiskPiOverFour) {
  RadialDisk loop;
  BasinOptions o;
  o.low = {-1.0, -1.0};
  o.high = {1.0, 1.0};
  o.samples = 2000;
  const BasinResult b = basin_fraction(loop, tight(), o, {2});
  EXPECT_LT(b.wilson_low(), std::numbers::pi / 4);
  EXPECT_GT(b.wilson_high(), std::numbers::pi / 4);
  RegionSummary sum;
  summarize(b, sum);
  EXPECT_EQ(sum.basin_fraction, b.fraction());
  EXPECT_EQ(sum.basin_samples, 2000);
}

// Any thread count, any split into shards, any resume gives the same samples and counts.
TEST(Basin, IdenticalForThreadsShardsAndResume) {
  RadialDisk loop;
  BasinOptions o;
  o.low = {-1.2, -0.5};
  o.high = {1.2, 1.5};
  o.samples = 700;
  o.seed = 12345678901ULL;
  const BasinResult whole = basin_fraction(loop, tight(), o, {1});
  const BasinResult a = basin_fraction(loop, tight(), o, {2}, 0, 333);
  const BasinResult b = basin_fraction(loop, tight(), o, {1}, 333, 500);
  const BasinResult c = basin_fraction(loop, tight(), o, {2}, 500, 700);
  const BasinResult m = merge_basin({c, a, b});
  EXPECT_EQ(m.begin, 0);
  EXPECT_EQ(m.end, 700);
  EXPECT_EQ(m.outcome, whole.outcome);
  EXPECT_EQ(m.counts.n, whole.counts.n);
  EXPECT_EQ(m.fraction(), whole.fraction());
  EXPECT_EQ(m.wilson_low(), whole.wilson_low());
  EXPECT_NE(input_error([&] { merge_basin({a, c}); }).find("[500, 700)"), std::string::npos);
  BasinOptions other = o;
  other.seed = 2;
  const BasinResult foreign = basin_fraction(loop, tight(), other, {1}, 333, 500);
  EXPECT_NE(input_error([&] { merge_basin({a, foreign, c}); }).find("seed 2"), std::string::npos);
  // A fixed component (low = high) is held at its value.
  BasinOptions f = o;
  f.low[1] = f.high[1] = 0.25;
  double x[2];
  basin_sample(f, 3, x);
  EXPECT_EQ(x[1], 0.25);
}

// ------------------------------------------------------- the seam, every model --

// For every registered model: offset_state((d, 0, ...)) is initial_state(d), offset 0 is the
// equilibrium, and there is a unit for every state name; the equilibrium is one (rhs = 0 to
// rounding, relative to the rhs at a 0.1 mm displacement).
TEST(OffsetState, EveryModelEquilibriumPlusOffset) {
  const roasweep::FileDataSource data;
  for (const ModelSpec* spec : models()) {
    const auto system = spec->build(default_params(*spec), data);
    const auto loop = system->close(1e-6);  // β or ρ = 1e-6 (ignored by the em models)
    const int n = loop->dim();
    SCOPED_TRACE(spec->name);
    ASSERT_EQ(static_cast<int>(loop->state_units().size()), n);
    ASSERT_EQ(static_cast<int>(loop->state_names().size()), n);
    EXPECT_EQ(loop->state_units()[0], "m");
    EXPECT_EQ(default_reference_scales(*loop)[0], 1e-3);  // 1 mm along the ROA' line
    EXPECT_EQ(default_reference_scales(*loop)[1], 1e-2);  // 10 mm/s: every model's second state is a velocity
    std::vector<double> eq(n), off(n, 0.0), a(n), b(n), f0(n), f1(n);
    loop->equilibrium_state(eq.data());
    loop->offset_state(off.data(), a.data());
    EXPECT_EQ(a, eq);
    off[0] = 1e-4;
    loop->offset_state(off.data(), a.data());
    loop->initial_state(1e-4, b.data());
    EXPECT_EQ(a, b);
    off[0] = 0;
    off[n - 1] = 2.5e-3;
    loop->offset_state(off.data(), a.data());
    EXPECT_EQ(a[n - 1], eq[n - 1] + 2.5e-3);
    loop->rhs(eq.data(), f0.data());
    loop->initial_state(1e-4, b.data());
    loop->rhs(b.data(), f1.data());
    double r0 = 0, r1 = 0;
    for (int i = 0; i < n; ++i) {
      r0 = std::max(r0, std::abs(f0[i]));
      r1 = std::max(r1, std::abs(f1[i]));
    }
    EXPECT_LT(r0, 1e-6 * r1);
  }
}

// ------------------------------------------------------------------ bad input --

TEST(RegionInput, RejectedWithTheValue) {
  RadialDisk loop;
  SliceOptions o;
  o.plane = {1, 1, 1.0, 1.0};
  EXPECT_NE(input_error([&] { ray_slice(loop, {}, o); }).find("component 1 given twice"), std::string::npos);
  o.plane = {0, 2, 1.0, 1.0};
  EXPECT_NE(input_error([&] { ray_slice(loop, {}, o); }).find("component index 2 out of range [0, 1]"),
            std::string::npos);
  o.plane = {0, 1, 1.0, 1.0};
  o.rays = 3;
  EXPECT_EQ(input_error([&] { ray_slice(loop, {}, o); }), "SliceOptions::rays = 3 is out of range; allowed [4, 100000]");
  o.rays = 8;
  o.plane.scale_b = 0;
  EXPECT_EQ(input_error([&] { ray_slice(loop, {}, o); }),
            "SliceOptions::plane.scale_b = 0 is out of range; allowed (0, inf)");

  GridOptions g;
  g.plane = {0, 1, 1.0, 1.0};
  g.a_lo = 1;
  g.a_hi = 1;
  EXPECT_EQ(input_error([&] { grid_slice(loop, {}, g); }), "GridOptions::a_lo = 1 must be below GridOptions::a_hi = 1");

  BasinOptions b;
  b.low = {0.0, 0.5};
  b.high = {1.0, 0.2};
  EXPECT_NE(input_error([&] { basin_fraction(loop, {}, b); }).find("component 1 low = 0.5 > high = 0.2"),
            std::string::npos);
  b.low = {0.3, 0.3};
  b.high = {0.3, 0.3};
  EXPECT_NE(input_error([&] { basin_fraction(loop, {}, b); }).find("an empty box"), std::string::npos);
  b.low = {0.3};
  EXPECT_NE(input_error([&] { basin_fraction(loop, {}, b); }).find("1 low and 2 high"), std::string::npos);

  MinDisplacementOptions m;
  m.scales = {1.0, 1.0, 1.0};
  EXPECT_NE(input_error([&] { min_displacement(loop, {}, m); }).find("3 values given, the model has 2"),
            std::string::npos);
  m.scales = {0.0, 0.0};
  EXPECT_NE(input_error([&] { min_displacement(loop, {}, m); }).find("every scale is 0"), std::string::npos);

  EXPECT_EQ(state_component(loop, "y"), 1);
  EXPECT_NE(input_error([&] { state_component(loop, "v_z"); }).find("unknown state name 'v_z'"), std::string::npos);
}

// ------------------------------------------------------------------ region file --

// Every analysis written to one file and read back with the HDF5 layer: values bit-exact,
// units from the loop's state_units, legends, optional ROA'/certified datasets only when set.
TEST(RegionFile, WritesEveryAnalysisWithUnitsAndLegends) {
  RadialDisk loop;
  SliceOptions so;
  so.plane = {0, 1, 0.5, 2.0};
  so.rays = 8;
  so.search = unit_search();
  so.search.scan_step = 0.3;
  const RaySlice s = ray_slice(loop, tight(), so, {2});
  GridOptions go;
  go.plane = {0, 1, 1.0, 1.0};
  go.a_lo = go.b_lo = -1.3;
  go.a_hi = go.b_hi = 1.37;
  go.coarse = 3;
  go.levels = 2;
  const GridSlice g = grid_slice(loop, tight(), go, {2});
  MinDisplacementOptions mo;
  mo.scales = {1.0, 0.5};
  mo.directions = 3;
  mo.search = so.search;
  const MinDisplacement m = min_displacement(loop, tight(), mo, {2});
  BasinOptions bo;
  bo.low = {-1.0, -1.0};
  bo.high = {1.0, 1.0};
  bo.samples = 200;
  bo.seed = 18446744073709551557ULL;  // needs all 64 bits: written as decimal text
  const BasinResult b = basin_fraction(loop, tight(), bo, {2});

  RegionFile f;
  f.root = {ResultAttr::txt("program", "roasweep"), ResultAttr::integer("threads", 2)};
  f.model = {ResultAttr::real("stiffness_per_s", 1.0)};
  set_state(f, loop);
  RegionResults r;
  r.slice = &s;
  r.line.roa_x_L = 0.999;
  r.line.roa_x_H = 0.998;
  r.grid = &g;
  r.min_displacement = &m;
  r.basin = &b;
  add_region_groups(f, r);
  const std::string path = ::testing::TempDir() + "/region_file_test.h5";
  std::remove(path.c_str());
  write_region_file(path, f);

  h5::Handle file = h5::open_file_read(path);
  EXPECT_EQ(h5::read_attr_string(file, "format"), "roasweep-region");
  EXPECT_EQ(h5::read_attr_number(file, "format_version"), 1);
  EXPECT_EQ(h5::read_attr_string(file, "analyses"), "slice+grid+min_displacement+basin");
  EXPECT_EQ(h5::read_attr_string(file, "program"), "roasweep");
  EXPECT_EQ(h5::read_strings(file, "state/names"), (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(h5::read_strings(file, "state/units"), (std::vector<std::string>{"m", "m/s"}));
  EXPECT_EQ(h5::read_numbers(file, "state/equilibrium"), (std::vector<double>{0.0, 0.0}));

  h5::Handle sl = h5::open_group(file, "slice");
  EXPECT_EQ(h5::read_attr_string(sl, "name_b"), "y");
  EXPECT_EQ(h5::read_attr_string(sl, "unit_b"), "m/s");
  EXPECT_EQ(h5::read_attr_string(sl, "area_units"), "m*m/s");
  EXPECT_EQ(h5::read_attr_number(sl, "scale_b"), 2.0);
  EXPECT_EQ(h5::read_attr_number(sl, "area"), s.area());
  EXPECT_EQ(h5::read_attr_number(sl, "simulations"), static_cast<double>(s.counts.total()));
  std::vector<double> radius, outcome;
  for (const RayResult& r : s.ray) {
    radius.push_back(r.radius);
    outcome.push_back(static_cast<double>(r.outcome));
  }
  EXPECT_EQ(h5::read_numbers(sl, "radius"), radius);
  EXPECT_EQ(h5::read_numbers(sl, "outcome"), outcome);
  EXPECT_EQ(h5::read_numbers(sl, "boundary_b"), s.boundary_b);
  EXPECT_EQ(h5::dataset_info(sl, "outcome").type_name, "int8");
  {
    h5::Handle d = h5::open_dataset(sl, "outcome");
    EXPECT_EQ(h5::read_attr_string(d, "legend"), outcome_legend());
    EXPECT_NE(outcome_legend().find("2 escaped"), std::string::npos);
    h5::Handle ba = h5::open_dataset(sl, "boundary_a");
    EXPECT_EQ(h5::read_attr_string(ba, "units"), "m");
  }
  EXPECT_EQ(h5::read_numbers(sl, "roa_x_L"), std::vector<double>{0.999});
  EXPECT_FALSE(h5::exists(sl, "certified_low"));  // not set: not written

  h5::Handle gr = h5::open_group(file, "grid");
  EXPECT_EQ(h5::read_numbers(gr, "leaf_a_lo").size(), g.leaves.size());
  EXPECT_EQ(h5::read_numbers(gr, "point_outcome").size(), g.point_outcome.size());
  EXPECT_EQ(h5::read_attr_number(gr, "area_estimate"), g.area_estimate());

  h5::Handle md = h5::open_group(file, "min_displacement");
  EXPECT_EQ(h5::read_numbers(md, "direction"), m.direction);
  EXPECT_EQ(h5::dataset_info(md, "direction").dims, (std::vector<hsize_t>{7, 2}));
  EXPECT_EQ(h5::read_attr_number(md, "min_radius"), m.min_radius);

  h5::Handle bs = h5::open_group(file, "basin");
  EXPECT_EQ(h5::read_attr_string(bs, "seed"), "18446744073709551557");
  EXPECT_EQ(h5::read_attr_number(bs, "fraction"), b.fraction());
  EXPECT_EQ(h5::read_numbers(bs, "sample_outcome").size(), 200u);
  {
    h5::Handle lo = h5::open_dataset(bs, "low");
    EXPECT_EQ(h5::read_attr_string(lo, "units"), "m,m/s");
  }
  std::remove(path.c_str());
}

TEST(RegionFile, RejectsAStateBlockThatDoesNotFit) {
  RadialDisk loop;
  SliceOptions so;
  so.plane = {0, 1, 1.0, 1.0};
  so.rays = 4;
  so.search = unit_search();
  so.search.scan_step = 0.3;
  const RaySlice s = ray_slice(loop, tight(), so, {1});
  RegionFile f;
  RegionResults r;
  r.slice = &s;
  EXPECT_NE(input_error([&] { add_region_groups(f, r); }).find("set_state"), std::string::npos);
  EXPECT_NE(input_error([&] { region_file_image(f); }).find("set_state"), std::string::npos);
  f.state_names = {"x"};
  f.state_units = {"m"};
  f.equilibrium = {0.0};
  EXPECT_NE(input_error([&] { add_region_groups(f, r); }).find("slice component 1 out of range [0, 0]"),
            std::string::npos);
}
