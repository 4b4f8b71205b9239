// The lead-compensated loops' certified intervals extended outward by validated integration
// of the nonlinear loop (engine/validated_flow.h): the loop over boxes of the certificates'
// coordinates, and the extension of each side until the flow provably enters E_c.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <span>
#include <sstream>

#include "engine/validated_flow.h"
#include "engine/validated_segment.h"
#include "models/em_lead_certificate.h"

namespace roasweep::em {

namespace {

using validated::IMat;
using proof::ball_accel;
using proof::ball_accel_gradient;

// The loop over boxes of the certificates' coordinates z (the physical state is the
// equilibrium plus S z), for its validated integration: the saturated drive with its Clarke
// derivative factor sat' in [0, 1].
class BoxModel {
 public:
  BoxModel(const Plant& P, const Lead& lead, const Drive& drive, double sign, const Vec4& sc)
      : P_(P), drive_(drive), xe_(P.set_point_m), ie_(P.i_e), pA_(P.pA_m), pB_(P.pB_m), R_(P.resistance_ohm),
        L_(P.inductance_h), ve_(P.v_e), k_(lead.gain_v_per_m), zz_(lead.zero_per_s), pp_(lead.pole_per_s),
        sg_(sign), hasA_(P.sA_m3_per_s2 != 0.0),
        isc_{Interval(sc(0)), Interval(sc(1)), Interval(sc(2)), Interval(sc(3))} {}

  // Inside the valid range, away from the coils' singular points.
  bool admissible(std::span<const Interval> z) const {
    Interval s[4];
    phys(z, s);
    if (!(s[0].lo > P_.x_low_m && s[0].hi < P_.x_high_m)) return false;
    return !(s[0] - pB_).contains_zero() && !(hasA_ && (s[0] - pA_).contains_zero());
  }
  // f over the box, in z.
  bool f(std::span<const Interval> z, Interval* f) const {
    Interval s[4], v, ds;
    phys(z, s);
    voltage(s, v, ds);
    const Interval a = ball_accel(P_, s[0], s[2]);
    f[0] = s[1] / isc_[0];
    f[1] = a / isc_[1];
    f[2] = (v - R_ * s[2]) / L_ / isc_[2];
    f[3] = (-pp_ * s[3] + (s[0] - xe_)) / isc_[3];
    return true;
  }
  // Its Jacobian over the box, in z (row-major 4 x 4).
  bool jacobian(std::span<const Interval> z, Interval* J) const {
    Interval s[4], v, ds;
    phys(z, s);
    voltage(s, v, ds);
    fill_jacobian(s, ds, J);
    return true;
  }
  // The Jacobians of the two branches where the box holds a corner of the drive (sat' = 0
  // and 1: every Clarke Jacobian over the box, sat' ∈ [0, 1] in the voltage row, is a convex
  // combination of the two with the same other entries), else the one Jacobian.
  int jacobian_branches(std::span<const Interval> z, Interval* J) const {
    Interval s[4], v, ds;
    phys(z, s);
    voltage(s, v, ds);
    if (ds.lo == ds.hi) {
      fill_jacobian(s, ds, J);
      return 1;
    }
    fill_jacobian(s, Interval(0.0), J);
    fill_jacobian(s, Interval(1.0), J + 16);
    return 2;
  }

 private:
  // The Jacobian at the physical box s with the drive's derivative factor ds.
  void fill_jacobian(const Interval* s, const Interval& ds, Interval* J) const {
    const auto [ax, ai] = ball_accel_gradient(P_, s[0], s[2]);
    Interval Jp[16];
    for (auto& x : Jp) x = Interval(0.0);
    Jp[1] = Interval(1.0);
    Jp[4] = ax;
    Jp[6] = ai;
    Jp[8] = ds * (-(sg_ * k_)) / L_;
    Jp[10] = -R_ / L_;
    Jp[11] = ds * (-(sg_ * k_ * (zz_ - pp_))) / L_;
    Jp[12] = Interval(1.0);
    Jp[15] = -pp_;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) J[i * 4 + j] = Jp[i * 4 + j] * isc_[j] / isc_[i];
  }
  // The physical state over a box of z.
  void phys(std::span<const Interval> z, Interval* s) const {
    s[0] = xe_ + z[0] * isc_[0];
    s[1] = z[1] * isc_[1];
    s[2] = ie_ + z[2] * isc_[2];
    s[3] = z[3] * isc_[3];
  }
  // The drive voltage (saturated) and its Clarke derivative factor.
  void voltage(const Interval* s, Interval& v, Interval& dsat) const {
    const double vmin = drive_.v_min_v, vmax = drive_.v_max_v;
    const Interval u = ve_ - sg_ * k_ * ((zz_ - pp_) * s[3] + (s[0] - xe_));
    v = Interval(std::clamp(u.lo, vmin, vmax), std::clamp(u.hi, vmin, vmax));
    if (u.lo > vmin && u.hi < vmax) dsat = Interval(1.0);
    else if (u.hi < vmin || u.lo > vmax) dsat = Interval(0.0);
    else dsat = Interval(0.0, 1.0);
  }

  Plant P_;
  Drive drive_;
  Interval xe_, ie_, pA_, pB_, R_, L_, ve_, k_, zz_, pp_, sg_;
  bool hasA_;
  Interval isc_[4];
};

}  // namespace

namespace proof {

void extend_line(LineSide (&sides)[2], long max_steps, bool segment,
                 const std::function<PieceOutcome(const Interval& X, long budget)>& prove) {
  const auto advance = [&](LineSide& sd, long quota) {  // until `quota` steps are used or it stops
    while (sd.open() && sd.used < quota) {
      const double e = std::min(sd.b + sd.w, sd.room);
      const PieceOutcome fr = prove(sd.dir > 0 ? Interval(sd.b, e) : Interval(-e, -sd.b), quota - sd.used);
      sd.used += std::max<long>(fr.steps, 1);
      if (fr.proven) {
        sd.b = e;
        sd.w *= segment ? (sd.after_failure ? 1.0 : 2.0) : 1.5;
      } else {
        sd.w *= 0.5;
      }
      sd.after_failure = !fr.proven;
    }
  };
  advance(sides[0], max_steps);
  advance(sides[1], max_steps + (segment && !sides[0].open() ? max_steps - sides[0].used : 0));
  if (segment && !sides[1].open()) advance(sides[0], 2 * max_steps - sides[1].used);
}

}  // namespace proof

std::optional<CertifiedInterval> LeadLoop::certified_interval_extended(long max_steps) const {
  const auto base = certified_interval();
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (ext_steps_ == max_steps) return ext_;
  ext_steps_ = max_steps;
  ext_ = base ? extend(*base, P_, max_steps) : base;
  return ext_;
}

std::optional<CertifiedInterval> LeadLoop::certified_interval_corner(long max_steps) const {
  const auto base = certified_interval();
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (seg_steps_ == max_steps) return seg_;
  seg_steps_ = max_steps;
  seg_ = base ? extend(*base, P_, max_steps, true) : base;
  return seg_;
}

std::optional<CertifiedInterval> LeadLoop::certified_interval_cover_corner(long max_steps) const {
  const auto base = certified_interval_cover(0);
  if (!base || max_steps <= 0) return base;
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (cover_seg_steps_ == max_steps) return cover_seg_;
  cover_seg_steps_ = max_steps;
  cover_seg_ = base ? extend(*base, cover_P_, max_steps, true) : base;
  return cover_seg_;
}

validated::FlowModel LeadLoop::flow_model(bool branches) const {
  const Vec4 sc = scale_;
  validated::FlowModel fm;
  fm.n = 4;
  fm.f_point = [this, sc](const double* z, double* f) {
    const double s[4] = {plant_.set_point_m + z[0] * sc(0), z[1] * sc(1), plant_.i_e + z[2] * sc(2), z[3] * sc(3)};
    double ds[4];
    rhs(s, ds);
    for (int i = 0; i < 4; ++i) f[i] = ds[i] / sc(i);
  };
  const auto box = std::make_shared<const BoxModel>(plant_, lead_, drive_, sign_, sc);
  fm.admissible = [box](std::span<const Interval> z) { return box->admissible(z); };
  fm.f_box = [box](std::span<const Interval> z, Interval* f) { return box->f(z, f); };
  fm.jac_box = [box](std::span<const Interval> z, Interval* J) { return box->jacobian(z, J); };
  if (branches)
    fm.jac_branches = [box](std::span<const Interval> z, Interval* J) { return box->jacobian_branches(z, J); };
  return fm;
}

std::optional<validated::LyapunovCertificate> LeadLoop::flow_certificate(const Mat4& cert_P) const {
  IMat Mz(4, 4);
  const Mat4 A = closed_loop_matrix();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) Mz(i, j) = Interval(A(i, j) * scale_(j) / scale_(i));
  return validated::prove_lyapunov(Mz, cert_P);  // only T, g are used (extents)
}

validated::FlowResult LeadLoop::prove_piece(const validated::FlowModel& fm, const validated::LyapunovCertificate& cert,
                                            double c, const Interval& X, bool segment,
                                            const validated::FlowOptions& fo) const {
  if (segment) {
    validated::SegmentOptions so;
    so.flow = fo;
    so.branches = static_cast<bool>(fm.jac_branches);  // the drive's two branches (flow_model(true))
    // no halving in flight (SegmentOptions::max_split): on the em loops it costs steps and
    // proves no wider piece (docs/certificates.md)
    return prove_segment(fm, cert, c, X, so);
  }
  // The line's starts z(x) = (x/S_0, 0, 0, 0), x ∈ X: exact reals, so the ball's radius is
  // the rounding of the double centre and half-width.
  const Interval is0(scale_(0));
  const double xm = X.mid();
  Vec z0 = Vec::Zero(4);
  z0(0) = xm / scale_(0);
  const Interval zc = Interval(xm) / is0 - Interval(z0(0));
  const std::array<Interval, 4> diff = {(X - Interval(xm)) / is0 + zc, Interval(0.0), Interval(0.0), Interval(0.0)};
  return validated::prove_flow_enters(fm, cert, c, z0, validated::p_norm_upper(cert.P, diff), fo);
}

validated::FlowResult LeadLoop::prove_segment(const validated::FlowModel& fm, const validated::LyapunovCertificate& cert,
                                              double c, const Interval& X, const validated::SegmentOptions& so) const {
  // x = xm + u ρ, |u| ≤ 1, ρ ≥ X's radius: z(x) = z0 + u s0 + E0 with
  // E0_0 = [xm/S_0 − z0_0] + u [ρ/S_0 − s0_0] (exact reals: the roundings of the double
  // centre and half-width)
  const Interval is0(scale_(0));
  const double xm = X.mid();
  Vec z0 = Vec::Zero(4);
  z0(0) = xm / scale_(0);
  const Interval zc = Interval(xm) / is0 - Interval(z0(0));
  const double rho = std::max((Interval(X.hi) - Interval(xm)).hi, (Interval(xm) - Interval(X.lo)).hi);
  Vec s0 = Vec::Zero(4);
  s0(0) = rho / scale_(0);
  const std::array<Interval, 4> e0 = {zc + Interval(-1.0, 1.0) * (Interval(rho) / is0 - Interval(s0(0))),
                                      Interval(0.0), Interval(0.0), Interval(0.0)};
  const double eps0 = validated::p_norm_upper(so.flow.norm ? so.flow.norm->P : cert.P, e0);
  return validated::prove_segment_enters(fm, cert, c, z0, s0, eps0, so);
}

std::optional<CertifiedInterval> LeadLoop::extend(const CertifiedInterval& base, const Mat4& cert_P,
                                                  long max_steps, bool segment) const {
  std::optional<CertifiedInterval> ext = base;
  if (!(ext->level_low > 0) || max_steps <= 0) return ext;
  const Plant& P = plant_;
  const auto cert = flow_certificate(cert_P);
  if (!cert) return ext;
  const double c = ext->level_low;
  const validated::FlowModel fm = flow_model(segment);
  validated::FlowOptions fo;
  fo.h = (segment ? kSegmentStep : 0.25) / std::max(stiffness_, 1.0);
  fo.t_max = 5.0;
  fo.check_every = 4;
  proof::LineSide sides[2] = {{-1, P.set_point_m - P.x_low_m, ext->low, std::max(1e-6, 0.05 * ext->low)},
                              {1, P.x_high_m - P.set_point_m, ext->high, std::max(1e-6, 0.05 * ext->high)}};
  long pieces = 0;
  double t_enter = 0;
  proof::extend_line(sides, max_steps, segment, [&](const Interval& X, long budget) {
    fo.max_steps = std::min<long>(static_cast<long>(fo.t_max / fo.h) + 1, budget);
    const auto fr = prove_piece(fm, *cert, c, X, segment, fo);
    if (fr.proven) ++pieces, t_enter = std::max(t_enter, fr.t_enter);
    return proof::PieceOutcome{fr.proven, fr.steps};
  });
  const double bound[2] = {sides[0].b, sides[1].b};
  std::ostringstream os;
  os.precision(4);
  os << "; extended by validated integration of the nonlinear loop (drive saturation included; "
     << (segment ? "each piece of the line carried as a segment z~ + u s + E, RK4 reference and secant sensitivity, "
                 : "RK4 reference, ")
     << "defect and P-log-norm bounds in outward-rounded interval arithmetic, inside the "
        "valid range on the tube) until inside E_c: low "
     << ext->low * 1e3 << " -> " << bound[0] * 1e3 << " mm, high " << ext->high * 1e3 << " -> "
     << bound[1] * 1e3 << " mm (" << pieces << " pieces, entry within " << t_enter << " s)";
  ext->low = bound[0];
  ext->high = bound[1];
  ext->proof += os.str();
  return ext;
}

}  // namespace roasweep::em
