// FlCertifier::branch_jacobian (models/pm_certificate_flow.cpp): the interval Jacobian of one
// branch of the saturation of seed 000's FL loop, the gains cancelled in closed form.
// Source: central differences of flow_model's own right-hand side at saturated states (where
// the saturated branch is the loop itself); branch 0 is the closed-loop matrix M exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "models/pm_certificate.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

TEST(BranchJacobian, EnclosesTheSaturatedLoopsJacobianAndIsNarrowerThanFlowModels) {
  pm::Params p;
  p.viscosity_pa_s = 0.0;  // vacuum
  const pm::Plant plant = pm_plant(p);
  const RowVec4 K = pm::lqr_gains(plant.a1, plant.sigma, plant.p, 3.16e-6).K;
  const pm::FlCertifier fc(plant, K);
  const auto fm = fc.flow_model();
  const Vec4 z = fc.initial_zeta(2e-3);
  ASSERT_GT(fc.xi_point(z), 1.2 * fc.sat_limit());  // a saturated start (precondition)
  auto fd_jac = [&](const Vec4& y) {  // central differences of f, step 1e-9 per coordinate
    Mat4 J;
    for (int j = 0; j < 4; ++j) {
      Vec4 a = y, b = y, fa, fb;
      a(j) += 1e-9;
      b(j) -= 1e-9;
      fm.f_point(a.data(), fa.data());
      fm.f_point(b.data(), fb.data());
      J.col(j) = (fa - fb) / 2e-9;
    }
    return J;
  };
  Interval box[4], J[16];
  for (int i = 0; i < 4; ++i) box[i] = Interval(z(i) - 1e-6, z(i) + 1e-6);
  ASSERT_TRUE(fc.branch_jacobian(box, 0, J));
  for (int i = 0; i < 16; ++i) EXPECT_TRUE(J[i].lo == fc.closed_loop().a[i].lo && J[i].hi == fc.closed_loop().a[i].hi);
  ASSERT_TRUE(fc.branch_jacobian(box, +1, J));
  for (int k = 0; k < 17; ++k) {  // the box's 16 corners and its centre
    Vec4 y = z;
    if (k < 16)
      for (int i = 0; i < 4; ++i) y(i) += (k >> i & 1) ? 1e-6 : -1e-6;
    ASSERT_GT(fc.xi_point(y), fc.sat_limit());
    const Mat4 Jfd = fd_jac(y);
    for (int i = 0; i < 16; ++i) {
      const double tol = 1e-5 * (1.0 + std::abs(Jfd(i / 4, i % 4)));  // the differences' error
      EXPECT_GE(Jfd(i / 4, i % 4), J[i].lo - tol) << "entry " << i << " corner " << k;
      EXPECT_LE(Jfd(i / 4, i % 4), J[i].hi + tol) << "entry " << i << " corner " << k;
    }
  }
  // narrower than flow_model's Jacobian over the same box (the gains there do not cancel)
  Interval Jf[16];
  ASSERT_TRUE(fm.jac_box(box, Jf));
  for (int j = 12; j < 16; ++j) EXPECT_LT(J[j].rad(), Jf[j].rad()) << "entry " << j;
  // a box outside the coordinates' domain (the magnet 1 m away) is refused
  Interval far[4] = {Interval(1.0), Interval(0.0), Interval(0.0), Interval(0.0)};
  EXPECT_FALSE(fc.branch_jacobian(far, +1, J));
}
