// The smallest lost displacement (engine/region.h): analytic minima of test systems, the
// directions' cover of the sphere, and the seed 000 loop against its ROA' line.
#include "test_region_support.h"

namespace {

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

}  // namespace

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
