// Continuous-time algebraic Riccati equation with a cross term, and the LQR gain.
//
//   minimise  J = ∫ xᵀQx + 2xᵀNu + uᵀRu dt   subject to  ẋ = Ax + Bu
//   AᵀP + PA − (PB + N) R⁻¹ (BᵀP + Nᵀ) + Q = 0,    K = R⁻¹ (BᵀP + Nᵀ),   u = −Kx.
//
// Method: remove the cross term (Ā = A − BR⁻¹Nᵀ, Q̄ = Q − NR⁻¹Nᵀ), solve the standard CARE
// by the matrix-sign function of the Hamiltonian (Newton iteration with determinantal
// scaling; Byers 1987, Roberts 1980), then polish with Newton–Kleinman steps, each a
// Lyapunov equation solved by Kronecker vectorisation (n ≤ 10 here). The residual reported
// is ‖AᵀP + PA − (PB+N)R⁻¹(BᵀP+Nᵀ) + Q‖_F / (‖AᵀP‖_F + ‖PA‖_F + ‖Q‖_F + ‖(PB+N)R⁻¹(BᵀP+Nᵀ)‖_F).
#pragma once
#include "engine/linalg.h"

namespace roasweep {

struct LqrResult {
  Mat P;               // stabilising solution
  Mat K;               // gain, u = −Kx
  double residual = 0; // relative residual, see above
  Vec closed_loop_real_parts;  // Re λ(A − BK), all < 0 on success
};

// Throws std::runtime_error when no stabilising solution exists (e.g. (A, B) not
// stabilisable) or the iteration does not converge.
LqrResult lqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& N);

// Solves AᵀX + XA + C = 0 (A stable), by Kronecker vectorisation.
Mat lyapunov(const Mat& A, const Mat& C);

}  // namespace roasweep
