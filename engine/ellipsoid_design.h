// Design of invariant ellipsoids for the certificates (floating point only: the result is a
// candidate that engine/validated.h proves or refuses in interval arithmetic).
#pragma once
#include <span>

#include "engine/linalg.h"

namespace roasweep::validated {

// Design of P (floating point; the result is verified by prove_lyapunov): among P with
// MᵀP + PM ⪯ −margin·s0·I (s0 the scale of the start point, so the matrix stays strictly
// Lyapunov) and dᵀPd ≤ 1, the one that minimises max_k (ℓ_k P⁻¹ ℓ_kᵀ)/b_k², i.e. the
// invariant ellipsoid through d whose extent along each ℓ_k, relative to its limit b_k, is
// smallest. A convex problem (the matrix-fractional function is convex in P), solved by a
// log-barrier Newton method on the 10 (n(n+1)/2) entries of P and the epigraph variable.
// Returns P with dᵀPd ≈ 1, or the scaled solution of MᵀP + PM = −I when M is not Hurwitz-
// solvable by the barrier method (never throws for a Hurwitz M).
struct OutputLimit {
  Vec ell;       // linear functional (row as a column vector)
  double limit;  // b_k > 0
};
Mat design_invariant_ellipsoid(const Mat& M, const Vec& d, std::span<const OutputLimit> outputs,
                               double margin = 1e-3);

}  // namespace roasweep::validated
