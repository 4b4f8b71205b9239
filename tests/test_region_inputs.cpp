// The region analyses' inputs: the closed-loop seam's arbitrary initial states for every
// registered model, and bad input refused with the value.
#include "test_region_support.h"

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
