// Invariant ellipsoids of a linear system with one saturated input (floating point only:
// the result is a candidate that a model's interval proof confirms or refuses;
// docs/certificates.md, "Invariant ellipsoid of the saturated loop").
//
// The loop ζ̇ = Aζ + b sat_u(Fζ), |sat_u| ≤ u, with A + bF Hurwitz. The sector argument of
// Hu & Lin (single input): for any row H with |Hζ| ≤ u, sat_u(Fζ) lies between Fζ and Hζ, so
// sat_u(Fζ) = Fζ + θ(Hζ − Fζ) with θ ∈ [0, 1], and the derivative of V = ζᵀPζ is affine in θ.
// If (A + bF)ᵀP + P(A + bF) ≺ 0 and (A + bH)ᵀP + P(A + bH) ≺ 0 (the two vertices) and
// E = {ζᵀPζ ≤ 1} lies inside {|Hζ| ≤ u}, then E is invariant and every run from it converges.
// In Q = P⁻¹, Y = HQ these are linear matrix inequalities:
//   Q(A + bF)ᵀ + (A + bF)Q + εQ ⪯ 0,   QAᵀ + AQ + bY + Yᵀbᵀ + εQ ⪯ 0,
//   [u², Y; Yᵀ, Q] ⪰ 0,   Q ⪰ τ ddᵀ,
// and the largest τ gives the ellipsoid that reaches farthest along d (±sqrt(τ) d ∈ E).
// Solved by a primal log-barrier (path-following Newton) method on the entries of Q, Y and
// τ in scaled coordinates; deterministic, no external solver.
#pragma once
#include <optional>
#include <span>

#include "engine/ellipsoid_design.h"
#include "engine/linalg.h"

namespace roasweep::validated {

struct SaturatedDesign {
  Mat P;              // E = {ζᵀPζ ≤ 1}
  Vec H;              // the auxiliary row: E ⊂ {|Hζ| ≤ u}
  double reach = 0;   // sqrt(τ): ±reach·d lies in E
  int newton = 0;     // Newton steps taken (all barrier weights)
};

// A saturated vertex ζ̇ = (A + b gᵀ + γ b Hᵀ)ζ: with g = 0, γ = 1 the vertex above; a
// family of them (g_j, γ_j) makes the design robust to a perturbation of the loop that is
// affine in a few bounded parameters (the vertices of their box).
struct SectorVertex {
  Vec g;              // the input's extra row: b gᵀ (empty: zero)
  double gain = 1.0;  // γ > 0
};

// `A`, `b`: the open-loop system and the input direction; `F`: the feedback row (the
// saturation's argument); `u` > 0 the saturation limit; `d` the directions to reach along
// (columns: Q ⪰ τ d_j d_jᵀ for each, so ±sqrt(τ) d_j ∈ E); `eps` ≥ 0 the decay margin (1/s:
// V̇ ≤ −eps V at every vertex); `vertices` the saturated vertices (empty: the single
// nominal one). nullopt when A + bF + eps/2 is not Hurwitz (no strictly feasible start),
// the nominal start violates a perturbed vertex, or the barrier method breaks down.
// `rel_gap`: the barrier method stops when its gap bound is below rel_gap·τ; a large gap
// (0.1–0.5) returns a point of the central path with slack in every inequality, a candidate
// that survives perturbations the linear model omits. `limits`: linear outputs to keep within bounds on E (ℓ_kQℓ_kᵀ ≤ b_k², e.g. a coordinate whose
// inverse map exists only on a range).
std::optional<SaturatedDesign> design_saturated_ellipsoid(const Mat& A, const Vec& b, const Vec& F,
                                                          double u, const Mat& d, double eps,
                                                          std::span<const SectorVertex> vertices = {},
                                                          std::span<const OutputLimit> limits = {},
                                                          double rel_gap = 1e-5);

}  // namespace roasweep::validated
