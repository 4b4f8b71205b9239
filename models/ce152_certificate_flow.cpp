// The feedback-linearised loop's certified interval extended outward by validated
// integration (engine/validated_segment.h, docs/certificates.md "ce152: the extension by
// segments"): wherever (a)–(c) of models/ce152_certificate.h hold the loop is exactly
// ζ̇ = Mζ, so a piece of the line's starts, carried as a segment through that linear flow
// with every box of its tube proven to satisfy (a)–(c), enters E_c.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <sstream>

#include "engine/validated_segment.h"
#include "models/ce152_certificate.h"
#include "models/ce152_segment_line.h"

namespace roasweep::ce152 {

using validated::IMat;
using validated::LyapunovCertificate;

bool FlCertifier::admissible(const Box& z) const {
  const Params& p = plant_.p;
  const Interval x = xe_ + z[0];
  if (!(x.lo > p.x_min_m && x.hi < 0.0)) return false;  // (a) no stop event of the range
  const Interval c = c_of(x);
  if (!(c.lo > 0)) return false;
  // (b) i = √(N/c) above the floor: N > c i_floor²
  const Interval& v = z[1];
  const Interval vav(next_down(v.lo * std::abs(v.lo)), next_up(v.hi * std::abs(v.hi)));
  const Interval N = g_ + kappa_ * vav + c_N_[0] * z[0] + c_N_[1] * z[1] + c_N_[2] * z[2];
  if (!(N.lo > (Interval(c.hi) * sqr(Interval(i_floor_))).hi)) return false;
  if (!std::isfinite(p.u_min_v) && !std::isfinite(p.u_max_v)) return true;
  const Interval u = control(z);  // (c) the amplifier unsaturated
  return u.lo >= p.u_min_v && u.hi <= p.u_max_v;
}

validated::FlowModel FlCertifier::flow_model() const {
  validated::FlowModel fm;
  fm.n = 3;
  const Mat Mm = M_.mid();
  fm.f_point = [Mm](const double* z, double* f) {
    for (int i = 0; i < 3; ++i) f[i] = Mm(i, 0) * z[0] + Mm(i, 1) * z[1] + Mm(i, 2) * z[2];
  };
  const auto self = std::make_shared<const FlCertifier>(*this);
  fm.admissible = [self](std::span<const Interval> z) { return self->admissible(Box{z[0], z[1], z[2]}); };
  fm.f_box = [self](std::span<const Interval> z, Interval* f) {
    const IMat& M = self->M_;
    for (int i = 0; i < 3; ++i) f[i] = M(i, 0) * z[0] + M(i, 1) * z[1] + M(i, 2) * z[2];
    return true;
  };
  fm.jac_box = [self](std::span<const Interval>, Interval* J) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) J[i * 3 + j] = self->M_(i, j);
    return true;
  };
  return fm;
}

validated::FlowResult FlCertifier::prove_piece(const validated::FlowModel& fm, const LyapunovCertificate& cert,
                                               double c, const Interval& X, const validated::FlowOptions& fo) const {
  // ζ0(d) = (d, 0, (c(x_e + d) i_e² − g − a1 d)/a3), ζ0′(d) = (1, 0, (c′ i_e² − a1)/a3). With
  // d = m + u ρ (|u| ≤ 1, ρ ≥ X's radius): ζ0(d) = z0 + u s0 + E0,
  // E0 ∈ [ζ0(m) − z0] + [−1, 1] (ρ ζ0′(m) − s0) + [−1, 1] ρ (ζ0′(X) − ζ0′(m)) (mean value).
  const Interval ie2 = sqr(Interval(plant_.i_e));
  auto zeta0 = [&](const Interval& D, Interval* dz3) {
    Interval dc;
    const Interval cx = c_of(xe_ + D, &dc);
    *dz3 = (dc * ie2 - a1_) / a3_;
    return Box{D, Interval(0.0), (cx * ie2 - g_ - a1_ * D) / a3_};
  };
  const double m = X.mid();
  const double rho = std::max((Interval(X.hi) - Interval(m)).hi, (Interval(m) - Interval(X.lo)).hi);
  Interval dzm, dzX;
  const Box Zm = zeta0(Interval(m), &dzm);
  zeta0(X, &dzX);
  const Interval R(rho), U(-1.0, 1.0);
  const Box S = {R, Interval(0.0), R * dzm};
  Vec z0(3), s0(3);
  std::array<Interval, 3> e0;
  for (int i = 0; i < 3; ++i) {
    z0(i) = Zm[i].mid();
    s0(i) = S[i].mid();
    e0[i] = (Zm[i] - Interval(z0(i))) + U * (S[i] - Interval(s0(i)));
  }
  e0[2] += U * R * (dzX - dzm);
  const double eps0 = validated::p_norm_upper(fo.norm ? fo.norm->P : cert.P, e0);
  validated::SegmentOptions so;
  so.flow = fo;
  return validated::prove_segment_enters(fm, cert, c, z0, s0, eps0, so);
}

std::optional<CertifiedInterval> FlCertifier::extend(const CertifiedInterval& base, long max_steps, double h) const {
  std::optional<CertifiedInterval> ext = base;
  if (!(ext->level_low > 0) || max_steps <= 0) return ext;
  const Params& p = plant_.p;
  const auto cert = certificate();
  if (!cert) return ext;
  const double c = ext->level_low;
  const validated::FlowModel fm = flow_model();
  const std::string method =
      std::string("the exactly linear loop zeta' = M zeta, each piece of the line carried as a segment z~ + u s + E "
                  "(RK4 reference and secant sensitivity, defect and P-log-norm bounds) with x_min < x < 0, "
                  "N > c(x) i_floor^2") +
      (std::isfinite(p.u_min_v) || std::isfinite(p.u_max_v) ? " and u_min <= u <= u_max" : "") +
      " proven on every box of its tube, in outward-rounded interval arithmetic,";
  extend_certified(*ext, p.set_point_m, p.x_min_m, max_steps, h, method,
                   [&](const Interval& X, const validated::FlowOptions& f) { return prove_piece(fm, *cert, c, X, f); });
  return ext;
}

std::optional<CertifiedInterval> FlLqrLoop::certified_interval_corner(long max_steps) const {
  const auto base = certified_interval();
  if (!base || max_steps <= 0) return base;
  const std::lock_guard<std::mutex> lock(seg_mutex_);
  if (seg_steps_ == max_steps) return seg_;
  seg_steps_ = max_steps;
  seg_ = FlCertifier(plant_, K_, i_floor_).extend(*base, max_steps, kSegmentStep / std::max(stiffness_, 1.0));
  return seg_;
}

}  // namespace roasweep::ce152
