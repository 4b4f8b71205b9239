// Seed 002 (Sorour, MSc thesis IUG 2015): em2d-vertical and em2d-horizontal (models/em2d.h,
// models/em_lead.h). Every expected value names where it is printed in
// ../shared/seeds/002_fbcd85653570d0db.txt and the tolerance is the printed rounding unless
// stated otherwise. Where a printed number contradicts its own model, the test says so and
// checks the recomputed value.
#include "models/em1d.h"
#include "models/em2d.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "engine/error.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "test_em_support.h"

using namespace roasweep;

namespace {

// Roots of a monic-or-not polynomial, coefficients in descending powers (MATLAB order).
std::vector<cd> roots(std::vector<double> c) {
  const int n = static_cast<int>(c.size()) - 1;
  Mat C = Mat::Zero(n, n);
  for (int j = 0; j < n; ++j) C(0, j) = -c[j + 1] / c[0];
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  const Eigen::VectorXcd ev = eigenvalues(C);
  std::vector<cd> r(ev.data(), ev.data() + n);
  std::sort(r.begin(), r.end(), [](cd a, cd b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return r;
}

// (s + p)(s³ + a2 s² + a1 s + a0) + K (s + z): the unity-feedback characteristic polynomial
// of the appendix scripts 4 and 5 (feedback(Kc*num1*(s+a)/((s+b)*den), 1)).
std::vector<double> lead_char_poly(double K, double z, double p, double a2, double a1, double a0) {
  return {1.0, a2 + p, a1 + p * a2, a0 + p * a1 + K, p * a0 + K * z};
}

em::Plant vertical_plant() { return em2d::make_vertical_plant({}); }

em::Plant horizontal_plant() { return em2d::make_horizontal_plant({}); }

}  // namespace

// ------------------------------------------------------------------- em2d-vertical --

// §2.4.1: i_e = 0.24467655 A (computed with K_c = 68.823e−6, printed as "6.8.823e−6"),
// v_e = 1.712736 V; A of (2.45); G_v numerator −4009.37 (2.46); poles −350, ±44.2945.
TEST(Em2dVertical, EquilibriumAndLinearisation) {
  const em::Plant p = vertical_plant();
  EXPECT_NEAR(p.i_e, 0.24467655, 5e-9);
  EXPECT_NEAR(p.i_e, 0.244677, 5e-7);
  EXPECT_NEAR(p.v_e, 1.712736, 5e-7);
  const Mat3 A = p.A();
  EXPECT_NEAR(A(1, 0), 1962.0, 5e-4);
  EXPECT_NEAR(A(1, 2), -80.1875, 5e-5);
  EXPECT_NEAR(A(2, 2), -350.0, 1e-12);
  EXPECT_NEAR(p.B()(2), 50.0, 1e-12);
  EXPECT_NEAR(p.a3 * p.B()(2), -4009.37, 5e-3);
  expect_roots(sorted_eigs(A), {cd(-350, 0), cd(-44.2945, 0), cd(44.2945, 0)}, 5e-5,
               "(2.46) poles");
}

// §2.4.1: Co displayed "1.0e+06 *": [0 0 −0.0040; 0 −0.0040 1.4033; 0.0001 −0.0175 6.1250].
TEST(Em2dVertical, ControllabilityRankThree) {
  const Mat C = ctrb(vertical_plant());
  EXPECT_EQ(Eigen::FullPivLU<Mat>(C).rank(), 3);
  const double s = 1e6, d = 0.5e-4 * s;
  EXPECT_NEAR(C(0, 2), -0.0040 * s, d);
  EXPECT_NEAR(C(1, 1), -0.0040 * s, d);
  EXPECT_NEAR(C(1, 2), 1.4033 * s, d);
  EXPECT_NEAR(C(2, 0), 0.0001 * s, d);
  EXPECT_NEAR(C(2, 1), -0.0175 * s, d);
  EXPECT_NEAR(C(2, 2), 6.1250 * s, d);
}

// Appendix script 4: unity feedback of 4690·4009.37 (s+34.71)/((s+354.44)(s³+350s²−1962s−686700));
// (4.10) poles "1.0e+02 *(−5.3427, −0.7099 ± 1.4877i, −0.2819)" (±0.005 in hundreds = 0.5e−2·100).
// SEED SLIP: the printed (4.10) denominator "s⁴ + 704.4 s³ + 122092 s² + 4.093e08" omits the
// s¹ coefficient 1.742e7; its roots are not the printed poles (checked below).
TEST(Em2dVertical, ClosedLoopPoles410FromPrintedTransferFunctions) {
  const std::vector<double> cp = lead_char_poly(4690 * 4009.37, 34.71, 354.44, 350, -1962, -686700);
  EXPECT_NEAR(cp[1], 704.4, 0.05);
  EXPECT_NEAR(cp[2], 122092, 0.5);
  EXPECT_NEAR(cp[3], 1.742e7, 0.0005e7);  // missing from the printed (4.10)
  EXPECT_NEAR(cp[4], 4.093e8, 0.0005e8);
  EXPECT_NEAR(4690 * 4009.37, 1.88e7, 0.005e7);          // numerator of (4.10)
  EXPECT_NEAR(4690 * 4009.37 * 34.71, 6.527e8, 0.0005e8);
  const std::vector<cd> want = {cd(-534.27, 0), cd(-70.99, -148.77), cd(-70.99, 148.77),
                                cd(-28.19, 0)};
  expect_roots(roots(cp), want, 0.005, "(4.10) from script 4");
  // The printed denominator without the s term has different roots (a pair in the RHP).
  const auto printed = roots({1.0, 704.4, 122092, 0.0, 4.093e8});
  EXPECT_GT(printed.back().real(), 0.0);
}

// The closed loop simulated (nonlinear plant + compensator state) linearises to the same
// poles: our A, B are the unrounded ones, so the tolerance is 0.01 1/s.
TEST(Em2dVertical, NonlinearLoopLinearisesToPoles410) {
  const auto sys = build(em2d::vertical_spec(), default_params(em2d::vertical_spec()));
  const auto loop = std::dynamic_pointer_cast<const em::LeadLoop>(sys->close(0));
  ASSERT_TRUE(loop);
  expect_roots(sorted_eigs(loop->closed_loop_matrix()),
               {cd(-534.27, 0), cd(-70.99, -148.77), cd(-70.99, 148.77), cd(-28.19, 0)}, 0.01,
               "(4.10) nonlinear loop");
  // The exact Jacobian at the equilibrium is that matrix.
  double s[4], J[16];
  loop->initial_state(0.0, s);
  loop->jacobian(s, J);
  const Mat4 Acl = loop->closed_loop_matrix();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(J[i + 4 * j], Acl(i, j), 1e-9 * (1 + std::abs(Acl(i, j))));
}

// ----------------------------------------------------------------- em2d-horizontal --

// §2.4.2: i_e = 0.734029651 A, v_e = 2.56910378 V from (2.65)–(2.66) with I_hc = 0.24467655 A.
TEST(Em2dHorizontal, EquilibriumCurrentAndVoltage) {
  const em::Plant p = horizontal_plant();
  EXPECT_NEAR(p.i_e, 0.734030, 5e-7);
  EXPECT_NEAR(p.v_e, 2.569104, 5e-7);
}

// SEED SLIP (2.60)/(2.67)/(2.74): the printed slope a1 = 654 s⁻² is |−981 + 327|, i.e. the
// two terms of (2.67) with one sign flipped; it is the derivative of neither the printed
// (2.60) (−981 − 327 = −1308: both coils pushing) nor the physical force law (981 + 327 =
// +1308: both coils attracting). The physical open-loop poles are −350, ±36.166 1/s — the
// "positive pole (36)" of the seed's text — not the printed ±25.5734.
TEST(Em2dHorizontal, PhysicalSlopeIs1308NotPrinted654) {
  const em::Plant p = horizontal_plant();
  const double m = 0.0084, K = 68.823e-6, I = 0.24467655, x = 0.01, b = 0.04;
  const double t1 = 2 * I * I * K / (m * x * x * x);                  // coil 1 term
  const double t2 = 2 * p.i_e * p.i_e * K / (m * std::pow(b - x, 3));  // coil 2 term
  EXPECT_NEAR(t1, 981.0, 0.5);
  EXPECT_NEAR(t2, 327.0, 0.5);
  EXPECT_NEAR(-t1 + t2, -654.0, 0.5);   // (2.67) as printed
  EXPECT_NEAR(p.a1, t1 + t2, 1e-9 * t1);  // physical model
  EXPECT_NEAR(p.a1, 1308.0, 0.5);
  EXPECT_NEAR(p.a3, +13.3646, 5e-5);      // printed −13.3646 (sign of the printed (2.60))
  expect_roots(sorted_eigs(p.A()), {cd(-350, 0), cd(-36.166, 0), cd(36.166, 0)}, 5e-4,
               "physical open-loop poles");
  // The printed A (2.74) does have the printed poles ±25.5734 (§2.4.2).
  Mat3 Ap;
  Ap << 0, 1, 0, 654, 0, -13.3646, 0, 0, -350;
  expect_roots(sorted_eigs(Ap), {cd(-350, 0), cd(-25.5734, 0), cd(25.5734, 0)}, 5e-5,
               "printed (2.74) poles");
  EXPECT_NEAR(350 * 654.0, 228900.0, 1e-9);  // (2.75) constant term
}

// Appendix script 5 / (4.11): unity feedback of 10590·1336 (s+24)/((s+360)(s³+350s²−654s−228900))
// (script 5's num1 = 1336, as §4.3 prints G_h; (2.75) has 1336.46, whose poles differ from
// the printed ones by up to 0.04 1/s, more than the printed rounding):
// coefficients 710, 125346, 1.368e7, 2.572e8 and poles "1.0e+02 *(−5.1684, −0.8506 ± 1.1983i,
// −0.2304)". (Script 5 as printed sets a = 24.3, b = 360.2, which do NOT give (4.11): 3.396e8
// = K·24 requires z = 24; the text's C_h = 10590 (s+24)/(s+360) does.)
TEST(Em2dHorizontal, ClosedLoopPoles411FromPrintedTransferFunctions) {
  const double K = 10590 * 1336.0;
  const auto cp = lead_char_poly(K, 24, 360, 350, -654, -228900);
  EXPECT_NEAR(cp[1], 710, 1e-9);
  EXPECT_NEAR(cp[2], 125346, 1e-6);
  EXPECT_NEAR(cp[3], 1.368e7, 0.0005e7);
  EXPECT_NEAR(cp[4], 2.572e8, 0.0005e8);
  EXPECT_NEAR(K * 24, 3.396e8, 0.0005e8);
  expect_roots(roots(cp), {cd(-516.84, 0), cd(-85.06, -119.83), cd(-85.06, 119.83), cd(-23.04, 0)},
               0.005, "(4.11) from script 5");
  EXPECT_GT(std::abs(10590 * 1336 * 24.3 - 3.396e8), 0.03e8);  // script 5's a = 24.3 does not
}

// What the printed compensator does on the PHYSICAL plant (a1 = 1308, a3 = +13.3646): with
// the polarity that makes it negative feedback it still stabilises, with these poles
// (measured here, not printed anywhere): characteristic polynomial
// (s+360)(s+350)(s²−1308) + 10590·1336.46 (s+24). With the seed's polarity (v − v_e = +C e,
// right for its printed a3 < 0) the loop is unstable: its constant term is negative.
TEST(Em2dHorizontal, PrintedCompensatorOnPhysicalPlant) {
  const auto sys = build(em2d::horizontal_spec(), default_params(em2d::horizontal_spec()));
  const auto loop = std::dynamic_pointer_cast<const em::LeadLoop>(sys->close(0));
  ASSERT_TRUE(loop);
  const auto ev = sorted_eigs(loop->closed_loop_matrix());
  for (const cd& l : ev) EXPECT_LT(l.real(), 0.0);
  // Same poles from the polynomial with the physical, unrounded plant.
  const em::Plant p = horizontal_plant();
  const double Kp = 10590 * p.a3 * 100;  // k · |a3| / L2
  const auto cp = lead_char_poly(Kp, 24, 360, 350, -p.a1, -350 * p.a1);
  expect_roots(ev, roots(cp), 1e-6, "physical loop vs polynomial");
  expect_roots(ev, {cd(-517.04, 0), cd(-88.87, -119.66), cd(-88.87, 119.66), cd(-15.22, 0)}, 0.01,
               "physical loop poles");
  const auto wrong = roots(lead_char_poly(-Kp, 24, 360, 350, -p.a1, -350 * p.a1));
  EXPECT_GT(wrong.back().real(), 0.0);
}

// The printed (2.60) taken literally (both coils pushing; force_signs = printed): its
// slope is −981 − 327 = −1308 s⁻², again not the printed 654, and a3 = −13.3646 as printed.
// The printed compensator with the seed's polarity stabilises that model too; the loop
// matrix equals the polynomial (s+360)(s+350)(s²+1308) + 10590·1336.46 (s+24).
TEST(Em2dHorizontal, PrintedForceSignsModel) {
  ParamValues v = default_params(em2d::horizontal_spec());
  v.set_text("force_signs", "printed");
  const auto sys = build(em2d::horizontal_spec(), v);
  const auto loop = std::dynamic_pointer_cast<const em::LeadLoop>(sys->close(0));
  ASSERT_TRUE(loop);
  const em::Plant& p = loop->plant();
  EXPECT_NEAR(p.i_e, 0.734030, 5e-7);
  EXPECT_NEAR(p.a1, -1308.0, 0.5);
  EXPECT_NEAR(p.a3, -13.3646, 5e-5);
  const auto ev = sorted_eigs(loop->closed_loop_matrix());
  const double K = 10590 * (-p.a3) * 100;
  expect_roots(ev, roots(lead_char_poly(K, 24, 360, 350, -p.a1, -350 * p.a1)), 1e-6, "printed-sign loop");
  for (const cd& l : ev) EXPECT_LT(l.real(), 0.0);
  v.set_text("force_signs", "both");
  EXPECT_THROW(build(em2d::horizontal_spec(), v), InputError);
}
