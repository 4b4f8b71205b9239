// The invariant-ellipsoid design of a linear loop with one saturated input
// (engine/saturated_lmi.h). Expected values: an independent computation, the same Hu-Lin
// semidefinite program solved by CVXOPT's interior-point SDP solver (Python, cvxopt.solvers.sdp,
// default tolerances, relative gap 1e-6) for seed 000's linearised feedback-linearised loop
// (a1 = 1343.91 1/s², ω_n = 39.8 rad/s, ζ = 0.7, α = 67 1/s, S = 81.62 mm/s, the vacuum LQR gain
// at β = 3.16e-6) at three drag coefficients σ and two decay margins; and the matrix
// inequalities themselves checked by eigenvalues of the returned P and H.
// CVXOPT was run with abstol 1e-13, reltol 1e-10, feastol 1e-10 (at its defaults the absolute
// gap 1e-7 is several per cent of τ here).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "engine/saturated_lmi.h"

using namespace roasweep;

namespace {

struct Loop {
  Mat A;
  Vec b, F, d;
  double u;
};

Loop linearised_pm(double sigma) {
  const double a1 = 1343.910597055931, wn = 39.8, z = 0.7, al = 67.0, S = 0.08162;
  const double K[4] = {-5.8063904323368645, -0.15809123743749315, 4.451385934224221,
                       0.05794725401674466};
  Loop l;
  l.A = Mat::Zero(4, 4);
  l.A(0, 1) = 1;
  l.A(1, 0) = a1;
  l.A(1, 1) = -sigma;
  l.A(1, 2) = -a1;
  l.A(2, 3) = 1;
  l.A(3, 3) = -al;
  l.b = Vec::Unit(4, 3);
  l.F = Vec(4);
  l.F << -wn * wn * K[0], -wn * wn * K[1], -wn * wn - wn * wn * K[2],
      -(2 * z * wn - al) - wn * wn * K[3];
  l.d = Vec::Unit(4, 0);
  l.u = al * S;
  return l;
}

double max_eig(const Mat& S) {
  return symmetric_eigenvalues(Mat(0.5 * (S + S.transpose()))).maxCoeff();
}

}  // namespace

// The reach along e1 (metres) against CVXOPT's optimum: within 0.02 % (the design stops at
// a relative barrier gap of 1e-5 in τ, i.e. 5e-6 in the reach; measured 2e-5 at σ = 0).
TEST(SaturatedLmi, ReachMatchesAnIndependentSdpSolver) {
  struct Case {
    double sigma, eps, reach;
  };
  const Case cases[] = {{0.0, 1e-3, 1.2859681274408471e-3},
                        {0.0, 5.0, 1.125586173971376e-3},
                        {30.0, 1e-3, 2.089341730262232e-3},
                        {150.0, 1e-3, 7.396881144374741e-3}};
  for (const Case& c : cases) {
    const Loop l = linearised_pm(c.sigma);
    const auto d = validated::design_saturated_ellipsoid(l.A, l.b, l.F, l.u, l.d, c.eps);
    ASSERT_TRUE(d.has_value()) << "sigma " << c.sigma;
    EXPECT_NEAR(d->reach, c.reach, 2e-4 * c.reach) << "sigma " << c.sigma << " eps " << c.eps;
  }
}

// The returned P and H satisfy what the design promises (up to floating-point slack): both
// vertices decrease V at rate eps, E = {ζᵀPζ ≤ 1} lies in |Hζ| ≤ u and contains ±reach·e1.
TEST(SaturatedLmi, ResultSatisfiesTheVertexInequalities) {
  for (double sigma : {0.0, 30.0}) {
    const double eps = 1.0;
    const Loop l = linearised_pm(sigma);
    const auto d = validated::design_saturated_ellipsoid(l.A, l.b, l.F, l.u, l.d, eps);
    ASSERT_TRUE(d.has_value());
    const Mat& P = d->P;
    const Mat M1 = l.A + l.b * l.F.transpose(), M2 = l.A + l.b * d->H.transpose();
    const double pn = symmetric_eigenvalues(P).maxCoeff();
    EXPECT_LE(max_eig(M1.transpose() * P + P * M1 + eps * P), 1e-6 * pn * M1.norm());
    EXPECT_LE(max_eig(M2.transpose() * P + P * M2 + eps * P), 1e-6 * pn * M1.norm());
    const double hph = d->H.dot(P.llt().solve(d->H));  // sup over E of (Hζ)²
    EXPECT_LE(hph, l.u * l.u * (1 + 1e-6));
    EXPECT_LE(d->reach * d->reach * P(0, 0), 1.0 + 1e-6);
    EXPECT_GT(d->reach * d->reach * P(0, 0), 0.999);  // the optimum touches e1
  }
}

// No design when the unsaturated loop cannot decay at eps/2 (σ = 30: slowest pole −2.02 1/s),
// and none for a loop that is not stabilised by its feedback at all.
TEST(SaturatedLmi, RefusesLoopsWithoutAStrictlyFeasibleStart) {
  Loop l = linearised_pm(30.0);
  EXPECT_FALSE(validated::design_saturated_ellipsoid(l.A, l.b, l.F, l.u, l.d, 5.0).has_value());
  l.F = Vec::Zero(4);
  EXPECT_FALSE(validated::design_saturated_ellipsoid(l.A, l.b, l.F, l.u, l.d, 1e-3).has_value());
}
