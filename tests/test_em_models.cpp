// Seed 002 (Sorour, MSc thesis IUG 2015): em1d, em2d-vertical, em2d-horizontal
// (models/em_lead.h, em1d.h, em2d.h). Every expected value names where it is printed in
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

using namespace roasweep;
using cd = std::complex<double>;
using em::Mat3;
using em::Vec3;

namespace {

// Roots of a monic-or-not polynomial, coefficients in descending powers (MATLAB order).
std::vector<cd> roots(std::vector<double> c) {
  const int n = static_cast<int>(c.size()) - 1;
  Mat C = Mat::Zero(n, n);
  for (int j = 0; j < n; ++j) C(0, j) = -c[j + 1] / c[0];
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  const Eigen::VectorXcd ev = C.eigenvalues();
  std::vector<cd> r(ev.data(), ev.data() + n);
  std::sort(r.begin(), r.end(), [](cd a, cd b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return r;
}

std::vector<cd> sorted_eigs(const Mat& A) {
  const Eigen::VectorXcd ev = A.eigenvalues();
  std::vector<cd> r(ev.data(), ev.data() + ev.size());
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

void expect_roots(const std::vector<cd>& got, const std::vector<cd>& want, double tol,
                  const char* what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].real(), want[i].real(), tol) << what << " root " << i;
    EXPECT_NEAR(got[i].imag(), want[i].imag(), tol) << what << " root " << i;
  }
}

Mat ctrb(const em::Plant& p) {
  Mat C(3, 3);
  const Mat3 A = p.A();
  const Vec3 B = p.B();
  C.col(0) = B;
  C.col(1) = A * B;
  C.col(2) = A * A * B;
  return C;
}

em::Plant em1d_plant() { return em1d::make_plant({}); }
em::Plant vertical_plant() { return em2d::make_vertical_plant({}); }
em::Plant horizontal_plant() { return em2d::make_horizontal_plant({}); }

std::unique_ptr<System> build(const ModelSpec& spec, ParamValues v) {
  static FileDataSource data;
  return spec.build(v, data);
}

}  // namespace

// ---------------------------------------------------------------------------- em1d --

// §2.3: i_e = 0.346024896 A, v_e = 1.211087136 V (printed to 9 digits; tolerance 1e-9 A/V
// would test the seed's own arithmetic, we use 6 significant digits: ±5e-7).
TEST(Em1d, EquilibriumCurrentAndVoltage) {
  const em::Plant p = em1d_plant();
  EXPECT_NEAR(p.i_e, 0.346025, 5e-7);
  EXPECT_NEAR(p.v_e, 1.211087, 5e-7);
  EXPECT_NEAR(p.i_e, 0.346024896, 1e-9);  // the 9 digits printed below (2.10)
}

// (2.18): A = [0 1 0; 1962 0 −56.7011; 0 0 −350], B = (0, 0, 100).
TEST(Em1d, LinearisationMatrices) {
  const em::Plant p = em1d_plant();
  const Mat3 A = p.A();
  EXPECT_NEAR(A(1, 0), 1962.0, 5e-4);   // printed as an integer; exact: 2g/x_e = 1962
  EXPECT_NEAR(A(1, 2), -56.7011, 5e-5);
  EXPECT_NEAR(A(2, 2), -350.0, 1e-12);
  EXPECT_DOUBLE_EQ(A(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(A(0, 0), 0.0);
  EXPECT_NEAR(p.B()(2), 100.0, 1e-12);
}

// (2.19) G(s) = −5670/(s³ + 350 s² − 1962 s − 686700); poles −350, ±44.2945 (§2.3.2).
TEST(Em1d, TransferFunctionAndOpenLoopPoles) {
  const em::Plant p = em1d_plant();
  EXPECT_NEAR(p.a3 * p.B()(2), -5670.0, 0.5);  // numerator, printed to 4 digits
  // Denominator (s + R/L)(s² − a1):
  EXPECT_NEAR(350.0 * p.a1, 686700.0, 0.5);
  const auto ev = sorted_eigs(p.A());
  expect_roots(ev, {cd(-350, 0), cd(-44.2945, 0), cd(44.2945, 0)}, 5e-5, "(2.19) poles");
}

// §2.3.2: controllability matrix rank 3; entries at MATLAB's "1.0e+07 *" 4-decimal display:
// [0 0 −0.0006; 0 −0.0006 0.1985; 0 −0.0035 1.2250] e7 (the seed's (1,3) reads "−0.006e7",
// a dropped zero: A²B(1) = a3·100 = −5670 = −0.0006e7 displayed).
TEST(Em1d, ControllabilityRankThree) {
  const Mat C = ctrb(em1d_plant());
  Eigen::FullPivLU<Mat> lu(C);
  EXPECT_EQ(lu.rank(), 3);
  const double s = 1e7, d = 0.5e-4 * s;
  EXPECT_NEAR(C(0, 2), -0.0006 * s, d);
  EXPECT_NEAR(C(1, 1), -0.0006 * s, d);
  EXPECT_NEAR(C(1, 2), 0.1985 * s, d);
  EXPECT_NEAR(C(2, 1), -0.0035 * s, d);
  EXPECT_NEAR(C(2, 2), 1.2250 * s, d);
}

// The reconstructed 1-D compensator (4690/√2) gives the closed-loop poles of (4.10): the 1-D
// plant is the vertical plant with the voltage scaled by √2.
TEST(Em1d, RescaledVerticalCompensatorHasPolesOf410) {
  const auto sys = build(em1d::spec(), default_params(em1d::spec()));
  const auto loop = std::dynamic_pointer_cast<const em::LeadLoop>(sys->close(0));
  ASSERT_TRUE(loop);
  expect_roots(sorted_eigs(loop->closed_loop_matrix()),
               {cd(-534.27, 0), cd(-70.99, -148.77), cd(-70.99, 148.77), cd(-28.19, 0)}, 0.01,
               "(4.10) poles, 1-D loop");
}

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

// --------------------------------------------------------------- nonlinear loops --

// Exact (AutoDiff) Jacobian against central differences away from the equilibrium.
TEST(EmLeadLoop, JacobianMatchesFiniteDifferences) {
  const auto sys = build(em2d::horizontal_spec(), default_params(em2d::horizontal_spec()));
  const auto loop = sys->close(0);
  const double s[4] = {0.0123, -0.05, 0.7, 1e-6};
  double J[16];
  loop->jacobian(s, J);
  for (int j = 0; j < 4; ++j) {
    const double h = 1e-7 * std::max(1e-3, std::abs(s[j]));
    double sp[4], sm[4], fp[4], fm[4];
    std::copy(s, s + 4, sp);
    std::copy(s, s + 4, sm);
    sp[j] += h;
    sm[j] -= h;
    loop->rhs(sp, fp);
    loop->rhs(sm, fm);
    for (int i = 0; i < 4; ++i) {
      const double fd = (fp[i] - fm[i]) / (2 * h);
      EXPECT_NEAR(J[i + 4 * j], fd, 1e-5 * (1 + std::abs(fd))) << i << "," << j;
    }
  }
}

// The certified neighbourhood: the equilibrium is in it, 1 mm off is not, and along random
// directions on its boundary the Lyapunov function decreases along the NONLINEAR rhs.
TEST(EmLeadLoop, CertifiedNeighbourhoodIsDecreasing) {
  for (const ModelSpec* spec : {&em1d::spec(), &em2d::vertical_spec(), &em2d::horizontal_spec()}) {
    const auto sys = build(*spec, default_params(*spec));
    const auto loop = std::dynamic_pointer_cast<const em::LeadLoop>(sys->close(0));
    ASSERT_TRUE(loop);
    double s0[4];
    loop->initial_state(0.0, s0);
    EXPECT_TRUE(loop->converged(s0)) << spec->name;
    double s1[4];
    loop->initial_state(1e-3, s1);
    EXPECT_FALSE(loop->converged(s1)) << spec->name;
    EXPECT_GT(loop->lyapunov_level(), 0.0) << spec->name;
    // Boundary points: scale random directions onto the level set by bisection on converged().
    std::srand(7);
    const double sc[4] = {1e-3, 1e-1, 1e-1, 1e-5};
    for (int k = 0; k < 50; ++k) {
      double dir[4];
      for (double& d : dir) d = 2.0 * std::rand() / RAND_MAX - 1.0;
      auto at = [&](double t, double* s) {
        for (int i = 0; i < 4; ++i) s[i] = s0[i] + t * dir[i] * sc[i];
      };
      double lo = 0, hi = 1;
      double s[4];
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        at(mid, s);
        (loop->converged(s) ? lo : hi) = mid;
      }
      at(lo, s);
      EXPECT_NEAR(loop->lyapunov_value(s), loop->lyapunov_level(), 1e-9 * loop->lyapunov_level());
      EXPECT_LT(loop->lyapunov_derivative(s), 0.0) << spec->name << " direction " << k;
    }
  }
}

// em1d with the 4690/√2 compensator and em2d-vertical with 4690 are the same loop in x:
// their ROA' must agree (to the bisection tolerance; different current scales change the
// certified set slightly, so 2 tolerances).
TEST(EmLeadLoop, Em1dAndVerticalHaveTheSameRoa) {
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;
  ro.scan_step = 2.5e-4;
  ro.scan_max = 25e-3;
  ro.tol = 2e-5;
  ro.check_interval = false;
  const auto s1 = build(em1d::spec(), default_params(em1d::spec()));
  const auto s2 = build(em2d::vertical_spec(), default_params(em2d::vertical_spec()));
  const RoaResult r1 = find_roa(*s1->close(0), integ, io, ro);
  const RoaResult r2 = find_roa(*s2->close(0), integ, io, ro);
  EXPECT_GT(r1.low.boundary, 1e-3);
  EXPECT_GT(r1.high.boundary, 1e-3);
  EXPECT_NEAR(r1.low.boundary, r2.low.boundary, 2 * ro.tol);
  EXPECT_NEAR(r1.high.boundary, r2.high.boundary, 2 * ro.tol);
  EXPECT_EQ(r1.counts[Outcome::solver_failure], 0);
}

// Drive limits, measured behaviour (docs/models.md): without a lower voltage limit the lead
// compensator drives the current through zero when the ball starts too close (−2.5 mm), and
// since the force goes with i² the reversed current pulls the ball into the magnet. With
// v_min = 0 V the current cannot reverse and x_L grows; the saturation corners are restart
// events.
TEST(EmLeadLoop, LowerVoltageLimitPreventsCurrentReversal) {
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;
  ro.scan_step = 2.5e-4;
  ro.scan_max = 25e-3;
  ro.tol = 2e-5;
  ro.check_interval = false;
  ParamValues v = default_params(em2d::vertical_spec());
  const auto free = build(em2d::vertical_spec(), v);
  double i_min = 1e9;
  SampleObserver obs;
  obs.dt = 1e-4;
  obs.on_sample = [&](double, const double* s) { i_min = std::min(i_min, s[2]); };
  const RunResult run = integ.run_displacement(*free->close(0), -2.5e-3, io, &obs);
  EXPECT_EQ(run.outcome, Outcome::captured);
  EXPECT_LT(i_min, 0.0);
  v.set_number("v_min", 0.0);
  v.set_number("v_max", 12.0);
  const auto sat = build(em2d::vertical_spec(), v);
  EXPECT_EQ(sat->close(0)->events().size(), 4u);
  const RunResult run2 = integ.run_displacement(*sat->close(0), -2.5e-3, io);
  EXPECT_EQ(run2.outcome, Outcome::converged);
  EXPECT_GT(run2.restarts, 0);
  const RoaResult rf = find_roa(*free->close(0), integ, io, ro);
  const RoaResult rs = find_roa(*sat->close(0), integ, io, ro);
  EXPECT_GT(rs.low.boundary, rf.low.boundary + 1e-3);
}

// Regression values (MEASURED at the commit that added them, recorded in docs/models.md,
// not from the seed): ROA' of the three models with their defaults, tolerance 2 × the
// bisection tolerance of 0.01 mm. Update both places together if the model changes.
TEST(EmLeadLoop, RoaRegression) {
  struct Case {
    const ModelSpec* spec;
    double x_L, x_H;
  };
  const Case cases[] = {{&em1d::spec(), 2.294e-3, 1.719e-3},
                        {&em2d::vertical_spec(), 2.294e-3, 1.719e-3},
                        {&em2d::horizontal_spec(), 1.231e-3, 1.856e-3}};
  Integrator integ;
  IntegratorOptions io;
  for (const Case& c : cases) {
    RoaOptions ro;
    ro.scan_step = c.spec->default_scan_step;
    ro.scan_max = c.spec->default_scan_max;
    ro.tol = c.spec->default_tol;
    const auto sys = build(*c.spec, default_params(*c.spec));
    const RoaResult r = find_roa(*sys->close(0), integ, io, ro);
    EXPECT_NEAR(r.low.boundary, c.x_L, 2 * ro.tol) << c.spec->name;
    EXPECT_NEAR(r.high.boundary, c.x_H, 2 * ro.tol) << c.spec->name;
    ASSERT_TRUE(r.low.interval && r.high.interval);
    EXPECT_TRUE(*r.low.interval && *r.high.interval) << c.spec->name;
  }
}

// A lead gain too low to stabilise the linearisation: no certificate, nothing converges,
// ROA' = 0 (a sweep over the gain crosses this boundary without errors).
TEST(EmLeadLoop, UnstableLinearisationHasNoCertificate) {
  ParamValues v = default_params(em2d::vertical_spec());
  v.set_number("lead_gain", 100.0);
  const auto sys = build(em2d::vertical_spec(), v);
  const auto loop = std::dynamic_pointer_cast<const em::LeadLoop>(sys->close(0));
  ASSERT_TRUE(loop);
  EXPECT_GT(loop->closed_loop_matrix().eigenvalues().real().maxCoeff(), 0.0);
  double s0[4];
  loop->initial_state(0.0, s0);
  EXPECT_FALSE(loop->converged(s0));
  EXPECT_NE(loop->describe_convergence().find("none"), std::string::npos);
  Integrator integ;
  RoaOptions ro;
  ro.scan_step = 1e-3;
  ro.scan_max = 5e-3;
  ro.check_interval = false;
  const RoaResult r = find_roa(*loop, integ, IntegratorOptions{}, ro);
  EXPECT_EQ(r.counts[Outcome::converged], 0);
  EXPECT_LT(r.payoff(), 1e-3);
}

// ------------------------------------------------------------------------ input errors --

TEST(EmModels, RejectsSetPointsWithoutEquilibrium) {
  ParamValues v = default_params(em2d::horizontal_spec());
  v.set_number("set_point", 0.045);  // beyond coil 2 (b = 40 mm)
  EXPECT_THROW(build(em2d::horizontal_spec(), v), InputError);
  ParamValues w = default_params(em1d::spec());
  w.set_number("set_point", 0.5e-3);  // inside the capture gap
  EXPECT_THROW(build(em1d::spec(), w), InputError);
  ParamValues d = default_params(em1d::spec());
  d.set_number("v_max", 1.0);  // below v_e = 1.211 V
  EXPECT_THROW(build(em1d::spec(), d), InputError);
}

TEST(EmModels, Registered) {
  for (const char* n : {"em1d", "em2d-vertical", "em2d-horizontal"})
    EXPECT_EQ(find_model(n).name, n);
}
