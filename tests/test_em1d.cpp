// Seed 002 (Sorour, MSc thesis IUG 2015) §2.3: em1d (models/em1d.h, models/em_lead.h). Every
// expected value names where it is printed in ../shared/seeds/002_fbcd85653570d0db.txt and the
// tolerance is the printed rounding unless stated otherwise. Where a printed number contradicts
// its own model, the test says so and checks the recomputed value.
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

em::Plant em1d_plant() { return em1d::make_plant({}); }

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
