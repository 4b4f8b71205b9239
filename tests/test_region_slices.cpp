// ROA slices by rays and by a quadtree grid (engine/region.h) on test systems whose regions of
// attraction are known analytically, and the seed 000 loop's axis rays against the ROA' line
// search (engine/roa_search.h) at the same settings; thread-count independence.
#include "test_region_support.h"

namespace {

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
  // Scan step 0.3: no scan or bisection point exactly on the unstable circle r = 1.
  const SliceOptions o = unit_rays(16, 1.0, 1.0, 0.3);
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
  const GridSlice g = grid_slice(loop, tight(), square_grid(-1.45, 1.55, 6, 4), {2});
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
  const GridOptions o = square_grid(-1.3, 1.37, 4, 5);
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
  GridOptions o = square_grid(-0.2, 1.5, 8, 3);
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
