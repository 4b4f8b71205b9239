#include "engine/care.h"

#include <cmath>
#include <stdexcept>

namespace roasweep {

Mat lyapunov(const Mat& A, const Mat& C) {
  const Eigen::Index n = A.rows();
  // vec(AᵀX + XA) = (I ⊗ Aᵀ + Aᵀ ⊗ I) vec(X)
  Mat M = Mat::Zero(n * n, n * n);
  const Mat I = Mat::Identity(n, n);
  const Mat At = A.transpose();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      M.block(i * n, j * n, n, n) += I(i, j) * At;
      M.block(i * n, j * n, n, n) += At(i, j) * I;
    }
  const Vec c = Eigen::Map<const Vec>(C.data(), n * n);
  const Vec x = M.fullPivLu().solve(-c);
  Mat X = Eigen::Map<const Mat>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

namespace {

double care_residual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& N,
                     const Mat& P) {
  const Mat S = P * B + N;
  const Mat G = S * R.ldlt().solve(S.transpose());
  const Mat res = A.transpose() * P + P * A - G + Q;
  const double scale = (A.transpose() * P).norm() + (P * A).norm() + Q.norm() + G.norm();
  return res.norm() / scale;
}

}  // namespace

LqrResult lqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& N) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || N.rows() != n || R.rows() != B.cols())
    throw std::invalid_argument("lqr: inconsistent matrix dimensions");
  const auto Rl = R.ldlt();
  if (Rl.info() != Eigen::Success || !(Rl.vectorD().array() > 0).all())
    throw std::runtime_error("lqr: R is not positive definite");

  const Mat Abar = A - B * Rl.solve(N.transpose());
  const Mat Qbar = Q - N * Rl.solve(N.transpose());
  const Mat G = B * Rl.solve(B.transpose());

  // Hamiltonian H = [Ā −G; −Q̄ −Āᵀ]; sign(H) via scaled Newton iteration.
  Mat Z(2 * n, 2 * n);
  Z << Abar, -G, -Qbar, -Abar.transpose();
  for (int it = 0; it < 100; ++it) {
    const auto lu = Z.partialPivLu();
    const Mat Zi = lu.inverse();
    const double det = std::abs(lu.determinant());
    double c = std::pow(det, 1.0 / static_cast<double>(2 * n));
    if (!std::isfinite(c) || c <= 0) c = 1.0;
    const Mat Zn = 0.5 * (Z / c + c * Zi);
    const double change = (Zn - Z).norm() / Zn.norm();
    Z = Zn;
    if (change < 1e-13) break;
  }
  // P solves [W12; W22 + I] P = −[W11 + I; W21]   (W = sign(H))
  const Mat Inn = Mat::Identity(n, n);
  Mat Lhs(2 * n, n), Rhs(2 * n, n);
  Lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + Inn;
  Rhs << Z.topLeftCorner(n, n) + Inn, Z.bottomLeftCorner(n, n);
  Mat P = Lhs.colPivHouseholderQr().solve(-Rhs);
  P = 0.5 * (P + P.transpose());

  // Newton–Kleinman polishing on the cross-term-free problem.
  for (int it = 0; it < 8; ++it) {
    const Mat Kb = Rl.solve(B.transpose() * P);
    const Mat Acl = Abar - B * Kb;
    if ((eigenvalues(Acl).real().array() >= 0).any()) break;
    const Mat Pn = lyapunov(Acl, Qbar + Kb.transpose() * R * Kb);
    const double change = (Pn - P).norm() / std::max(1e-300, Pn.norm());
    P = Pn;
    if (change < 1e-15) break;
  }

  LqrResult out;
  out.P = P;
  out.K = Rl.solve(B.transpose() * P + N.transpose());
  out.residual = care_residual(A, B, Q, R, N, P);
  out.closed_loop_real_parts = eigenvalues(Mat(A - B * out.K)).real();
  if (!P.allFinite() || (out.closed_loop_real_parts.array() >= 0).any())
    throw std::runtime_error("lqr: no stabilising solution found (is (A,B) stabilisable?)");
  if (!(out.residual < 1e-8))
    throw std::runtime_error("lqr: Riccati residual too large (" +
                             std::to_string(out.residual) + ")");
  return out;
}

}  // namespace roasweep
