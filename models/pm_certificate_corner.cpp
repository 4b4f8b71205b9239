// Pieces of seed 000's ROA' line carried across the saturation corner by a set model affine
// in the start (engine/validated_segment.h; docs/certificates.md, "Crossing the corner"): the
// loop's flow model with the Clarke Jacobian of sat enclosed branch by branch
// (FlCertifier::branch_jacobian), and the piece's start as a segment with a proven remainder.
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"

namespace roasweep::pm {

validated::FlowModel FlCertifier::corner_flow_model(bool sharp) const {
  validated::FlowModel fm = flow_model();
  if (sharp) corner_sharp(fm);
  // On a box f is the branch of sat that ξ's range selects (0: |ξ| ≤ αS, ±1: ±ξ ≥ αS, for
  // every level in [S.lo, S.hi]); where the range holds a corner, every (Clarke) gradient of
  // f's last row is a convex combination of the active branches' gradients, so the interval
  // hull of their Jacobians encloses it.
  fm.jac_box = [this](std::span<const Interval> z, Interval* J) {
    const Box b = {z[0], z[1], z[2], z[3]};
    const Interval x = xi(b);
    const Interval S = sat_limit_;
    const bool on[3] = {x.lo <= -S.lo, x.lo <= S.hi && x.hi >= -S.hi, x.hi >= S.lo};  // −1, 0, +1
    Interval Jb[16];
    bool first = true;
    for (int br = -1; br <= 1; ++br) {
      if (!on[br + 1]) continue;
      if (!branch_jacobian(z, br, first ? J : Jb)) return false;  // (b)–(d) fail on the box
      if (!first)
        for (int i = 12; i < 16; ++i) J[i] = hull(J[i], Jb[i]);  // rows 1–3 are M's in every branch
      first = false;
    }
    return !first;
  };
  return fm;
}

void FlCertifier::corner_sharp(validated::FlowModel& fm) const {
  // The reference: ξ with q = a⁻¹(E) accepted to |a(q) − E| ≤ 1e-12 m/s² besides the relative
  // tolerance (a = g − F_m/m is a difference of terms of size g: near E = 0 its rounding
  // alone exceeds the relative tolerance, which made the reference NaN there). A guess only.
  fm.f_point = point_rhs(1e-12);
  // The branches' Jacobians one by one: they differ in the last row only, so every matrix
  // of the mean-value theorem (row 4 a Clarke gradient) is a convex combination of them.
  fm.jac_branches = [this](std::span<const Interval> z, Interval* J) {
    const Interval x = xi(Box{z[0], z[1], z[2], z[3]});
    const Interval S = sat_limit_;
    const bool on[3] = {x.lo <= -S.lo, x.lo <= S.hi && x.hi >= -S.hi, x.hi >= S.lo};  // −1, 0, +1
    int k = 0;
    for (int br = -1; br <= 1; ++br)
      if (on[br + 1] && !branch_jacobian(z, br, J + 16 * k++)) return 0;
    return k;
  };
}

validated::FlowResult FlCertifier::prove_piece_corner(const Proof& proof, const Interval& X,
                                                      const validated::SegmentOptions& so) const {
  // The piece x0 = m + u ρ (|u| ≤ 1, ρ ≥ X's radius): ζ0(x0) = z̃0 + u s0 + E0 with
  // ζ0 = (x0, 0, x0 − a(x0)/a′(0), 0), z̃0 = ζ0(m), s0 = ρ ζ0′(m) in doubles and, by Taylor,
  // E0 = (0, 0, [m − a(m)/a′(0) − z̃0₃] + u [ρ − a′(m)ρ/a′(0) − s0₃] − ½ u² ρ² a″(X)/a′(0), 0).
  const double m = X.mid();
  const double rho = std::max((Interval(X.hi) - Interval(m)).hi, (Interval(m) - Interval(X.lo)).hi);
  const Interval R(rho), Xr = Interval(m) + Interval(-1.0, 1.0) * R;
  Interval am[2], ax[3];
  a_derivs(Interval(m), am, 1);
  a_derivs(Xr, ax, 2);
  double pa[4];
  plant_.a_derivs(m, pa);
  const Vec4 z0 = initial_zeta(m);
  Vec s0(4);
  s0 << rho, 0.0, rho * (1.0 - pa[1] / plant_.a1), 0.0;
  const Interval e3 = (Interval(m) - am[0] / a1_ - Interval(z0(2))) +
                      Interval(-1.0, 1.0) * (R - am[1] * R / a1_ - Interval(s0(2))) -
                      Interval(0.0, 0.5) * sqr(R) * ax[2] / a1_;
  const std::array<Interval, 4> e0 = {Interval(0.0), Interval(0.0), e3, Interval(0.0)};
  const validated::FlowOptions& fo = so.flow;
  const double eps0 = validated::p_norm_upper(fo.norm ? fo.norm->P : proof.cert.P, e0);
  return validated::prove_segment_enters(corner_flow_model(so.branches), proof.cert, proof.level, Vec(z0), s0, eps0,
                                         so);
}

std::optional<CertifiedInterval> PmClosedLoop::certified_interval_corner(long max_steps) const {
  if (!(max_steps > 0)) return certified_interval_saturated(max_steps);
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (corner_steps_ == max_steps) return corner_;
  corner_steps_ = max_steps;
  corner_.reset();
  if (printed_sign_) return corner_;
  const double stroke = plant_.p.stroke_m > 0 ? plant_.p.stroke_m : std::numeric_limits<double>::infinity();
  FlCertifier fc(plant_, K_, stroke);
  fc.set_saturated(true);
  try {
    FlCertifier::ExtendOptions opt;
    opt.max_steps = max_steps;
    opt.corner = true;
    corner_ = fc.certify_extended(opt);
  } catch (const std::exception&) {
    corner_ = fc.certify();
  }
  return corner_;
}

}  // namespace roasweep::pm
