// Validated integration: a proof that every solution of ż = f(z) starting in a small ball
// around z0 enters a proven invariant ellipsoid E_c = {zᵀPz ≤ c} (docs/certificates.md).
//
// Method (a posteriori, a Lipschitz / logarithmic-norm enclosure of the flow):
// a floating-point reference z̃(t) is computed by classical RK4 with step h; on each step it
// is the quadratic z̃(τ) = z_k + τ f_k + ½τ² g_k whose end is the next RK4 node (f_k = f(z_k),
// g_k from the two nodes; the coefficients are doubles, the small jump between the quadratic's
// exact end and the next node is bounded and added to the error). With e(t) = |z(t) − z̃(t)|_P
// (|u|_P = sqrt(uᵀPu), the ellipsoid's own norm) and the defect δ = z̃′ − f(z̃),
//   D⁺e ≤ μ e + |δ|_P,   μ ≥ max over the tube of the P-logarithmic norm of ∂f
// (proven as 2μP − (JᵀP + PJ) ≻ 0 for the interval Jacobian J of the tube; for a Lipschitz,
// piecewise-smooth f such as a saturation the interval Jacobian must enclose the Clarke
// Jacobian, e.g. sat′ ∈ [0, 1] at a corner: then f(a) − f(b) ∈ J (a − b) on the tube). The
// defect is bounded by the mean-value form f(z̃(τ)) ∈ F(z_k) + J(H)(z̃(τ) − z_k) over the
// step's hull H, so it is O(h²). The tube (the hull widened by the a-priori error bound Ē in
// the P-norm) is checked by the model's `admissible` test (no stop event, the coordinates
// valid), and the step is accepted when the error bound over the step stays below Ē
// (exp(μh) ≤ 1 + μh + (μh)² for 0 ≤ μh ≤ 1, ≤ 1 + μh + ½(μh)² for −1 ≤ μh ≤ 0). The proof
// ends when |z_k|_P + e_k ≤ sqrt(c) (interval arithmetic): the solution is then in E_c.
//
// Every bound is computed in outward-rounded interval arithmetic (engine/interval.h); the
// reference trajectory is only a guess the bounds confirm. Deterministic.
#pragma once
#include <functional>
#include <optional>
#include <span>

#include "engine/interval.h"
#include "engine/linalg.h"
#include "engine/validated.h"

namespace roasweep::validated {

struct FlowModel {
  int n = 0;
  // f at a point, floating point (the reference trajectory only).
  std::function<void(const double* z, double* f)> f_point;
  // Enclosure of f over a box; false when the box is not admissible.
  std::function<bool(std::span<const Interval> box, Interval* f)> f_box;
  // Enclosure of the (Clarke) Jacobian over a box, row-major n×n; false when not admissible.
  std::function<bool(std::span<const Interval> box, Interval* J)> jac_box;
  // Optional, for a piecewise-smooth f: k ≤ kMaxBranches interval matrices (row-major, one
  // after the other in J) whose convex hull holds every matrix of the mean-value theorem of
  // f on the box (row i a Clarke gradient of f_i somewhere on the box; e.g. branches that
  // differ in one row only); returns k, 0 when not admissible. The log-norm is convex, so
  // its bound over the hull is the largest of the matrices' bounds, and an expression affine
  // in the matrix is bounded by the largest of its bounds at each (used by
  // engine/validated_segment.h when SegmentOptions::branches is on).
  static constexpr int kMaxBranches = 3;
  std::function<int(std::span<const Interval> box, Interval* J)> jac_branches;
  // True when the box is proven free of stop events and inside the coordinates' domain
  // (empty: jac_box makes this check and returns false for such a box).
  std::function<bool(std::span<const Interval> box)> admissible;
};

struct FlowOptions {
  double h = 1e-3;          // RK4 step (s)
  double t_max = 20.0;      // give up after this time (s)
  long max_steps = 200000;  // and after this many steps
  int check_every = 1;      // test entry into E_c every this many steps
  // The norm |u|_W of the error bound (W = norm->P, its extents from norm->T, norm->g); none:
  // the target's P. Converted at each entry test by a proven κ with κ² W − P ⪰ 0.
  const LyapunovCertificate* norm = nullptr;
};

// A whitening certificate for any symmetric positive definite W (T ≈ chol(W)⁻ᵀ, g a proven
// lower bound of λ_min(TᵀWT)); nullopt when W is not proven positive definite.
std::optional<LyapunovCertificate> norm_certificate(const Mat& W);

struct FlowResult {
  bool proven = false;
  double t_enter = 0.0;  // time at which the solutions are proven inside E_c
  long steps = 0;
  double e_end = 0.0;    // error bound at the end (P-norm)
  double e_max = 0.0;    // largest error bound along the way
  const char* failed = "";  // why not proven
  long splits = 0;       // halvings of a segment in flight (validated_segment.h)
};

// Every solution from {z : |z − z0|_P ≤ r0} reaches E_c = {zᵀPz ≤ c}; `cert` is a proven
// Lyapunov certificate of P (for the extents of the P-ball along the axes).
FlowResult prove_flow_enters(const FlowModel& model, const LyapunovCertificate& cert, double c,
                             const Vec& z0, double r0, const FlowOptions& opt = {});

// Rigorous upper bound of |u|_P over a box of u (interval quadratic form).
double p_norm_upper(const Mat& P, std::span<const Interval> u);

}  // namespace roasweep::validated
