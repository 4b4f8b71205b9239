// The lead-compensated loops' proofs (docs/certificates.md): the converged set
// z^T P z <= level proven decreasing in outward-rounded interval arithmetic, the certified
// inner interval of ROA' it gives along the line, and its extension by validated
// integration (engine/validated_flow.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <sstream>
#include <utility>

#include "engine/care.h"
#include "engine/interval.h"
#include "engine/text.h"
#include "engine/validated.h"
#include "engine/validated_annulus_cover.h"
#include "engine/validated_flow.h"
#include "models/em_lead.h"

namespace roasweep::em {

namespace {

using validated::IMat;

std::array<Interval, 4> unit4(int i) {
  std::array<Interval, 4> e{Interval(0.0), Interval(0.0), Interval(0.0), Interval(0.0)};
  e[i] = Interval(1.0);
  return e;
}

// ẍ = s0 + sA/(x − pA)² + cB i²/(x − pB)² over intervals of x, i.
Interval ball_accel(const Plant& P, const Interval& x, const Interval& i) {
  Interval a = Interval(P.s0_m_per_s2) + Interval(P.cB_m3_per_s2_a2) * sqr(i) / sqr(x - Interval(P.pB_m));
  if (P.sA_m3_per_s2 != 0.0) a += Interval(P.sA_m3_per_s2) / sqr(x - Interval(P.pA_m));
  return a;
}

// Its gradient (a1, a3) = (∂ẍ/∂x, ∂ẍ/∂i) over intervals of x, i.
std::pair<Interval, Interval> ball_accel_gradient(const Plant& P, const Interval& x, const Interval& i) {
  const Interval cB(P.cB_m3_per_s2_a2), dB = x - Interval(P.pB_m);
  Interval a1 = Interval(-2.0) * cB * sqr(i) / (sqr(dB) * dB);
  if (P.sA_m3_per_s2 != 0.0) {
    const Interval dA = x - Interval(P.pA_m);
    a1 -= Interval(2.0) * Interval(P.sA_m3_per_s2) / (sqr(dA) * dA);
  }
  return {a1, Interval(2.0) * cB * i / sqr(dB)};
}

// The loop's Jacobian in δ = (δx, δẋ, δi, ξ) with a1 = ∂ẍ/∂x, a3 = ∂ẍ/∂i given.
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

// M in the certificates' coordinates z = S⁻¹δ (S = diag(sc)): Mz = S⁻¹ M S.
IMat scaled_matrix(const IMat& M, const Vec4& sc) {
  IMat Mz(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) Mz(i, j) = M(i, j) * Interval(sc(j)) / Interval(sc(i));
  return Mz;
}

// Half-widths along x and i, in physical units and rounded up, of the box of an ellipsoid
// {(z − z0)ᵀP(z − z0) ≤ c} of the certificate.
struct BoxHalfWidths {
  double x = 0.0, i = 0.0;
};
BoxHalfWidths box_half_widths(const validated::LyapunovCertificate& cert, double c, const Vec4& sc) {
  return {(Interval(cert.bound(cert.in_eta(unit4(0)), c)) * Interval(sc(0))).hi,
          (Interval(cert.bound(cert.in_eta(unit4(2)), c)) * Interval(sc(2))).hi};
}

// The ball positions X lie inside the valid range, away from the coils' singular points.
bool positions_admissible(const Plant& P, const Interval& X) {
  if (!(X.lo > P.x_low_m && X.hi < P.x_high_m)) return false;
  return !((X - Interval(P.pB_m)).contains_zero() ||
           (P.sA_m3_per_s2 != 0.0 && (X - Interval(P.pA_m)).contains_zero()));
}

// K_1 of |r_1| ≤ K_1 |z − z0|, the remainder of ẍ/S_1 about the centre z0 of a box X × I
// of half-widths w in (x, i): |r| ≤ ½ (w_x, w_i)ᵀ |H| (w_x, w_i) ≤ ½ ‖H‖_F w_max |z − z0|,
// H the Hessian of the ball acceleration over the box (xx 6sA/(x−pA)⁴ + 6cB i²/(x−pB)⁴,
// xi −4cB i/(x−pB)³, ii 2cB/(x−pB)²), w = (z1, z3) and w_max its largest norm on the
// ellipsoid (only x and i enter the ball acceleration).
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
    return true;
  }

 private:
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
  auto g = [&](const Interval& dx) { return ball_accel(P, xe + dx, current(dx)); };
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
  const auto [a1, a3] = ball_accel_gradient(P, Xs, I_eq);
  const IMat Mz = scaled_matrix(lead_jacobian(P, lead_, sign_, a1, a3), sc);
  const auto cert = validated::prove_lyapunov(Mz, P_);
  if (!cert) return false;
  // c* = (√level + √V(z*))², V(z*) over the box of z*
  const IMat IP(cert->P);
  const Interval vz = validated::quad_form(IP, zs, zs);
  const Interval vzp(std::max(0.0, vz.lo), vz.hi);
  const double cs = sqr(sqrt(Interval(level)) + sqrt(vzp)).hi;
  // Box of E* in physical units: z* ± the extent of {(z − z*)ᵀP(z − z*) ≤ c*} along each axis
  const BoxHalfWidths w = box_half_widths(*cert, cs, sc);
  const Interval X = Xs + Interval(-w.x, w.x);
  const Interval I = I_eq + Interval(-w.i, w.i);
  if (!positions_admissible(P, X)) return false;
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
  const double K[4] = {0.0, remainder_bound(P, X, I, w, sc), 0.0, 0.0};
  const std::array<Interval, 4> f0 = {Interval(0.0), Interval(0.0), Interval(0.0), Interval(0.0)};
  const auto ab = validated::annulus_bound(*cert, Mz, f0);  // f(z*) = 0 exactly
  return ab && ab->decreasing(cs, K);
}

namespace {

// The certified level's proof for one Lyapunov matrix (docs/models.md §5): V = zᵀPz in the
// converged set's scaled coordinates, eps the inner level ({V ≤ eps} inside the converged
// set). prove(c): E_c inside the valid range, away from the coils, the linear drive voltage
// within its limits, and V̇ < 0 on {eps ≤ V ≤ c}: first by the norm bound
// (validated::annulus_bound), then by the cover of directions
// (validated::prove_annulus_decrease).
class LevelProver {
 public:
  LevelProver(const LeadLoop& loop, const Lead& lead, const Drive& drive, double sign, const Vec4& sc,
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
    // rounded down (the old floating-point difference could exceed the exact margin by half an ulp)
    v_margin_ = std::min((Interval(drive.v_max_v) - Interval(P.v_e)).lo, (Interval(P.v_e) - Interval(drive.v_min_v)).lo);
    ell_ = {-(sg * k) * Interval(sc(0)), Interval(0.0), Interval(0.0), -(sg * k * (zz - pp)) * Interval(sc(3))};
    ab_ = validated::annulus_bound(*cert_, Mz_, f0_);
  }
  const std::optional<validated::LyapunovCertificate>& cert() const { return cert_; }
  bool limited() const { return std::isfinite(v_margin_); }
  long pieces = 0;  // pieces tested by the covers so far
  int covers = 0;   // covers run

  // The remainder of ẍ/S_1 along a ray from the nominal equilibrium: for z = t y,
  // R_1(t y)/t = t ½ δᵀHδ/S_1 with δ = (S_0 y_0, S_2 y_2) and H the Hessian of the ball
  // acceleration enclosed over the hull of the segments from 0 (x, i in the box of the cone
  // piece); the other components are linear (the drive unsaturated on E_c, checked first).
  bool remainder(std::span<const Interval> y, const Interval& t, Interval* r) const {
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
    return true;
  }

  bool operator()(double c) {
    if (!cert_ || !(c >= eps_) || !(eps_ > 0)) return false;
    const Plant& P = P_;
    const BoxHalfWidths w = box_half_widths(*cert_, c, sc_);
    const Interval X = xe_ + Interval(-w.x, w.x);
    const Interval I = ie_ + Interval(-w.i, w.i);
    if (!positions_admissible(P, X)) return false;
    if (limited() && !(cert_->bound(cert_->in_eta(ell_), c) < v_margin_)) return false;
    // first the cheap norm bound: |r_v| ≤ K_1 |z| from the Hessian of the ball acceleration on the box
    const double K[4] = {0.0, remainder_bound(P, X, I, w, sc_), 0.0, 0.0};
    if (ab_ && ab_->decreasing(eps_, K)) return true;
    if (!cover_ || !(c > eps_)) return false;
    // then the cover of directions; V̇ at sample points (floating point) only to stop early
    const validated::PointDerivative vdot = [this](const double* z) {
      const double s[4] = {P_.set_point_m + z[0] * sc_(0), z[1] * sc_(1), P_.i_e + z[2] * sc_(2), z[3] * sc_(3)};
      double f[4];
      loop_.rhs(s, f);
      const Vec4 zz = Eigen::Map<const Vec4>(z), fz = Eigen::Map<const Vec4>(f).cwiseQuotient(sc_);
      return 2.0 * zz.dot(cert_->P * fz);
    };
    const auto cr = validated::prove_annulus_decrease(
        *cert_, Mz_, f0_, eps_, c,
        [this](std::span<const Interval> y, const Interval& t, Interval* r) { return remainder(y, t, r); }, {},
        vdot);
    pieces += cr.tested;
    ++covers;
    return cr.proven;
  }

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
  std::optional<validated::AnnulusBound> ab_;
};

// The design step of a Lyapunov matrix for the certified level (floating point, never a
// proof): candidates P solving (Ã + αI)ᵀP + P(Ã + αI) = −W for a few decay rates α and
// diagonal weights W, each scored by the extent along the line, S_0 √(c/P_00), of its
// largest level c at which V̇ < 0 at sampled points of the boundary of E_c (rays through a
// lattice of the cube's faces in the whitened coordinates) and E_c keeps within the valid
// range and the drive's limits. The best candidate is then proven (LevelProver).
struct Candidate {
  Mat4 P;
  double level = 0.0;   // sampled estimate
  double extent = 0.0;  // S_0 √(level/P_00)
};

Candidate sampled_candidate(const LeadLoop& loop, const Vec4& sc, const Mat4& P, double c_lo, double room,
                            const Eigen::Matrix<double, 1, 4>& ell_t, double v_margin) {
  Candidate cand;
  cand.P = P;
  const Eigen::LLT<Mat4> llt(P);
  if (llt.info() != Eigen::Success) return cand;
  const Mat4 T = Mat4(llt.matrixL()).inverse().transpose();
  const Mat4 Pinv = P.inverse();
  const double bx = sc(0) * std::sqrt(Pinv(0, 0));  // extent along x of E_1
  double best = (room / bx) * (room / bx);
  if (std::isfinite(v_margin)) best = std::min(best, v_margin * v_margin / (ell_t * Pinv * ell_t.transpose())(0, 0));
  const Plant& pl = loop.plant();
  auto vdot = [&](const Vec4& z) {
    const double s[4] = {pl.set_point_m + z(0) * sc(0), z(1) * sc(1), pl.i_e + z(2) * sc(2), z(3) * sc(3)};
    double f[4];
    loop.rhs(s, f);
    return 2.0 * z.dot(P * Eigen::Map<const Vec4>(f).cwiseQuotient(sc));
  };
  constexpr int kGrid = 5;
  for (int face = 0; face < 8 && best > c_lo; ++face)
    for (int a = 0; a < kGrid * kGrid * kGrid; ++a) {
      Vec4 u;
      int rest = a;
      for (int i = 0, j = 0; i < 4; ++i) {
        if (i == face / 2) {
          u(i) = face % 2 ? -1.0 : 1.0;
          continue;
        }
        u(i) = -1.0 + 2.0 * (rest % kGrid) / (kGrid - 1);
        rest /= kGrid;
        ++j;
      }
      Vec4 y = T * u;
      y /= std::sqrt(y.dot(P * y));  // V(y) = 1
      for (double c = c_lo; c < best; c *= 1.2)
        if (!(vdot(std::sqrt(c) * y) < 0)) {
          best = c / 1.2;
          break;
        }
    }
  cand.level = best;
  cand.extent = sc(0) * std::sqrt(std::max(best, 0.0) / P(0, 0));
  return cand;
}

}  // namespace

bool LeadLoop::prove_certified_level(double c) const {
  if (!(level_ > 0)) return false;
  LevelProver prove(*this, lead_, drive_, sign_, scale_, P_, level_, true);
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
    LevelProver prove(*this, lead_, drive_, sign_, sc, P_, level_, false);
    const auto& cert = prove.cert();
    if (!cert) return;
    // Upper end of the search: the level where the box reaches the nearer range bound.
    const double bx1 = cert->bound(cert->in_eta(unit4(0)), 1.0) * sc(0);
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

std::optional<CertifiedInterval> LeadLoop::certified_interval_cover(long extend_steps) const {
  std::call_once(cover_once_, [this] {
    if (!(level_ > 0)) return;
    const Plant& P = plant_;
    const Vec4 sc = scale_;
    // The design step: candidate Lyapunov matrices scored by sampling (sampled_candidate);
    // the converged set's own P_ (ÃᵀP_ + P_Ã = −I) is the first.
    const Mat4 S = sc.asDiagonal();
    const Mat4 At = sc.cwiseInverse().asDiagonal() * closed_loop_matrix() * S;
    const double sigma = -At.eigenvalues().real().maxCoeff();
    const double room = std::min(P.set_point_m - P.x_low_m, P.x_high_m - P.set_point_m);
    Eigen::Matrix<double, 1, 4> ell;  // δv = ell · δ (unsaturated)
    ell << -sign_ * lead_.gain_v_per_m, 0, 0, -sign_ * lead_.gain_v_per_m * (lead_.zero_per_s - lead_.pole_per_s);
    const Eigen::Matrix<double, 1, 4> ell_t = ell * S;
    const double v_margin = std::min(drive_.v_max_v - P.v_e, P.v_e - drive_.v_min_v);
    std::vector<Candidate> cands{sampled_candidate(*this, sc, P_, level_, room, ell_t, v_margin)};
    for (double alpha : {0.0, 0.5, 0.8})
      for (const Vec4& w : {Vec4(1, 1, 1, 1), Vec4(1, 1, 0.01, 1), Vec4(1, 1, 100, 1), Vec4(100, 1, 1, 1),
                           Vec4(1, 100, 1, 1), Vec4(1, 1, 1, 100), Vec4(0.01, 1, 1, 1)}) {
        if (alpha == 0.0 && w == Vec4(1, 1, 1, 1)) continue;  // P_ itself
        Mat4 Pc = lyapunov(At + alpha * sigma * Mat4::Identity(), Mat4(w.asDiagonal()));
        Pc = 0.5 * (Pc + Pc.transpose());
        Pc /= Pc.norm();
        if (!Pc.allFinite()) continue;
        cands.push_back(sampled_candidate(*this, sc, Pc, 1e-2 * level_, room, ell_t, v_margin));
      }
    // the candidates' inner levels: {zᵀP_c z ≤ eps_c} inside the converged set {zᵀP_z ≤ level_}
    // when P_c − μ P_ ⪰ 0 (proven) and eps_c = μ level_
    auto inner_level = [&](const Mat4& Pc) {
      const Eigen::GeneralizedSelfAdjointEigenSolver<Mat4> ges(Pc, P_);
      const double mu = 0.999 * ges.eigenvalues().minCoeff();
      if (!(mu > 0)) return 0.0;
      // P_c − μ (P_ + P_ᵀ)/2 (the exact symmetric part of P_: V's form) in interval arithmetic
      IMat D(4, 4);
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
          D(i, j) = Interval(Pc(i, j)) - Interval(mu) * (Interval(P_(i, j)) + Interval(P_(j, i))) * Interval(0.5);
      if (!validated::prove_positive_definite(D)) return 0.0;
      return (Interval(mu) * Interval(level_)).lo;
    };
    std::stable_sort(cands.begin() + 1, cands.end(),
                     [](const Candidate& a, const Candidate& b) { return a.extent > b.extent; });
    CertifiedInterval ci;
    long pieces = 0;
    int covers = 0;
    bool limited = false;
    double best_d = 0.0;
    const char* which = "";
    // the best sampled candidate, then (if it proves less) the converged set's own P_
    const std::vector<const Candidate*> order = cands.size() > 1 && cands[1].extent > cands[0].extent
                                                    ? std::vector<const Candidate*>{&cands[1], &cands[0]}
                                                    : std::vector<const Candidate*>{&cands[0]};
    for (const Candidate* cand : order) {
      const bool own = cand == &cands.front();
      const double eps = own ? level_ : inner_level(cand->P);
      if (!(eps > 0)) continue;
      const double d_est = cand->extent;
      if (d_est <= best_d) continue;
      LevelProver prove(*this, lead_, drive_, sign_, sc, cand->P, eps, true);
      const auto& cert = prove.cert();
      if (!cert) continue;
      // from the sampled level (or, for P_, the level where E_c reaches the nearer range bound)
      const double bx1 = cert->bound(cert->in_eta(unit4(0)), 1.0) * sc(0);
      const double c_max = own ? (room / bx1) * (room / bx1) : cand->level;
      const auto lvl = validated::largest_proven_level([&](double c) { return prove(c); }, c_max, 1e-2, 80);
      pieces += prove.pieces;
      covers += prove.covers;
      limited = prove.limited();
      if (lvl && lvl->level >= eps) {
        // V(d e1) = P11 (d/S1)² ≤ c
        const double d = (Interval(sc(0)) * sqrt(Interval(lvl->level) / Interval(cert->P(0, 0)))).lo;
        if (d > best_d) {
          best_d = d;
          ci.low = ci.high = std::max(0.0, d);
          ci.level_low = ci.level_high = lvl->level;
          cover_P_ = cert->P;
          which = own ? "the converged-set certificate's P (M^T P + P M = -I in scaled coordinates)"
                      : "P of (M + a I)^T P + P (M + a I) = -W (a design chosen by sampling; its inner level "
                        "eps = mu level with P - mu P_conv >= 0 proven)";
        }
      }
    }
    std::ostringstream os;
    os << "x0 e1 in E_c = {z^T P z <= c}, " << which
       << ", proven Lyapunov for the linearisation; V' < 0 on {eps <= V <= c} for the "
          "ODE of the plant and lead compensator with the stored parameters (f = f(0) + M z + R(z), R the "
          "ball acceleration's Taylor remainder, its Hessian enclosed on the segments from the "
          "equilibrium), by the norm bound or a cover of directions z = t T u (u on the faces of the cube, "
          "t in [t_eps, t_c]: centred form of the quadratic part, exact ranges of the linear forms; "
       << pieces << " pieces in " << covers
       << " covers); {V <= eps} inside the converged set, E_c inside the valid range away from the coils"
       << (limited ? ", drive unsaturated" : "") << ", proven in outward-rounded interval arithmetic";
    ci.proof = os.str();
    cover_ = ci;
  });
  if (!cover_ || extend_steps <= 0) return cover_;
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (cover_ext_steps_ != extend_steps) {
    cover_ext_steps_ = extend_steps;
    cover_ext_ = extend(*cover_, cover_P_, extend_steps);
  }
  return cover_ext_;
}

std::optional<CertifiedInterval> LeadLoop::certified_interval_extended(long max_steps) const {
  const auto base = certified_interval();
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (ext_steps_ == max_steps) return ext_;
  ext_steps_ = max_steps;
  ext_ = base ? extend(*base, P_, max_steps) : base;
  return ext_;
}

std::optional<CertifiedInterval> LeadLoop::extend(const CertifiedInterval& base, const Mat4& cert_P,
                                                  long max_steps) const {
  std::optional<CertifiedInterval> ext = base;
  if (!(ext->level_low > 0) || max_steps <= 0) return ext;
  const Plant& P = plant_;
  const Vec4 sc = scale_;
  const Interval isc[4] = {Interval(sc(0)), Interval(sc(1)), Interval(sc(2)), Interval(sc(3))};
  // the Lyapunov certificate of E_c (as in certified_interval)
  IMat Mz(4, 4);
  {
    const Mat4 A = closed_loop_matrix();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) Mz(i, j) = Interval(A(i, j) * sc(j) / sc(i));
  }
  const auto cert = validated::prove_lyapunov(Mz, cert_P);  // only T, g are used (extents)
  if (!cert) return ext;
  const double c = ext->level_low;
  validated::FlowModel fm;
  fm.n = 4;
  fm.f_point = [this, sc](const double* z, double* f) {
    const double s[4] = {plant_.set_point_m + z[0] * sc(0), z[1] * sc(1), plant_.i_e + z[2] * sc(2), z[3] * sc(3)};
    double ds[4];
    rhs(s, ds);
    for (int i = 0; i < 4; ++i) f[i] = ds[i] / sc(i);
  };
  const auto box = std::make_shared<const BoxModel>(P, lead_, drive_, sign_, sc);
  fm.admissible = [box](std::span<const Interval> z) { return box->admissible(z); };
  fm.f_box = [box](std::span<const Interval> z, Interval* f) { return box->f(z, f); };
  fm.jac_box = [box](std::span<const Interval> z, Interval* J) { return box->jacobian(z, J); };
  validated::FlowOptions fo;
  fo.h = 0.25 / std::max(stiffness_, 1.0);
  fo.t_max = 5.0;
  fo.check_every = 4;
  double bound[2] = {ext->low, ext->high};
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
      const double r0 = validated::p_norm_upper(cert_P, diff);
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
     << ext->low * 1e3 << " -> " << bound[0] * 1e3 << " mm, high " << ext->high * 1e3 << " -> "
     << bound[1] * 1e3 << " mm (" << pieces << " pieces, entry within " << t_enter << " s)";
  ext->low = bound[0];
  ext->high = bound[1];
  ext->proof += os.str();
  return ext;
}

}  // namespace roasweep::em
