// The plain-LQR loop's certified intervals extended outward by validated integration of the
// nonlinear loop (engine/validated_segment.h, docs/certificates.md "ce152 `lqr`: the extension
// by segments"): the loop over boxes of the certificate's coordinates z = S⁻¹δ, and the
// extension of each side, piece by piece of the line, until the flow provably enters E_c.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <sstream>

#include "engine/validated.h"
#include "engine/validated_segment.h"
#include "models/ce152.h"
#include "models/ce152_lqr_bounds.h"
#include "models/ce152_segment_line.h"

namespace roasweep::ce152 {

namespace {

using lqr_bounds::Consts;
using lqr_bounds::XBounds;

// The loop over boxes of z (the physical state (x_e, 0, i_e) + S z): (26a)–(26c) with
// di/dt = q(x) (k_a u − R_L i) − e(x) v i, q = 1/L, e = 2mc/L, and u = sat(u_e − K δ) with its
// Clarke derivative factor sat′ ∈ [0, 1].
class LqrBoxModel {
 public:
  LqrBoxModel(const Plant& pl, const RowVec3& K, const Vec3& sc)
      : p_(pl.p), k_(lqr_bounds::consts_of(pl, K)), isc_{Interval(sc(0)), Interval(sc(1)), Interval(sc(2))} {}

  // Inside the device range (no stop event) and the seed's model (i > 0).
  bool admissible(std::span<const Interval> z) const {
    Interval s[3];
    phys(z, s);
    return s[0].lo > p_.x_min_m && s[0].hi < 0.0 && s[2].lo > 0.0;
  }
  // f over the box, in z.
  bool f(std::span<const Interval> z, Interval* f) const {
    Interval s[3], u, ds;
    phys(z, s);
    control(s, u, ds);
    const XBounds b = lqr_bounds::x_bounds(p_, k_, s[0]);
    const Interval& v = s[1];
    const Interval vav(next_down(v.lo * std::abs(v.lo)), next_up(v.hi * std::abs(v.hi)));  // v|v|, increasing
    f[0] = v / isc_[0];
    f[1] = (b.c[0] * sqr(s[2]) - k_.g - k_.kappa * vav) / isc_[1];
    f[2] = (b.q * (k_.ka * u - k_.RL * s[2]) - b.e * v * s[2]) / isc_[2];
    return true;
  }
  // Its Jacobian over the box, in z (row-major 3 × 3), sat′ over the box.
  bool jacobian(std::span<const Interval> z, Interval* J) const {
    Interval s[3], u, ds;
    phys(z, s);
    control(s, u, ds);
    fill_jacobian(s, u, ds, J);
    return true;
  }
  // The Jacobians of the branches sat′ = 0 and 1 where the box holds a corner of the drive
  // (every Clarke Jacobian over the box, sat′ ∈ [0, 1] in the current's row, is a convex
  // combination of the two with the same other entries), else the one Jacobian.
  int jacobian_branches(std::span<const Interval> z, Interval* J) const {
    Interval s[3], u, ds;
    phys(z, s);
    control(s, u, ds);
    if (ds.lo == ds.hi) {
      fill_jacobian(s, u, ds, J);
      return 1;
    }
    fill_jacobian(s, u, Interval(0.0), J);
    fill_jacobian(s, u, Interval(1.0), J + 9);
    return 2;
  }

 private:
  // Rows ẋ: (0, 1, 0); v̇: (c′ i², −2κ|v|, 2c i); di/dt: (q′ (k_a u − R_L i) − e′ v i −
  // q k_a sat′ K1, −q k_a sat′ K2 − e i, −q (k_a sat′ K3 + R_L) − e v), scaled to z.
  void fill_jacobian(const Interval* s, const Interval& u, const Interval& ds, Interval* J) const {
    const XBounds b = lqr_bounds::x_bounds(p_, k_, s[0]);
    const Interval &v = s[1], &i = s[2];
    const Interval qk = b.q * k_.ka * ds;
    Interval Jp[9];
    Jp[0] = Interval(0.0);
    Jp[1] = Interval(1.0);
    Jp[2] = Interval(0.0);
    Jp[3] = b.c[1] * sqr(i);
    Jp[4] = -(Interval(2.0) * k_.kappa * abs(v));
    Jp[5] = Interval(2.0) * b.c[0] * i;
    Jp[6] = b.dq * (k_.ka * u - k_.RL * i) - b.de * v * i - qk * k_.K[0];
    Jp[7] = -(qk * k_.K[1]) - b.e * i;
    Jp[8] = -(qk * k_.K[2]) - b.q * k_.RL - b.e * v;
    for (int r = 0; r < 3; ++r)
      for (int j = 0; j < 3; ++j) J[r * 3 + j] = Jp[r * 3 + j] * isc_[j] / isc_[r];
  }
  void phys(std::span<const Interval> z, Interval* s) const {
    s[0] = k_.xe + z[0] * isc_[0];
    s[1] = z[1] * isc_[1];
    s[2] = k_.ie + z[2] * isc_[2];
  }
  // The saturated drive and its Clarke derivative factor.
  void control(const Interval* s, Interval& u, Interval& dsat) const {
    const Interval un = k_.ue - (k_.K[0] * (s[0] - k_.xe) + k_.K[1] * s[1] + k_.K[2] * (s[2] - k_.ie));
    const double lo = p_.u_min_v, hi = p_.u_max_v;
    u = Interval(std::clamp(un.lo, lo, hi), std::clamp(un.hi, lo, hi));
    if (un.lo > lo && un.hi < hi) dsat = Interval(1.0);
    else if (un.hi < lo || un.lo > hi) dsat = Interval(0.0);
    else dsat = Interval(0.0, 1.0);
  }

  Params p_;
  Consts k_;
  Interval isc_[3];
};

}  // namespace

validated::FlowModel LqrLoop::flow_model() const {
  const Vec3 sc = scale_;
  validated::FlowModel fm;
  fm.n = 3;
  fm.f_point = [this, sc](const double* z, double* f) {
    const double s[3] = {plant_.p.set_point_m + z[0] * sc(0), z[1] * sc(1), plant_.i_e + z[2] * sc(2)};
    double ds[3];
    rhs(s, ds);
    for (int i = 0; i < 3; ++i) f[i] = ds[i] / sc(i);
  };
  const auto box = std::make_shared<const LqrBoxModel>(plant_, K_, sc);
  fm.admissible = [box](std::span<const Interval> z) { return box->admissible(z); };
  fm.f_box = [box](std::span<const Interval> z, Interval* f) { return box->f(z, f); };
  fm.jac_box = [box](std::span<const Interval> z, Interval* J) { return box->jacobian(z, J); };
  if (std::isfinite(plant_.p.u_min_v) || std::isfinite(plant_.p.u_max_v))
    fm.jac_branches = [box](std::span<const Interval> z, Interval* J) { return box->jacobian_branches(z, J); };
  return fm;
}

std::optional<validated::LyapunovCertificate> LqrLoop::flow_certificate() const {
  if (!(level_ > 0)) return std::nullopt;
  validated::IMat Mz(3, 3);
  const Mat3 A = closed_loop_matrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Mz(i, j) = Interval(A(i, j) * scale_(j) / scale_(i));
  return validated::prove_lyapunov(Mz, P_);  // only T, g are used (extents)
}

validated::FlowResult LqrLoop::prove_piece(const validated::FlowModel& fm, const validated::LyapunovCertificate& cert,
                                           double c, const Interval& X, const validated::FlowOptions& fo,
                                           int max_split) const {
  // The line's starts (x_e + x, 0, i_e), x ∈ X, are z(x) = (x/S_0, 0, 0) (exact reals):
  // x = xm + u ρ, |u| ≤ 1, ρ ≥ X's radius, so z(x) = z0 + u s0 + E0 with
  // E0_0 = [xm/S_0 − z0_0] + u [ρ/S_0 − s0_0] (the roundings, in intervals).
  const Interval is0(scale_(0));
  const double xm = X.mid();
  const double rho = std::max((Interval(X.hi) - Interval(xm)).hi, (Interval(xm) - Interval(X.lo)).hi);
  Vec z0 = Vec::Zero(3), s0 = Vec::Zero(3);
  z0(0) = xm / scale_(0);
  s0(0) = rho / scale_(0);
  const Interval zc = Interval(xm) / is0 - Interval(z0(0));
  const std::array<Interval, 3> e0 = {zc + Interval(-1.0, 1.0) * (Interval(rho) / is0 - Interval(s0(0))),
                                      Interval(0.0), Interval(0.0)};
  const double eps0 = validated::p_norm_upper(fo.norm ? fo.norm->P : cert.P, e0);
  validated::SegmentOptions so;
  so.flow = fo;
  so.branches = static_cast<bool>(fm.jac_branches);
  so.max_split = max_split;
  return validated::prove_segment_enters(fm, cert, c, z0, s0, eps0, so);
}

std::optional<CertifiedInterval> LqrLoop::extend(const CertifiedInterval& base, long max_steps) const {
  std::optional<CertifiedInterval> ext = base;
  if (!(ext->level_low > 0) || max_steps <= 0) return ext;
  const Params& p = plant_.p;
  const auto cert = flow_certificate();
  if (!cert) return ext;
  const double c = ext->level_low;
  const validated::FlowModel fm = flow_model();
  const std::string method =
      std::string("the nonlinear loop (ODE (26), ") + (fm.jac_branches ? "amplifier saturation included, " : "") +
      "each piece of the line carried as a segment z~ + u s + E, RK4 reference and secant sensitivity, defect and "
      "P-log-norm bounds in outward-rounded interval arithmetic, inside the device range with i > 0 on the tube)";
  extend_certified(*ext, p.set_point_m, p.x_min_m, max_steps, kSegmentStep / std::max(stiffness_, 1.0), method,
                   [&](const Interval& X, const validated::FlowOptions& f) { return prove_piece(fm, *cert, c, X, f); });
  return ext;
}

std::optional<CertifiedInterval> LqrLoop::certified_interval_corner(long max_steps) const {
  const auto base = certified_interval();
  if (!base || max_steps <= 0) return base;
  const std::lock_guard<std::mutex> lock(seg_mutex_);
  if (seg_steps_ == max_steps) return seg_;
  seg_steps_ = max_steps;
  seg_ = extend(*base, max_steps);
  return seg_;
}

std::optional<CertifiedInterval> LqrLoop::certified_interval_cover_corner(long max_steps) const {
  const auto base = certified_interval_cover(0);
  if (!base || max_steps <= 0) return base;
  const std::lock_guard<std::mutex> lock(seg_mutex_);
  if (cover_seg_steps_ == max_steps) return cover_seg_;
  cover_seg_steps_ = max_steps;
  cover_seg_ = extend(*base, max_steps);
  return cover_seg_;
}

}  // namespace roasweep::ce152
