// V̇ < 0 on an annulus {eps ≤ V ≤ c} of a quadratic Lyapunov function V = zᵀPz, proven by a
// cover of directions in outward-rounded interval arithmetic (docs/certificates.md).
//
// The system ż = f(z) = f(0) + Mz + R(z) (z in the coordinates of P, nominal equilibrium
// z = 0, f(0) ≈ 0 up to rounding of the equilibrium values, M an interval enclosure of the
// Jacobian at z = 0, R the remainder). With the whitening z = Tη of the certificate
// (TᵀPT ≈ I), every z ≠ 0 is t·T u for a u on a face of the cube [−1, 1]ⁿ and t > 0. On the
// cone over a box U of a face, for t ∈ [t_lo, t_hi] (t_hi = √(c / min_U uᵀTᵀPTu) so that
// the cone's part of E_c = {V ≤ c} has t ≤ t_hi; t_lo = √(eps / max_U uᵀTᵀPTu) likewise for
// V ≥ eps), with y = Tu:
//   V̇(t y)/t² = 2 yᵀP f(0)/t + yᵀ(MᵀP + PM) y + 2 Σ_k (P y)_k R_k(t y)/t.
// The quadratic term is bounded above by its centred form at U's centre u_c,
//   q(u_c) + 2 Σ_i |(Q̃ u_c)_i| r_i,   Q̃ = Tᵀ(MᵀP + PM)T,
// the second-order term dᵀQ̃d ≤ 0 dropped (MᵀP + PM ≺ 0 for every M of the enclosure is part
// of the certificate); linear forms in u take their exact ranges over U; the model encloses
// R_k(t y)/t over the cone piece (e.g. t·½ yᵀH y with a Hessian bound H on the segment from 0).
// A piece whose bound is not negative is bisected along its widest side (depth first);
// the proof fails when a piece reaches the depth limit or the budget of pieces is spent.
// Deterministic: no randomness, no threads, fixed traversal order.
#pragma once
#include <functional>
#include <span>

#include "engine/interval.h"
#include "engine/validated.h"

namespace roasweep::validated {

// r[k] ⊇ { R_k(t y)/t : t ∈ t_range, y ∈ y_box } for each component k (the model's
// remainder divided by t); false when it cannot be enclosed there (e.g. the segment from
// the equilibrium reaches a singular point), which fails that piece.
using RayRemainder =
    std::function<bool(std::span<const Interval> y_box, const Interval& t_range, Interval* r)>;
// A floating-point V̇(z) of the model, for refutation only (never part of a proof).
using PointDerivative = std::function<double(const double* z)>;

struct AnnulusCoverOptions {
  long max_pieces = 60000;  // pieces tested in one proof
  int max_depth = 30;       // bisections along one branch
};
struct AnnulusCoverResult {
  bool proven = false;
  long tested = 0;        // pieces tested
  long vacuous = 0;       // pieces whose cone misses the annulus
  int depth = 0;          // deepest bisection used
  bool refuted = false;   // V̇ ≥ 0 found at a point of E_c (floating point): stopped early
};

// Proof that V̇ < 0 on {eps ≤ zᵀPz ≤ c} for the certificate's P (MᵀP + PM ≺ 0 proven by
// prove_lyapunov for the same enclosure M). `f0` encloses f(0). `vdot`, if given, is asked
// at the boundary point of E_c on the ray through a failing piece's centre: V̇ ≥ 0 there
// ends the proof early, unproven.
AnnulusCoverResult prove_annulus_decrease(const LyapunovCertificate& cert, const IMat& M,
                                          std::span<const Interval> f0, double eps, double c,
                                          const RayRemainder& remainder,
                                          const AnnulusCoverOptions& opt = {},
                                          const PointDerivative& vdot = {});

// One level of a model's cover proof: prove_annulus_decrease for {eps ≤ V ≤ c}, with the
// floating-point V̇(z) = 2 zᵀP S⁻¹ f(s) for its refutations built from the model's
// right-hand side `rhs(s, f)` (f = ds/dt, N components) at the state s = `state(z)` (the
// state map from the certificate's coordinates z = S⁻¹(s − s_e), S = diag(sc)).
template <int N, class StateMap, class Rhs>
AnnulusCoverResult prove_model_annulus(const LyapunovCertificate& cert, const IMat& M,
                                       std::span<const Interval> f0, double eps, double c,
                                       const RayRemainder& remainder,
                                       const Eigen::Matrix<double, N, 1>& sc, const StateMap& state,
                                       const Rhs& rhs) {
  using VecN = Eigen::Matrix<double, N, 1>;
  const PointDerivative vdot = [&](const double* z) {
    double s[N], f[N];
    state(z, s);
    rhs(s, f);
    const VecN zz = Eigen::Map<const VecN>(z), fz = Eigen::Map<const VecN>(f).cwiseQuotient(sc);
    return 2.0 * zz.dot(cert.P * fz);
  };
  return prove_annulus_decrease(cert, M, f0, eps, c, remainder, {}, vdot);
}

}  // namespace roasweep::validated
