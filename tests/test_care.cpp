// CARE / LQR with cross term (engine/care.h) and the seed 000 gains (independent reference values).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/care.h"
#include "models/pm_levitation.h"

using namespace roasweep;

// Scalar LQR, ẋ = a x + b u, cost q x² + r u²: P = r (a + sqrt(a² + b² q / r)) / b²,
// K = b P / r (closed form of the scalar Riccati equation).
TEST(Care, ScalarClosedForm) {
  const double a = 3.0, b = 2.0, q = 5.0, r = 0.7;
  Mat A(1, 1), B(1, 1), Q(1, 1), R(1, 1), N = Mat::Zero(1, 1);
  A << a; B << b; Q << q; R << r;
  const LqrResult res = lqr(A, B, Q, R, N);
  const double P = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
  EXPECT_NEAR(res.P(0, 0), P, 1e-12 * P);
  EXPECT_NEAR(res.K(0, 0), b * P / r, 1e-12 * b * P / r);
}

// The cross term must equal the completed-square form: cost xᵀQx + 2xᵀNu + uᵀRu with
// u = v − R⁻¹Nᵀx is the cost xᵀ(Q − NR⁻¹Nᵀ)x + vᵀRv for the system (A − BR⁻¹Nᵀ, B);
// so K = K̄ + R⁻¹Nᵀ where K̄ is the gain of the transformed problem.
TEST(Care, CrossTermEqualsTransformedProblem) {
  Mat A(2, 2), B(2, 1), Q(2, 2), R(1, 1), N(2, 1);
  A << 0, 1, 2, -0.5;
  B << 0, 1;
  Q << 2, 0.3, 0.3, 1;
  R << 0.5;
  N << 0.2, -0.1;
  const LqrResult with_n = lqr(A, B, Q, R, N);
  const Mat Abar = A - B * R.inverse() * N.transpose();
  const Mat Qbar = Q - N * R.inverse() * N.transpose();
  const LqrResult plain = lqr(Abar, B, Qbar, R, Mat::Zero(2, 1));
  const Mat K2 = plain.K + R.inverse() * N.transpose();
  EXPECT_LT((with_n.K - K2).norm(), 1e-12 * K2.norm());
}

struct GainCase {
  double a1, sigma, beta;
  std::array<double, 4> K;  // independent reference values
};

class SeedGains : public ::testing::TestWithParam<GainCase> {};

TEST_P(SeedGains, MatchReferenceAndResidual) {
  const GainCase c = GetParam();
  pm::Params p;  // ω_n = 39.8, ζ = 0.7, α = 67 (seed 000 §II-B)
  const LqrResult r = pm::lqr_gains(c.a1, c.sigma, p, c.beta);
  const RowVec4 K = r.K;
  EXPECT_LT(r.residual, 1e-9);  // CARE residual < 1e-9 relative
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(K(i), c.K[i], 1e-6 * std::abs(c.K[i])) << "k" << i + 1;  // 1e-6 relative
}

INSTANTIATE_TEST_SUITE_P(
    IndependentReference, SeedGains,
    ::testing::Values(
        GainCase{1343.91, 0.0, 1e-6, {-6.5065191308, -0.1766484088, 4.8752219413, 0.0607774996}},
        GainCase{1343.91, 57.6923, 1e-5, {-2.38155598, -0.0315393275, 1.18192228, 0.0322326627}},
        GainCase{1000.0, 10.0, 1e-8, {-14.3819527074, -0.359678871, 7.0689808128, 0.0742630468}}),
    [](const ::testing::TestParamInfo<GainCase>& i) {
      return "case" + std::to_string(i.index + 1);
    });

// Over the whole default β search range the Riccati solution stays accurate.
TEST(Care, ResidualAcrossBetaRange) {
  pm::Params p;
  for (double lb = -10; lb <= -2; lb += 0.5) {
    EXPECT_LT(pm::lqr_gains(1343.91, 3200.0, p, std::pow(10.0, lb)).residual, 1e-9) << "beta = 1e" << lb;
    EXPECT_LT(pm::lqr_gains(1343.91, 0.0, p, std::pow(10.0, lb)).residual, 1e-9) << "beta = 1e" << lb;
  }
}

TEST(Care, UnstabilisableThrows) {
  Mat A(2, 2), B(2, 1), Q = Mat::Identity(2, 2), R = Mat::Identity(1, 1), N = Mat::Zero(2, 1);
  A << 1, 0, 0, 2;  // unstable mode 2 not reachable from B
  B << 1, 0;
  EXPECT_THROW(lqr(A, B, Q, R, N), std::runtime_error);
}

TEST(Lyapunov, SolvesEquation) {
  Mat A(3, 3);
  A << -1, 2, 0, 0, -3, 1, 0.5, 0, -2;
  const Mat C = Mat::Identity(3, 3);
  const Mat X = lyapunov(A, C);
  EXPECT_LT((A.transpose() * X + X * A + C).norm(), 1e-12);
}
