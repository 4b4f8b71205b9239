// The lead-compensated loops' proofs (docs/certificates.md): the converged set
// z^T P z <= level proven decreasing in outward-rounded interval arithmetic, the certified
// inner interval of ROA' it gives along the line, and its extension by validated
// integration (engine/validated_flow.h).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/interval.h"
#include "engine/text.h"
#include "engine/validated.h"
#include "engine/validated_flow.h"
#include "models/em_lead.h"

namespace roasweep::em {

bool LeadLoop::prove_converged_set(double level) const {
  using validated::IMat;
  if (!(level > 0) || !std::isfinite(level)) return false;
  const Plant& P = plant_;
  const Interval xe(P.set_point_m), ie(P.i_e), cB(P.cB_m3_per_s2_a2), sA(P.sA_m3_per_s2);
  const Interval pA(P.pA_m), pB(P.pB_m), R(P.resistance_ohm), L(P.inductance_h), ve(P.v_e);
  const Interval k(lead_.gain_v_per_m), zz(lead_.zero_per_s), pp(lead_.pole_per_s), sg(sign_);
  const bool hasA = P.sA_m3_per_s2 != 0.0;
  auto accel = [&](const Interval& x, const Interval& i) {
    Interval a = Interval(P.s0_m_per_s2) + cB * sqr(i) / sqr(x - pB);
    if (hasA) a += sA / sqr(x - pA);
    return a;
  };
  // Equilibria: ξ = δx/p, v = R i with v = v_e − sign k (δx + (z − p)ξ) = v_e − sign k (z/p) δx
  // (unsaturated), ẍ = 0: one equation g(δx) = accel(x_e + δx, i(δx)) = 0 in δx.
  const Interval kzp = sg * k * zz / pp;
  auto current = [&](const Interval& dx) { return (ve - kzp * dx) / R; };
  auto g = [&](const Interval& dx) { return accel(xe + dx, current(dx)); };
  double beta = 0.0;
  for (double b = 1e-15; b < 1e-6; b *= 4) {
    const Interval gl = g(Interval(-b)), gh = g(Interval(b));
    if ((gl.hi < 0 && gh.lo > 0) || (gl.lo > 0 && gh.hi < 0)) {
      beta = b;  // a root in [−b, b] (g is continuous there: x − pB ≠ 0 is checked below)
      break;
    }
  }
  if (!(beta > 0)) return false;
  const Interval DX(-beta, beta);
  const Interval I_eq = current(DX);
  if ((xe + DX - pB).contains_zero() || (hasA && (xe + DX - pA).contains_zero())) return false;
  const Vec4 sc = scale_;
  // z* (scaled deviation from the nominal point) enclosed
  const std::array<Interval, 4> zs = {DX / Interval(sc(0)), Interval(0.0), (I_eq - ie) / Interval(sc(2)),
                                      DX / pp / Interval(sc(3))};
  // Jacobian at every z* of the box, in z: a1 = ∂ẍ/∂x, a3 = ∂ẍ/∂i
  const Interval Xs = xe + DX, dBs = Xs - pB;
  Interval a1 = Interval(-2.0) * cB * sqr(I_eq) / (sqr(dBs) * dBs);
  if (hasA) a1 -= Interval(2.0) * sA / (sqr(Xs - pA) * (Xs - pA));
  const Interval a3 = Interval(2.0) * cB * I_eq / sqr(dBs);
  IMat M(4, 4);
  M(0, 1) = Interval(1.0);
  M(1, 0) = a1;
  M(1, 2) = a3;
  M(2, 0) = -(sg * k) / L;
  M(2, 2) = -R / L;
  M(2, 3) = -(sg * k * (zz - pp)) / L;
  M(3, 0) = Interval(1.0);
  M(3, 3) = -pp;
  IMat Mz(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) Mz(i, j) = M(i, j) * Interval(sc(j)) / Interval(sc(i));
  const auto cert = validated::prove_lyapunov(Mz, P_);
  if (!cert) return false;
  // c* = (√level + √V(z*))², V(z*) over the box of z*
  const IMat IP(cert->P);
  const Interval vz = validated::quad_form(IP, zs, zs);
  const Interval vzp(std::max(0.0, vz.lo), vz.hi);
  const double cs = sqr(sqrt(Interval(level)) + sqrt(vzp)).hi;
  auto unit = [](int i) {
    std::array<Interval, 4> e{Interval(0.0), Interval(0.0), Interval(0.0), Interval(0.0)};
    e[i] = Interval(1.0);
    return e;
  };
  // Box of E* in physical units: z* ± the extent of {(z − z*)ᵀP(z − z*) ≤ c*} along each axis
  const double bx = (Interval(cert->bound(cert->in_eta(unit(0)), cs)) * Interval(sc(0))).hi;
  const double bi = (Interval(cert->bound(cert->in_eta(unit(2)), cs)) * Interval(sc(2))).hi;
  const Interval X = Xs + Interval(-bx, bx);
  const Interval I = I_eq + Interval(-bi, bi);
  if (!(X.lo > P.x_low_m && X.hi < P.x_high_m)) return false;
  if ((X - pB).contains_zero() || (hasA && (X - pA).contains_zero())) return false;
  // drive unsaturated on E*: v = v_e + ℓ·δ, |ℓ·(z − z*)| ≤ bound, ℓ·z* enclosed
  if (std::isfinite(drive_.v_max_v) || std::isfinite(drive_.v_min_v)) {
    const std::array<Interval, 4> ell = {-(sg * k) * Interval(sc(0)), Interval(0.0), Interval(0.0),
                                         -(sg * k * (zz - pp)) * Interval(sc(3))};
    Interval lz(0.0);
    for (int i = 0; i < 4; ++i) lz += ell[i] * zs[i];
    const double b = cert->bound(cert->in_eta(ell), cs);
    const Interval V = ve + lz + Interval(-b, b);
    if (!(V.lo > drive_.v_min_v && V.hi < drive_.v_max_v)) return false;
  }
  // Remainder of ẍ about z*: |r| ≤ ½ ‖H‖_F |w − w*| with w = (z1, z3), H over the box
  const Interval dB = X - pB;
  Interval hxx = Interval(6.0) * cB * sqr(I) / sqr(sqr(dB));
  if (hasA) hxx += Interval(6.0) * sA / sqr(sqr(X - pA));
  const Interval hxi = Interval(-4.0) * cB * I / (sqr(dB) * dB);
  const Interval hii = Interval(2.0) * cB / sqr(dB);
  auto hz = [&](const Interval& h, double a, double b) {
    return Interval(h.mag()) * Interval(a) * Interval(b) / Interval(sc(1));
  };
  const Interval hf = sqrt(sqr(hz(hxx, sc(0), sc(0))) + Interval(2.0) * sqr(hz(hxi, sc(0), sc(2))) +
                           sqr(hz(hii, sc(2), sc(2))));
  const Interval wmax = sqrt(sqr(Interval(bx) / Interval(sc(0))) + sqr(Interval(bi) / Interval(sc(2))));
  const double K[4] = {0.0, (Interval(0.5) * hf * wmax).hi, 0.0, 0.0};
  const std::array<Interval, 4> f0 = {Interval(0.0), Interval(0.0), Interval(0.0), Interval(0.0)};
  const auto ab = validated::annulus_bound(*cert, Mz, f0);  // f(z*) = 0 exactly
  return ab && ab->decreasing(cs, K);
}

std::optional<CertifiedInterval> LeadLoop::certified_interval() const {
  std::call_once(cert_once_, [this] {
    if (!(level_ > 0)) return;
    using validated::IMat;
    const Plant& P = plant_;
    const Interval xe(P.set_point_m), ie(P.i_e), cB(P.cB_m3_per_s2_a2), sA(P.sA_m3_per_s2);
    const Interval pA(P.pA_m), pB(P.pB_m), R(P.resistance_ohm), L(P.inductance_h);
    const Interval k(lead_.gain_v_per_m), zz(lead_.zero_per_s), pp(lead_.pole_per_s), sg(sign_);
    const bool hasA = P.sA_m3_per_s2 != 0.0;
    // ẍ = s0 + sA/(x − pA)² + cB i²/(x − pB)² over intervals of x, i.
    auto accel = [&](const Interval& x, const Interval& i) {
      Interval a = Interval(P.s0_m_per_s2) + cB * sqr(i) / sqr(x - pB);
      if (hasA) a += sA / sqr(x - pA);
      return a;
    };
    // Jacobian at the nominal equilibrium (x_e, 0, i_e, 0) of δ = (δx, δẋ, δi, ξ).
    Interval a1 = Interval(-2.0) * cB * sqr(ie) / (sqr(xe - pB) * (xe - pB));
    if (hasA) a1 -= Interval(2.0) * sA / (sqr(xe - pA) * (xe - pA));
    const Interval a3 = Interval(2.0) * cB * ie / sqr(xe - pB);
    IMat M(4, 4);
    M(0, 1) = Interval(1.0);
    M(1, 0) = a1;
    M(1, 2) = a3;
    M(2, 0) = -(sg * k) / L;
    M(2, 2) = -R / L;
    M(2, 3) = -(sg * k * (zz - pp)) / L;
    M(3, 0) = Interval(1.0);
    M(3, 3) = -pp;
    // Certificate coordinates: the converged-set certificate's own, z = S⁻¹δ with S =
    // scale_ and V = zᵀP_z (ÃᵀP_ + P_Ã = −I): its sublevel set {V ≤ level_} is the
    // converged set, so eps = level_. (Trajectory-balanced scalings and ellipsoids designed
    // thin along δx, δi were tried and certify no more: docs/models.md.)
    const Vec4 sc = scale_;
    IMat Mz(4, 4);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) Mz(i, j) = M(i, j) * Interval(sc(j)) / Interval(sc(i));
    const auto cert = validated::prove_lyapunov(Mz, P_);
    if (!cert) return;
    const double eps = level_;
    // f at the nominal equilibrium (≈ 0: rounding of i_e and v_e), in z.
    const std::array<Interval, 4> f0 = {Interval(0.0), accel(xe, ie) / Interval(sc(1)),
                                        (Interval(P.v_e) - R * ie) / L / Interval(sc(2)),
                                        Interval(0.0)};
    const double v_margin = std::min(drive_.v_max_v - P.v_e, P.v_e - drive_.v_min_v);
    const std::array<Interval, 4> ell = {-(sg * k) * Interval(sc(0)), Interval(0.0), Interval(0.0),
                                         -(sg * k * (zz - pp)) * Interval(sc(3))};
    auto unit = [](int i) {
      std::array<Interval, 4> e{Interval(0.0), Interval(0.0), Interval(0.0), Interval(0.0)};
      e[i] = Interval(1.0);
      return e;
    };
    const auto ab = validated::annulus_bound(*cert, Mz, f0);
    auto prove = [&](double c) {
      const double bx = (Interval(cert->bound(cert->in_eta(unit(0)), c)) * Interval(sc(0))).hi;
      const double bi = (Interval(cert->bound(cert->in_eta(unit(2)), c)) * Interval(sc(2))).hi;
      const Interval X = xe + Interval(-bx, bx);
      const Interval I = ie + Interval(-bi, bi);
      // inside the valid range, away from the coils' singular points
      if (!(X.lo > P.x_low_m && X.hi < P.x_high_m)) return false;
      if ((X - pB).contains_zero() || (hasA && (X - pA).contains_zero())) return false;
      if (std::isfinite(v_margin) && !(cert->bound(cert->in_eta(ell), c) < v_margin)) return false;
      // |∂²ẍ| on the box: xx 6sA/(x−pA)⁴ + 6cB i²/(x−pB)⁴, xi −4cB i/(x−pB)³, ii 2cB/(x−pB)²
      const Interval dB = X - pB;
      Interval hxx = Interval(6.0) * cB * sqr(I) / sqr(sqr(dB));
      if (hasA) hxx += Interval(6.0) * sA / sqr(sqr(X - pA));
      const Interval hxi = Interval(-4.0) * cB * I / (sqr(dB) * dB);
      const Interval hii = Interval(2.0) * cB / sqr(dB);
      // |r_v| ≤ ½ (w_x, w_i)ᵀ |H| (w_x, w_i) ≤ ½ ‖H‖_F w_max |z|, with w = (z1, z3) and
      // w_max its largest norm on E_c (only x and i enter the ball acceleration).
      auto hz = [&](const Interval& h, double a, double b) {
        return Interval(h.mag()) * Interval(a) * Interval(b) / Interval(sc(1));
      };
      const Interval hf = sqrt(sqr(hz(hxx, sc(0), sc(0))) + Interval(2.0) * sqr(hz(hxi, sc(0), sc(2))) +
                               sqr(hz(hii, sc(2), sc(2))));
      const Interval wmax = sqrt(sqr(Interval(bx) / Interval(sc(0))) + sqr(Interval(bi) / Interval(sc(2))));
      const double K[4] = {0.0, (Interval(0.5) * hf * wmax).hi, 0.0, 0.0};
      return ab && ab->decreasing(std::min(eps, c), K);
    };
    // Upper end of the search: the level where the box reaches the nearer range bound.
    const double bx1 = cert->bound(cert->in_eta(unit(0)), 1.0) * sc(0);
    const double room = std::min(P.set_point_m - P.x_low_m, P.x_high_m - P.set_point_m);
    const double c_max = (room / bx1) * (room / bx1);
    const auto lvl = validated::largest_proven_level(prove, c_max, 4e-3, 80);
    CertifiedInterval ci;
    if (lvl && lvl->level >= eps && eps > 0) {
      // V(d e1) = P11 (d/S1)² ≤ c
      const double d = (Interval(sc(0)) * sqrt(Interval(lvl->level) / Interval(cert->P(0, 0)))).lo;
      ci.low = ci.high = std::max(0.0, d);
      ci.level_low = ci.level_high = lvl->level;
    }
    std::ostringstream os;
    os << "x0 e1 in E_c = {z^T P z <= c}, P of the converged-set certificate (linearisation, "
          "M^T P + P M = -I in scaled coordinates, proven Lyapunov); V' < 0 on {eps <= V <= c} from "
          "V' <= |z|^2 (-lambda_min(Q) + 2 sum |P_i| K_i) + 2 |z| |P f(0)|, |r_i| <= K_i |z| "
          "from the Hessian of the ball acceleration on the box of E_c; {V <= eps} is "
          "the converged set, E_c inside the valid range"
       << (std::isfinite(v_margin) ? ", drive unsaturated" : "")
       << ", proven in outward-rounded interval arithmetic";
    ci.proof = os.str();
    cert_ = ci;
  });
  return cert_;
}

std::optional<CertifiedInterval> LeadLoop::certified_interval_extended(long max_steps) const {
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (ext_steps_ == max_steps) return ext_;
  ext_steps_ = max_steps;
  ext_ = certified_interval();
  if (!ext_ || !(ext_->level_low > 0) || max_steps <= 0) return ext_;
  using validated::IMat;
  const Plant& P = plant_;
  const Vec4 sc = scale_;
  const Interval xe(P.set_point_m), ie(P.i_e), cB(P.cB_m3_per_s2_a2), sA(P.sA_m3_per_s2);
  const Interval pA(P.pA_m), pB(P.pB_m), R(P.resistance_ohm), L(P.inductance_h), ve(P.v_e);
  const Interval k(lead_.gain_v_per_m), zz(lead_.zero_per_s), pp(lead_.pole_per_s), sg(sign_);
  const bool hasA = P.sA_m3_per_s2 != 0.0;
  const Interval isc[4] = {Interval(sc(0)), Interval(sc(1)), Interval(sc(2)), Interval(sc(3))};
  // the Lyapunov certificate of E_c (as in certified_interval)
  IMat Mz(4, 4);
  {
    const Mat4 A = closed_loop_matrix();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) Mz(i, j) = Interval(A(i, j) * sc(j) / sc(i));
  }
  const auto cert = validated::prove_lyapunov(Mz, P_);  // only T, g are used (extents)
  if (!cert) return ext_;
  const double c = ext_->level_low;
  // physical state over a box of z
  auto phys = [&](std::span<const Interval> z, Interval* s) {
    s[0] = xe + z[0] * isc[0];
    s[1] = z[1] * isc[1];
    s[2] = ie + z[2] * isc[2];
    s[3] = z[3] * isc[3];
  };
  const double vmin = drive_.v_min_v, vmax = drive_.v_max_v;
  // drive voltage (saturated) and its Clarke derivative factor sat′ ∈ [0, 1]
  auto drive = [&](const Interval* s, Interval& v, Interval& dsat) {
    const Interval u = ve - sg * k * ((zz - pp) * s[3] + (s[0] - xe));
    v = Interval(std::clamp(u.lo, vmin, vmax), std::clamp(u.hi, vmin, vmax));
    if (u.lo > vmin && u.hi < vmax) dsat = Interval(1.0);
    else if (u.hi < vmin || u.lo > vmax) dsat = Interval(0.0);
    else dsat = Interval(0.0, 1.0);
  };
  validated::FlowModel fm;
  fm.n = 4;
  fm.f_point = [this, sc](const double* z, double* f) {
    const double s[4] = {plant_.set_point_m + z[0] * sc(0), z[1] * sc(1), plant_.i_e + z[2] * sc(2), z[3] * sc(3)};
    double ds[4];
    rhs(s, ds);
    for (int i = 0; i < 4; ++i) f[i] = ds[i] / sc(i);
  };
  fm.admissible = [&, hasA](std::span<const Interval> z) {
    Interval s[4];
    phys(z, s);
    if (!(s[0].lo > P.x_low_m && s[0].hi < P.x_high_m)) return false;
    return !(s[0] - pB).contains_zero() && !(hasA && (s[0] - pA).contains_zero());
  };
  fm.f_box = [&, hasA](std::span<const Interval> z, Interval* f) {
    Interval s[4], v, ds;
    phys(z, s);
    drive(s, v, ds);
    Interval a = Interval(P.s0_m_per_s2) + cB * sqr(s[2]) / sqr(s[0] - pB);
    if (hasA) a += sA / sqr(s[0] - pA);
    f[0] = s[1] / isc[0];
    f[1] = a / isc[1];
    f[2] = (v - R * s[2]) / L / isc[2];
    f[3] = (-pp * s[3] + (s[0] - xe)) / isc[3];
    return true;
  };
  fm.jac_box = [&, hasA](std::span<const Interval> z, Interval* J) {
    Interval s[4], v, ds;
    phys(z, s);
    drive(s, v, ds);
    const Interval dB = s[0] - pB;
    Interval ax = Interval(-2.0) * cB * sqr(s[2]) / (sqr(dB) * dB);
    if (hasA) ax -= Interval(2.0) * sA / (sqr(s[0] - pA) * (s[0] - pA));
    const Interval ai = Interval(2.0) * cB * s[2] / sqr(dB);
    Interval Jp[16];
    for (auto& x : Jp) x = Interval(0.0);
    Jp[1] = Interval(1.0);
    Jp[4] = ax;
    Jp[6] = ai;
    Jp[8] = ds * (-(sg * k)) / L;
    Jp[10] = -R / L;
    Jp[11] = ds * (-(sg * k * (zz - pp))) / L;
    Jp[12] = Interval(1.0);
    Jp[15] = -pp;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) J[i * 4 + j] = Jp[i * 4 + j] * isc[j] / isc[i];
    return true;
  };
  validated::FlowOptions fo;
  fo.h = 0.25 / std::max(stiffness_, 1.0);
  fo.t_max = 5.0;
  fo.check_every = 4;
  double bound[2] = {ext_->low, ext_->high};
  long pieces = 0;
  double t_enter = 0;
  for (int side = 0; side < 2; ++side) {
    const int dir = side == 0 ? -1 : 1;
    const double room = dir > 0 ? P.x_high_m - P.set_point_m : P.set_point_m - P.x_low_m;
    long used = 0;
    double b = bound[side], w = std::max(1e-6, 0.05 * b);
    while (w >= 1e-6 && b < room && used < max_steps) {
      fo.max_steps = std::min<long>(static_cast<long>(fo.t_max / fo.h) + 1, max_steps - used);
      const double e = std::min(b + w, room);
      const Interval X = dir > 0 ? Interval(b, e) : Interval(-e, -b);
      const double xm = X.mid();
      Vec z0 = Vec::Zero(4);
      z0(0) = xm / sc(0);
      const std::array<Interval, 4> diff = {(X - Interval(xm)) / isc[0] + (Interval(xm) / isc[0] - Interval(z0(0))),
                                            Interval(0.0), Interval(0.0), Interval(0.0)};
      const double r0 = validated::p_norm_upper(P_, diff);
      const auto fr = validated::prove_flow_enters(fm, *cert, c, z0, r0, fo);
      used += std::max<long>(fr.steps, 1);
      if (fr.proven) {
        b = e;
        ++pieces;
        t_enter = std::max(t_enter, fr.t_enter);
        w *= 1.5;
      } else {
        w *= 0.5;
      }
    }
    bound[side] = b;
  }
  std::ostringstream os;
  os.precision(4);
  os << "; extended by validated integration of the nonlinear loop (drive saturation included; RK4 "
        "reference, defect and P-log-norm bounds in outward-rounded interval arithmetic, inside the "
        "valid range on the tube) until inside E_c: low "
     << ext_->low * 1e3 << " -> " << bound[0] * 1e3 << " mm, high " << ext_->high * 1e3 << " -> "
     << bound[1] * 1e3 << " mm (" << pieces << " pieces, entry within " << t_enter << " s)";
  ext_->low = bound[0];
  ext_->high = bound[1];
  ext_->proof += os.str();
  return ext_;
}

}  // namespace roasweep::em
