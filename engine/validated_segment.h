// Validated integration of a segment of starts: a proof that every solution of ż = f(z)
// starting in {z̃0 + u s0 + E : u ∈ [−1, 1], |E|_N ≤ ε0} enters a proven invariant
// ellipsoid E_c = {zᵀPz ≤ c} (docs/certificates.md, "Crossing the corner").
//
// Method: the set is carried as z(t; u) = z̃(t) + u s(t) + E(t; u), |E|_N ≤ ε(t), with the
// reference z̃ and the sensitivity s floating-point guesses (RK4 on ż̃ = f(z̃),
// ṡ = (f(z̃ + s) − f(z̃ − s))/2; each step's pair is the quadratic arc through its nodes, as in
// engine/validated_flow.h). Then
//   Ė = [f(z̃ + us + E) − f(z̃ + us)] + [f(z̃) − z̃′] + [f(z̃ + us) − f(z̃) − u s′],
// the first term A E with A in the (Clarke) interval Jacobian over the tube (the segment's
// hull widened by the a-priori bound), the second the reference's defect, and the third,
// by the mean-value theorem over the segment (for a Lipschitz, piecewise-smooth f such as a
// saturation: the scalar mean-value theorem of Clarke per row, whose generalised gradient
// lies in the interval Jacobian of the segment's hull), u (A_s s − s′) with A_s in the
// interval Jacobian over the segment's hull: the sensitivity's defect, the curvature of the
// flow across the segment and, where the segment's hull holds a kink of f, the kink as a
// bounded forcing. So D⁺ε ≤ μ ε + |δ_z|_N + |δ_s|_N with μ the proven N-logarithmic norm
// bound over the tube, and the step is confirmed as in prove_flow_enters. The proof ends when
// max(|z̃ + s|_P, |z̃ − s|_P) + κ ε ≤ √c (the P-norm is convex in u, so its maximum over the
// segment is at an end). Every bound in outward-rounded interval arithmetic; deterministic.
#pragma once
#include <functional>

#include "engine/validated_flow.h"

namespace roasweep::validated {

struct SegmentOptions {
  FlowOptions flow;
  // Called at the start and after every accepted step with the time, the reference node, the
  // sensitivity and the proven bound of |E|_N (for tests).
  std::function<void(double t, const Vec& z, const Vec& s, double eps)> observe;
  // Called at the start and whenever another part of a halved segment is carried (before
  // its first observe) with the part's range of u (for tests).
  std::function<void(double u_lo, double u_hi)> observe_part;
  // With a model's jac_branches: the log-norm and the defects bounded branch by branch (the
  // largest bound of the branches' matrices, by convexity), each kept only where it is
  // below the bound from the interval hull (jac_box), which is computed as well.
  bool branches = false;
  // Up to this many halvings of the segment in flight (0: none): where a step fails at the
  // smallest step, or would add more than split_growth |s|_N to the error bound, the set
  // {z̃ + u s + E} is carried on as its two halves (u ≤ 0, u ≥ 0), each a segment of half the
  // sensitivity with the rounding of the new centres in its bound; proven when every part
  // has entered (depth first; the steps of all parts count against flow.max_steps).
  int max_split = 0;
  double split_growth = 0.01;
  // A step not tied to the fastest rate (stiff loops; ref_h = 0: off). The floating-point
  // reference and sensitivity (guesses) take RK4 substeps of at most ref_h inside each
  // validated step of up to flow.h (RK4 alone is unstable beyond 2.8/rate); the quadratic
  // arcs still pass through the step's nodes, the reference's defect is bounded with the
  // Jacobian over the reference arc's own hull (the segment's hull only for the sensitivity's
  // defect), a step whose bound grows by more than stiff_growth (√c/κ) h / growth_time is
  // retried at half the step down to h_min (a choice of step, no bound), the halving rule
  // above takes the growth per ref_h of time, and μh is not limited (exp_upper holds for
  // any μh; the growth e^{μh} still counts).
  double ref_h = 0.0;
  double h_min = 0.0;  // smallest validated step with ref_h (0: flow.h / 4)
  double stiff_growth = 0.1;
  double growth_time = 1.0;  // s
};

// Every solution from {z0 + u s0 + E : |u| ≤ 1, |E|_N ≤ eps0} reaches E_c = {zᵀPz ≤ c}, with
// N = opt.flow.norm's matrix (none: P); `cert` a proven Lyapunov certificate of P.
FlowResult prove_segment_enters(const FlowModel& model, const LyapunovCertificate& cert, double c,
                                const Vec& z0, const Vec& s0, double eps0, const SegmentOptions& opt = {});

}  // namespace roasweep::validated
