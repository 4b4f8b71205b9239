// The lead-compensated loops' proofs (models/em_lead.h, docs/certificates.md): the interval
// enclosures of the plant they share and the proof of one level of a Lyapunov matrix
// (LevelProver). The proofs: the converged set and the certified level in
// models/em_lead_certificate.cpp, the cover design in em_lead_certificate_cover.cpp, the
// extension by validated integration in em_lead_certificate_flow.cpp.
#pragma once
#include <array>
#include <functional>
#include <optional>
#include <span>
#include <utility>

#include "engine/interval.h"
#include "engine/validated.h"
#include "engine/validated_annulus_cover.h"
#include "models/em_lead.h"

namespace roasweep::em::proof {

using validated::IMat;

// The unit vector e_i.
std::array<Interval, 4> unit4(int i);
// ẍ = s0 + sA/(x − pA)² + cB i²/(x − pB)² over intervals of x, i.
Interval ball_accel(const Plant& P, const Interval& x, const Interval& i);
// Its gradient (a1, a3) = (∂ẍ/∂x, ∂ẍ/∂i) over intervals of x, i.
std::pair<Interval, Interval> ball_accel_gradient(const Plant& P, const Interval& x, const Interval& i);
// The loop's Jacobian in δ = (δx, δẋ, δi, ξ) with a1 = ∂ẍ/∂x, a3 = ∂ẍ/∂i given.
IMat lead_jacobian(const Plant& P, const Lead& lead, double sign, const Interval& a1, const Interval& a3);
// M in the certificates' coordinates z = S⁻¹δ (S = diag(sc)): Mz = S⁻¹ M S.
IMat scaled_matrix(const IMat& M, const Vec4& sc);

// Half-widths along x and i, in physical units and rounded up, of the box of an ellipsoid
// {(z − z0)ᵀP(z − z0) ≤ c} of the certificate.
struct BoxHalfWidths {
  double x = 0.0, i = 0.0;
};
BoxHalfWidths box_half_widths(const validated::LyapunovCertificate& cert, double c, const Vec4& sc);
// The ball positions X lie inside the valid range, away from the coils' singular points.
bool positions_admissible(const Plant& P, const Interval& X);
// K_1 of |r_1| ≤ K_1 |z − z0|, the remainder of ẍ/S_1 about the centre z0 of a box X × I
// of half-widths w in (x, i): |r| ≤ ½ (w_x, w_i)ᵀ |H| (w_x, w_i) ≤ ½ ‖H‖_F w_max |z − z0|,
// H the Hessian of the ball acceleration over the box (xx 6sA/(x−pA)⁴ + 6cB i²/(x−pB)⁴,
// xi −4cB i/(x−pB)³, ii 2cB/(x−pB)²), w = (z1, z3) and w_max its largest norm on the
// ellipsoid (only x and i enter the ball acceleration).
double remainder_bound(const Plant& P, const Interval& X, const Interval& I, const BoxHalfWidths& w,
                       const Vec4& sc);

// One side of the line in LeadLoop::extend: direction, room to the valid range's end, the
// proven bound b and the next piece's width w (m), the validated steps used.
struct LineSide {
  int dir;
  double room, b, w;
  long used = 0;
  bool after_failure = false;  // the last piece was refused
  bool open() const { return w >= 1e-6 && b < room; }  // pieces not below 1 µm, the end not reached
};
struct PieceOutcome {
  bool proven;
  long steps;
};
// The extension's schedule: pieces [b, b + w] (or their mirror) handed to `prove` with the
// side's steps left, each side within max_steps (N). A proven piece moves b and grows w
// (balls ×1.5; segments ×2, or ×1 right after a refusal, which costs about as many steps as a
// proof), a refused one halves w. With `segment` a side that stops before its N leaves the
// rest to the other (2N in all). Only the steps count, so the schedule is deterministic.
void extend_line(LineSide (&sides)[2], long max_steps, bool segment,
                 const std::function<PieceOutcome(const Interval& X, long budget)>& prove);

// The certified level's proof for one Lyapunov matrix (docs/models.md §5): V = zᵀPz in the
// converged set's scaled coordinates, eps the inner level ({V ≤ eps} inside the converged
// set). prove(c): E_c inside the valid range, away from the coils, the linear drive voltage
// within its limits, and V̇ < 0 on {eps ≤ V ≤ c}: first by the norm bound
// (validated::annulus_bound), then by the cover of directions
// (validated::prove_annulus_decrease). With the cover the drive may saturate on E_c: its
// dead zone is then part of the remainder (the norm bound is not tried).
class LevelProver {
 public:
  LevelProver(const LeadLoop& loop, const Lead& lead, const Drive& drive, double sign, const Vec4& sc,
              const Mat4& Pm, double eps, bool cover);
  const std::optional<validated::LyapunovCertificate>& cert() const { return cert_; }
  bool limited() const { return std::isfinite(v_margin_); }
  long pieces = 0;  // pieces tested by the covers so far
  int covers = 0;   // covers run

  // The remainder along a ray from the nominal equilibrium, for z = t y: of ẍ/S_1,
  // R_1(t y)/t = t ½ δᵀHδ/S_1 with δ = (S_0 y_0, S_2 y_2) and H the Hessian of the ball
  // acceleration enclosed over the hull of the segments from 0 (x, i in the box of the cone
  // piece); of di/dt/S_2 the drive's dead zone, R_2(t y)/t = −dead_zone(ℓ·y, t)/(L S_2), when
  // the drive can saturate on E_c (0 when it cannot: checked first); ẋ and ξ̇ are linear.
  bool remainder(std::span<const Interval> y, const Interval& t, Interval* r) const;
  // g(a, t) = dz(t a)/t over intervals of a and of t > 0, dz(w) = w − clamp(w, −m_lo, m_hi)
  // the dead zone of the drive (m_lo = v_e − v_min, m_hi = v_max − v_e):
  // max(0, a − m_hi/t) + min(0, a + m_lo/t), each term monotone in a and in t, so its range
  // comes from the ends (rounded outward).
  Interval dead_zone(const Interval& a, const Interval& t) const;
  bool operator()(double c);

 private:
  const LeadLoop& loop_;
  const Plant& P_;
  Drive drive_;
  Vec4 sc_;
  double eps_;
  bool cover_;
  Interval xe_, ie_;
  IMat Mz_;
  std::optional<validated::LyapunovCertificate> cert_;
  std::array<Interval, 4> f0_, ell_;
  double v_margin_ = 0.0;
  Interval m_lo_, m_hi_;  // v_e − v_min, v_max − v_e
  bool saturating_ = false;  // the drive may saturate on the E_c being proven (cover only)
  std::optional<validated::AnnulusBound> ab_;
};

}  // namespace roasweep::em::proof
