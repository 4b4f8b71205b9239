#include "models/ce152_certificate.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/care.h"
#include "engine/ellipsoid_design.h"

namespace roasweep::ce152 {

using validated::CoverResult;
using validated::IMat;
using validated::LyapunovCertificate;

namespace {

// φ(w) = w/√(w² + r²) and its derivatives (see f_derivs) over an interval of w: φ is
// increasing and φ′ even and decreasing in |w|, so their ranges come from the ends; φ″ in
// plain interval arithmetic.
void phi_interval(const Interval& w, double r, Interval out[3]) {
  const Interval r2 = sqr(Interval(r));
  auto phi = [&](double x) { return Interval(x) / sqrt(sqr(Interval(x)) + r2); };
  auto dphi = [&](double x) {
    const Interval q = sqr(Interval(x)) + r2;
    return r2 / (q * sqrt(q));
  };
  out[0] = Interval(phi(w.lo).lo, phi(w.hi).hi);
  out[1] = Interval(dphi(w.mag()).lo, dphi(w.mig()).hi);
  const Interval q = sqr(w) + r2;
  const Interval sq = sqrt(q);
  out[2] = -(Interval(3.0) * r2 * w) / (q * q * sq);
}

Interval dot3(const std::array<Interval, 3>& c, const Interval* z) {
  return c[0] * z[0] + c[1] * z[1] + c[2] * z[2];
}

}  // namespace

void f_interval(const Params& p, const Interval& x, Interval out[3]) {
  Interval a[3], b[3];
  phi_interval(x, p.coil_radius_m, a);
  phi_interval(x - Interval(p.coil_length_m), p.coil_radius_m, b);
  for (int k = 0; k < 3; ++k) out[k] = a[k] - b[k];
}

FlCertifier::FlCertifier(const Plant& plant, const RowVec3& K, double i_floor)
    : plant_(plant), K_(K), i_floor_(i_floor) {
  const Params& p = plant_.p;
  a1_ = Interval(plant_.a1);
  a3_ = Interval(plant_.a3);
  a23_ = Interval(plant_.a23);
  a33_ = Interval(plant_.a33);
  b3_ = Interval(plant_.b3);
  kappa_ = Interval(p.drag_kg_per_m) / Interval(p.mass_kg);
  g_ = Interval(p.g_m_per_s2);
  xe_ = Interval(p.set_point_m);
  const Interval k[3] = {Interval(K_(0)), Interval(K_(1)), Interval(K_(2))};
  // M = A − BK: ζ1′ = ζ2, ζ2′ = a1 ζ1 + a3 ζ3, ζ3′ = ν = a23 ζ2 + a33 ζ3 − b3 Kζ
  c_nu_ = {-b3_ * k[0], a23_ - b3_ * k[1], a33_ - b3_ * k[2]};
  M_ = IMat(3, 3);
  M_(0, 1) = Interval(1.0);
  M_(1, 0) = a1_;
  M_(1, 2) = a3_;
  for (int j = 0; j < 3; ++j) M_(2, j) = c_nu_[j];
  c_N_ = {a1_, Interval(0.0), a3_};
}

Interval FlCertifier::c_of(const Interval& x, Interval* dc) const {
  const Params& p = plant_.p;
  Interval f[3];
  f_interval(p, x, f);
  const Interval k = Interval(p.l0_h) / Interval(p.mass_kg);
  if (dc) *dc = k * (sqr(f[1]) + f[0] * f[2]);
  return k * f[0] * f[1];
}

std::optional<FlCertifier::Box> FlCertifier::inverse(const Box& z) const {
  const Interval x = xe_ + z[0];
  const Interval c = c_of(x);
  const Interval v = z[1];
  // v|v| is increasing: its range comes from the ends
  const Interval vav(next_down(v.lo * std::abs(v.lo)), next_up(v.hi * std::abs(v.hi)));
  const Interval N = g_ + kappa_ * vav + dot3(c_N_, z.data());
  if (!(c.lo > 0) || !(N.lo > 0)) return std::nullopt;
  return Box{x, v, sqrt(N / c)};
}

Interval FlCertifier::control(const Box& z) const {
  const Params& p = plant_.p;
  const Interval x = xe_ + z[0];
  Interval dc;
  const Interval c = c_of(x, &dc);
  const Interval v = z[1];
  const Interval vav(next_down(v.lo * std::abs(v.lo)), next_up(v.hi * std::abs(v.hi)));
  const Interval N = g_ + kappa_ * vav + dot3(c_N_, z.data());
  if (!(c.lo > 0) || !(N.lo > 0)) return Interval::entire();
  const Interval i2 = N / c;
  const Interval i = sqrt(i2);
  const Interval alpha = a1_ * z[0] + a3_ * z[2];
  const Interval nu = dot3(c_nu_, z.data());
  // α̇ = c′ v i² + 2 c i di/dt − 2κ|v| α must equal a1 v + a3 ν   (models/ce152.cpp)
  const Interval didt = (a1_ * v + a3_ * nu - dc * v * i2 + Interval(2.0) * kappa_ * abs(v) * alpha) /
                        (Interval(2.0) * c * i);
  Interval f[3];
  f_interval(p, x, f);
  const Interval L = Interval(p.l1_h) + Interval(p.l0_h) * sqr(f[0]);
  const Interval RL = Interval(p.coil_resistance_ohm) +
                      Interval(p.sense_resistance_ohm) *
                          (Interval(1.0) + Interval(p.amp_gain) * Interval(p.loop_gain));
  return (L * didt + (RL + Interval(2.0) * Interval(p.mass_kg) * c * v) * i) / Interval(p.amp_gain);
}

bool FlCertifier::prove_level(const LyapunovCertificate& cert, double c,
                              CoverResult* cover) const {
  const Params& p = plant_.p;
  using V3 = std::array<Interval, 3>;
  auto bound = [&](const V3& a) {
    const auto v = cert.in_eta(a);
    return cert.bound(v, c);
  };
  // (a) the device range
  const double b1 = bound(V3{Interval(1.0), Interval(0.0), Interval(0.0)});
  const Interval X = xe_ + Interval(-b1, b1);
  if (!(X.hi < 0.0 && X.lo > p.x_min_m)) return false;
  // (b) c > 0 on the x-range and N ≥ g − |c_N ζ| − κ ζ2² > c i_floor²
  const Interval cx = c_of(X);
  if (!(cx.lo > 0)) return false;
  const double bN = bound(c_N_);
  const double b2 = bound(V3{Interval(0.0), Interval(1.0), Interval(0.0)});
  const Interval Nmin = g_ - Interval(bN) - kappa_ * sqr(Interval(b2));
  if (!(Nmin.lo > (Interval(cx.hi) * sqr(Interval(i_floor_))).hi)) return false;
  // (c) the amplifier limits, by a box cover with u in interval arithmetic
  if (!std::isfinite(p.u_min_v) && !std::isfinite(p.u_max_v)) return true;
  std::array<std::vector<Interval>, 3> unit;
  for (int i = 0; i < 3; ++i) {
    V3 e{Interval(0.0), Interval(0.0), Interval(0.0)};
    e[i] = Interval(1.0);
    unit[i] = cert.in_eta(e);
  }
  const double rho = cert.radius(c);
  auto zeta_of = [&](std::span<const Interval> eta) {
    Box z;
    for (int i = 0; i < 3; ++i) {
      z[i] = unit[i][0] * eta[0] + unit[i][1] * eta[1] + unit[i][2] * eta[2];
      const double b = cert.bound(unit[i], c);
      z[i] = intersect(z[i], Interval(-b, b));
    }
    return z;
  };
  auto test = [&](std::span<const Interval> eta) {
    const Interval u = control(zeta_of(eta));
    return u.lo >= p.u_min_v && u.hi <= p.u_max_v;
  };
  auto refute = [&](std::span<const Interval> eta) {
    Interval pt[3];
    double r2 = 0;
    for (int i = 0; i < 3; ++i) pt[i] = Interval(eta[i].mid()), r2 += pt[i].lo * pt[i].lo;
    return r2 <= 0.999 * rho * rho && !test(std::span<const Interval>(pt, 3));
  };
  validated::CoverOptions opt;
  opt.max_boxes = 3000;
  const CoverResult r = validated::cover_ball(3, rho, test, opt, refute);
  if (cover) *cover = r;
  return r.proven;
}

std::optional<LyapunovCertificate> FlCertifier::certificate(std::vector<validated::OutputLimit>* limits) const {
  const Params& p = plant_.p;
  const Mat Mm = M_.mid();
  // Design: the invariant ellipsoid through e1 thinnest relative to the room of the linear
  // forms in (a)–(c): δx within the nearer range bound, c_N ζ within g − c_max i_floor²,
  // and, with amplifier limits, the linearised control deviation Kζ within the margin.
  const Interval crange = c_of(Interval(p.x_min_m, 0.0));
  const double room_x = std::min(-p.set_point_m, p.set_point_m - p.x_min_m);
  const double room_N = (g_ - Interval(crange.hi) * sqr(Interval(i_floor_))).lo;
  std::vector<validated::OutputLimit> out = {{Vec3(1, 0, 0), room_x}};
  if (room_N > 0) out.push_back({Vec3(plant_.a1, 0, plant_.a3), room_N});
  const double margin = std::min(p.u_max_v - plant_.u_e, plant_.u_e - p.u_min_v);
  if (std::isfinite(margin) && margin > 0) out.push_back({Vec3(K_.transpose()), margin});
  const Mat P = validated::design_invariant_ellipsoid(Mm, Vec3(1, 0, 0), out);
  auto cert = validated::prove_lyapunov(M_, P);
  if (!cert) cert = validated::prove_lyapunov(M_, lyapunov(Mm, Mat::Identity(3, 3)));
  if (limits) *limits = std::move(out);
  return cert;
}

std::optional<CertifiedInterval> FlCertifier::certify() const {
  const Params& p = plant_.p;
  std::vector<validated::OutputLimit> out;
  const auto cert = certificate(&out);
  if (!cert) return std::nullopt;
  double c_max = INFINITY;  // the largest level the linear outputs allow
  for (const auto& o : out) {
    std::array<Interval, 3> a{Interval(o.ell(0)), Interval(o.ell(1)), Interval(o.ell(2))};
    const double b = cert->bound(cert->in_eta(a), 1.0);
    c_max = std::min(c_max, (o.limit / b) * (o.limit / b));
  }
  long boxes = 0;
  const auto lvl = validated::largest_proven_level(
      [&](double c) {
        CoverResult r;
        const bool ok = prove_level(*cert, c, &r);
        if (ok) boxes = r.tested;
        return ok;
      },
      c_max, 4e-3);
  CertifiedInterval ci;
  if (lvl) {
    // The line: s0 = (x_e + d, 0, i_e), ζ0(d) = (d, 0, (c(x_e + d) i_e² − g − a1 d)/a3).
    const IMat IP(cert->P);
    const Interval ie2 = sqr(Interval(plant_.i_e));
    auto zeta0 = [&](const Interval& D, Interval* dz3) {
      Interval dc;
      const Interval cx = c_of(xe_ + D, &dc);
      if (dz3) *dz3 = (dc * ie2 - a1_) / a3_;
      return std::array<Interval, 3>{D, Interval(0.0), (cx * ie2 - g_ - a1_ * D) / a3_};
    };
    for (int dir : {-1, 1}) {
      auto enclose = [&](Interval U) {
        const Interval D = dir > 0 ? U : -U;
        Interval dz3;
        const auto z = zeta0(D, &dz3);
        const double m = D.mid();
        const auto zm = zeta0(Interval(m), nullptr);
        const std::array<Interval, 3> dz{Interval(1.0), Interval(0.0), dz3};
        return validated::curve_quadratic(IP, z, zm, dz, D, m);
      };
      auto point = [&](double u) {
        const auto z = zeta0(Interval(dir * u), nullptr);
        const Vec3 zm(z[0].mid(), z[1].mid(), z[2].mid());
        return zm.dot(cert->P * zm);
      };
      const double end = dir > 0 ? -p.set_point_m : p.set_point_m - p.x_min_m;
      (dir > 0 ? ci.high : ci.low) =
          validated::largest_proven_prefix(enclose, point, lvl->level, 0.99 * end);
    }
    ci.level_low = ci.level_high = lvl->level;
    ci.boxes = boxes;
  }
  std::ostringstream os;
  os.precision(4);
  os << "x0 maps into E_c = {zeta^T P zeta <= c} of the exactly linear FL loop (A-BK), P = "
        "invariant ellipsoid designed thin along the range and current-floor forms; "
        "M^T P + P M < 0 and, on E_c, x_min < x < 0, N = c(x) i^2 > c(x) i_floor^2 (i > "
     << i_floor_ << " A)"
     << (std::isfinite(p.u_min_v) || std::isfinite(p.u_max_v)
             ? ", u_min <= u <= u_max (box cover of " + std::to_string(boxes) + " boxes)"
             : "")
     << " proven in outward-rounded interval arithmetic";
  ci.proof = os.str();
  return ci;
}

}  // namespace roasweep::ce152
