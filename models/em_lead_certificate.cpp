// The lead-compensated loops' proofs (docs/certificates.md): the converged set
// z^T P z <= level proven decreasing in outward-rounded interval arithmetic, and the
// certified inner interval of ROA' it gives along the line (the norm bound; the cover of
// directions in em_lead_certificate_cover.cpp, the extension by validated integration in
// em_lead_certificate_flow.cpp).
#include "models/em_lead_certificate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "engine/validated.h"

namespace roasweep::em {

namespace proof {

std::array<Interval, 4> unit4(int i) {
  std::array<Interval, 4> e{Interval(0.0), Interval(0.0), Interval(0.0), Interval(0.0)};
  e[i] = Interval(1.0);
  return e;
}

Interval ball_accel(const Plant& P, const Interval& x, const Interval& i) {
  Interval a = Interval(P.s0_m_per_s2) + Interval(P.cB_m3_per_s2_a2) * sqr(i) / sqr(x - Interval(P.pB_m));
  if (P.sA_m3_per_s2 != 0.0) a += Interval(P.sA_m3_per_s2) / sqr(x - Interval(P.pA_m));
  return a;
}

std::pair<Interval, Interval> ball_accel_gradient(const Plant& P, const Interval& x, const Interval& i) {
  const Interval cB(P.cB_m3_per_s2_a2), dB = x - Interval(P.pB_m);
  Interval a1 = Interval(-2.0) * cB * sqr(i) / (sqr(dB) * dB);
  if (P.sA_m3_per_s2 != 0.0) {
    const Interval dA = x - Interval(P.pA_m);
    a1 -= Interval(2.0) * Interval(P.sA_m3_per_s2) / (sqr(dA) * dA);
  }
  return {a1, Interval(2.0) * cB * i / sqr(dB)};
}

IMat lead_jacobian(const Plant& P, const Lead& lead, double sign, const Interval& a1, const Interval& a3) {
  const Interval R(P.resistance_ohm), L(P.inductance_h);
  const Interval k(lead.gain_v_per_m), zz(lead.zero_per_s), pp(lead.pole_per_s), sg(sign);
  IMat M(4, 4);
  M(0, 1) = Interval(1.0);
  M(1, 0) = a1;
  M(1, 2) = a3;
  M(2, 0) = -(sg * k) / L;
  M(2, 2) = -R / L;
  M(2, 3) = -(sg * k * (zz - pp)) / L;
  M(3, 0) = Interval(1.0);
  M(3, 3) = -pp;
  return M;
}

IMat scaled_matrix(const IMat& M, const Vec4& sc) {
  IMat Mz(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) Mz(i, j) = M(i, j) * Interval(sc(j)) / Interval(sc(i));
  return Mz;
}

BoxHalfWidths box_half_widths(const validated::LyapunovCertificate& cert, double c, const Vec4& sc) {
  return {(Interval(cert.bound(cert.in_eta(unit4(0)), c)) * Interval(sc(0))).hi,
          (Interval(cert.bound(cert.in_eta(unit4(2)), c)) * Interval(sc(2))).hi};
}

bool positions_admissible(const Plant& P, const Interval& X) {
  if (!(X.lo > P.x_low_m && X.hi < P.x_high_m)) return false;
  return !((X - Interval(P.pB_m)).contains_zero() ||
           (P.sA_m3_per_s2 != 0.0 && (X - Interval(P.pA_m)).contains_zero()));
}

double remainder_bound(const Plant& P, const Interval& X, const Interval& I, const BoxHalfWidths& w,
                       const Vec4& sc) {
  const Interval cB(P.cB_m3_per_s2_a2), sA(P.sA_m3_per_s2), pA(P.pA_m), pB(P.pB_m);
  const bool hasA = P.sA_m3_per_s2 != 0.0;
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
  const Interval wmax = sqrt(sqr(Interval(w.x) / Interval(sc(0))) + sqr(Interval(w.i) / Interval(sc(2))));
  return (Interval(0.5) * hf * wmax).hi;
}

LevelProver::LevelProver(const LeadLoop& loop, const Lead& lead, const Drive& drive, double sign, const Vec4& sc,
                         const Mat4& Pm, double eps, bool cover)
    : loop_(loop), P_(loop.plant()), drive_(drive), sc_(sc), eps_(eps), cover_(cover) {
  const Plant& P = P_;
  xe_ = Interval(P.set_point_m);
  ie_ = Interval(P.i_e);
  const Interval R(P.resistance_ohm), L(P.inductance_h);
  const Interval k(lead.gain_v_per_m), zz(lead.zero_per_s), pp(lead.pole_per_s), sg(sign);
  // Jacobian at the nominal equilibrium (x_e, 0, i_e, 0) of δ = (δx, δẋ, δi, ξ), in z.
  const auto [a1, a3] = ball_accel_gradient(P, xe_, ie_);
  Mz_ = scaled_matrix(lead_jacobian(P, lead, sign, a1, a3), sc);
  cert_ = validated::prove_lyapunov(Mz_, Pm);
  if (!cert_) return;
  // f at the nominal equilibrium (≈ 0: rounding of i_e and v_e), in z.
  f0_ = {Interval(0.0), ball_accel(P, xe_, ie_) / Interval(sc(1)), (Interval(P.v_e) - R * ie_) / L / Interval(sc(2)),
         Interval(0.0)};
  // rounded down (a floating-point difference could exceed the exact margin by half an ulp)
  v_margin_ = std::min((Interval(drive.v_max_v) - Interval(P.v_e)).lo, (Interval(P.v_e) - Interval(drive.v_min_v)).lo);
  ell_ = {-(sg * k) * Interval(sc(0)), Interval(0.0), Interval(0.0), -(sg * k * (zz - pp)) * Interval(sc(3))};
  m_lo_ = Interval(P.v_e) - Interval(drive.v_min_v);
  m_hi_ = Interval(drive.v_max_v) - Interval(P.v_e);
  ab_ = validated::annulus_bound(*cert_, Mz_, f0_);
}

Interval LevelProver::dead_zone(const Interval& a, const Interval& t) const {
  Interval g(0.0);
  if (std::isfinite(drive_.v_max_v))
    g += Interval(std::max(0.0, (Interval(a.lo) - m_hi_ / Interval(t.lo)).lo),
                  std::max(0.0, (Interval(a.hi) - m_hi_ / Interval(t.hi)).hi));
  if (std::isfinite(drive_.v_min_v))
    g += Interval(std::min(0.0, (Interval(a.lo) + m_lo_ / Interval(t.hi)).lo),
                  std::min(0.0, (Interval(a.hi) + m_lo_ / Interval(t.lo)).hi));
  return g;
}

bool LevelProver::remainder(std::span<const Interval> y, const Interval& t, Interval* r) const {
  const Plant& P = P_;
  const Interval cB(P.cB_m3_per_s2_a2), sA(P.sA_m3_per_s2), pA(P.pA_m), pB(P.pB_m);
  const bool hasA = P.sA_m3_per_s2 != 0.0;
  const Interval seg(0.0, t.hi);
  const Interval dx = Interval(sc_(0)) * y[0], di = Interval(sc_(2)) * y[2];
  const Interval X = xe_ + seg * dx, I = ie_ + seg * di;
  const Interval dB = X - pB;
  if (dB.contains_zero() || (hasA && (X - pA).contains_zero())) return false;
  Interval hxx = Interval(6.0) * cB * sqr(I) / sqr(sqr(dB));
  if (hasA) hxx += Interval(6.0) * sA / sqr(sqr(X - pA));
  const Interval hxi = Interval(-4.0) * cB * I / (sqr(dB) * dB);
  const Interval hii = Interval(2.0) * cB / sqr(dB);
  const Interval form = hxx * sqr(dx) + Interval(2.0) * hxi * dx * di + hii * sqr(di);
  r[0] = r[2] = r[3] = Interval(0.0);
  r[1] = t * Interval(0.5) * form / Interval(sc_(1));
  if (saturating_) {
    if (!(t.lo > 0)) return false;
    Interval a(0.0);  // δv/t = ℓ·y on the linear drive
    for (int k = 0; k < 4; ++k) a += ell_[k] * y[k];
    r[2] = -dead_zone(a, t) / (Interval(P.inductance_h) * Interval(sc_(2)));
  }
  return true;
}

bool LevelProver::operator()(double c) {
  if (!cert_ || !(c >= eps_) || !(eps_ > 0)) return false;
  const Plant& P = P_;
  const BoxHalfWidths w = box_half_widths(*cert_, c, sc_);
  const Interval X = xe_ + Interval(-w.x, w.x);
  const Interval I = ie_ + Interval(-w.i, w.i);
  if (!positions_admissible(P, X)) return false;
  saturating_ = limited() && !(cert_->bound(cert_->in_eta(ell_), c) < v_margin_);
  if (saturating_ && !cover_) return false;
  // first the cheap norm bound (drive unsaturated on E_c): |r_v| ≤ K_1 |z| from the Hessian
  // of the ball acceleration on the box
  const double K[4] = {0.0, remainder_bound(P, X, I, w, sc_), 0.0, 0.0};
  if (!saturating_ && ab_ && ab_->decreasing(eps_, K)) return true;
  if (!cover_ || !(c > eps_)) return false;
  // then the cover of directions; V̇ at sample points (floating point) only to stop early
  const auto cr = validated::prove_model_annulus<4>(
      *cert_, Mz_, f0_, eps_, c,
      [this](std::span<const Interval> y, const Interval& t, Interval* r) { return remainder(y, t, r); }, sc_,
      [this](const double* z, double* s) {
        s[0] = P_.set_point_m + z[0] * sc_(0), s[1] = z[1] * sc_(1), s[2] = P_.i_e + z[2] * sc_(2),
        s[3] = z[3] * sc_(3);
      },
      [this](const double* s, double* f) { loop_.rhs(s, f); });
  pieces += cr.tested;
  ++covers;
  return cr.proven;
}

}  // namespace proof

bool LeadLoop::prove_converged_set(double level) const {
  if (!(level > 0) || !std::isfinite(level)) return false;
  const Plant& P = plant_;
  const Interval xe(P.set_point_m), ie(P.i_e), pA(P.pA_m), pB(P.pB_m), R(P.resistance_ohm), ve(P.v_e);
  const Interval k(lead_.gain_v_per_m), zz(lead_.zero_per_s), pp(lead_.pole_per_s), sg(sign_);
  const bool hasA = P.sA_m3_per_s2 != 0.0;
  // Equilibria: ξ = δx/p, v = R i with v = v_e − sign k (δx + (z − p)ξ) = v_e − sign k (z/p) δx
  // (unsaturated), ẍ = 0: one equation g(δx) = accel(x_e + δx, i(δx)) = 0 in δx.
  const Interval kzp = sg * k * zz / pp;
  auto current = [&](const Interval& dx) { return (ve - kzp * dx) / R; };
  auto g = [&](const Interval& dx) { return proof::ball_accel(P, xe + dx, current(dx)); };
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
  const Interval Xs = xe + DX;
  const auto [a1, a3] = proof::ball_accel_gradient(P, Xs, I_eq);
  const validated::IMat Mz = proof::scaled_matrix(proof::lead_jacobian(P, lead_, sign_, a1, a3), sc);
  const auto cert = validated::prove_lyapunov(Mz, P_);
  if (!cert) return false;
  // c* = (√level + √V(z*))², V(z*) over the box of z*
  const validated::IMat IP(cert->P);
  const Interval vz = validated::quad_form(IP, zs, zs);
  const Interval vzp(std::max(0.0, vz.lo), vz.hi);
  const double cs = sqr(sqrt(Interval(level)) + sqrt(vzp)).hi;
  // Box of E* in physical units: z* ± the extent of {(z − z*)ᵀP(z − z*) ≤ c*} along each axis
  const proof::BoxHalfWidths w = proof::box_half_widths(*cert, cs, sc);
  const Interval X = Xs + Interval(-w.x, w.x);
  const Interval I = I_eq + Interval(-w.i, w.i);
  if (!proof::positions_admissible(P, X)) return false;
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
  const double K[4] = {0.0, proof::remainder_bound(P, X, I, w, sc), 0.0, 0.0};
  const std::array<Interval, 4> f0 = {Interval(0.0), Interval(0.0), Interval(0.0), Interval(0.0)};
  const auto ab = validated::annulus_bound(*cert, Mz, f0);  // f(z*) = 0 exactly
  return ab && ab->decreasing(cs, K);
}

bool LeadLoop::prove_converged_set_cover(double level) const {
  if (!(norm_level_ > 0) || !(level >= norm_level_) || !std::isfinite(level)) return false;
  if (!prove_converged_set(norm_level_)) return false;
  proof::LevelProver prove(*this, lead_, drive_, sign_, scale_, P_, norm_level_, true);
  return prove(level);
}

bool LeadLoop::prove_certified_level(double c) const {
  if (!(level_ > 0)) return false;
  proof::LevelProver prove(*this, lead_, drive_, sign_, scale_, P_, level_, true);
  return prove(c);
}

std::optional<CertifiedInterval> LeadLoop::certified_interval() const {
  std::call_once(cert_once_, [this] {
    if (!(level_ > 0)) return;
    const Plant& P = plant_;
    const Vec4 sc = scale_;
    // Certificate coordinates: the converged-set certificate's own, z = S⁻¹δ with S =
    // scale_ and V = zᵀP_z (ÃᵀP_ + P_Ã = −I): its sublevel set {V ≤ level_} is the
    // converged set, so eps = level_. V̇ < 0 by the norm bound only (the cover of
    // directions and a designed P: certified_interval_cover).
    proof::LevelProver prove(*this, lead_, drive_, sign_, sc, P_, level_, false);
    const auto& cert = prove.cert();
    if (!cert) return;
    // Upper end of the search: the level where the box reaches the nearer range bound.
    const double bx1 = cert->bound(cert->in_eta(proof::unit4(0)), 1.0) * sc(0);
    const double room = std::min(P.set_point_m - P.x_low_m, P.x_high_m - P.set_point_m);
    const double c_max = (room / bx1) * (room / bx1);
    const auto lvl = validated::largest_proven_level([&](double c) { return prove(c); }, c_max, 4e-3, 80);
    CertifiedInterval ci;
    if (lvl && lvl->level >= level_) {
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
       << (prove.limited() ? ", drive unsaturated" : "")
       << ", proven in outward-rounded interval arithmetic";
    ci.proof = os.str();
    cert_ = ci;
  });
  return cert_;
}

}  // namespace roasweep::em
