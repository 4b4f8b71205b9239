// The plain-LQR loop's proofs (controller `lqr`, docs/certificates.md, docs/models.md §5):
// its converged set z^T P z <= level proven to lie in the basin of an enclosed equilibrium,
// and the certified inner interval of ROA' from an annulus {level <= V <= c} on which V̇ < 0
// is proven, by the norm bound (default) or the cover of directions (`certify_cover`).
// Everything that decides a proof is outward-rounded interval arithmetic (engine/interval.h)
// on the ODE (26a)–(26c) of seed 003 with the stored parameters, R_L of (21b) and k_x/m
// taken as exact real numbers, the gain K, u_e, i_e and x_e as the doubles the loop uses.
//
// In δ = (δx, v, δi) and z = S⁻¹δ (S = scale_), with c = L0 f f′/m of (25), L = L1 + L0 f²,
// q = 1/L, e = 2mc/L and λ = k_a u − R_L i (linear in δ while the drive is unsaturated):
//   v̇    = c(x) i² − g − (k_x/m) v|v|        (26b)
//   di/dt = q(x) λ(δ) − e(x) v i              (26c)
// The remainders of both about a point (x*, 0, i*) are bounded with c, c′, c″ (the Hessian
// of c i²), q′ = (1/L)′ and e′ = (2mc/L)′ on the box of the sublevel set.
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "engine/interval.h"
#include "engine/validated.h"
#include "engine/validated_annulus_cover.h"
#include "models/ce152.h"
#include "models/ce152_lqr_bounds.h"

namespace roasweep::ce152 {

namespace {

using validated::IMat;
using I3 = std::array<Interval, 3>;

I3 unit3(int i) {
  I3 e{Interval(0.0), Interval(0.0), Interval(0.0)};
  e[i] = Interval(1.0);
  return e;
}

using lqr_bounds::Consts;
using lqr_bounds::XBounds;
using lqr_bounds::consts_of;
using lqr_bounds::x_bounds;

// The Jacobian in z at a point (x*, 0, i*) where λ = 0 (the equilibrium, or its nominal value
// with the rounding of λ(0) left to f(0)): rows ẋ = v; v̇: (c′ i², 0, 2c i); di/dt:
// q ∂λ/∂δ − e i e₂.
IMat jacobian_z(const Consts& k, const XBounds& xb, const Interval& i, const Vec3& sc) {
  IMat M(3, 3);
  M(0, 1) = Interval(1.0);
  M(1, 0) = xb.c[1] * sqr(i);
  M(1, 2) = Interval(2.0) * xb.c[0] * i;
  for (int j = 0; j < 3; ++j) M(2, j) = xb.q * k.lam[j];
  M(2, 1) -= xb.e * i;
  IMat Mz(3, 3);
  for (int r = 0; r < 3; ++r)
    for (int j = 0; j < 3; ++j) Mz(r, j) = M(r, j) * Interval(sc(j)) / Interval(sc(r));
  return Mz;
}

// Norm-bound constants K_k of |r_k| ≤ K_k |z − z*| on a set whose box about z* has
// half-widths W (in z) and physical ranges X (x) and I (i), r the remainders of v̇ and di/dt
// (in z) about z* = (x*, 0, i*) with λ(z*) = lam0 (0 at the equilibrium):
//   v̇: ½ wᵀHw + (k_x/m) v|v|, H the Hessian of c(x) i² in w = (δx, δi) (c″i², 2c′i, 2c):
//      ≤ (½ ‖H_s‖_F |w|_max + κ S_2² W_2) |z − z*|;
//   di/dt: (q − q*) lam0 + (q − q*) ∂λ·δ − v((e − e*) i + e* δi):
//      ≤ (Q1 S_1 |lam0| + Q1 S_1 W_1 |∂λ S| + S_2 (E1 S_1 W_1 I_max + E0 S_3 W_3)) |z − z*|,
// Q1, E1, E0 the sups of |q′|, |e′|, |e| over X.
std::array<double, 3> remainder_constants(const Consts& k, const XBounds& xb, const Interval& I, const double W[3],
                                          const Vec3& sc, const Interval& lam0) {
  const Interval s1(sc(0)), s2(sc(1)), s3(sc(2));
  const Interval hxx = Interval(xb.c[2].mag()) * sqr(Interval(I.mag())) * sqr(s1);
  const Interval hxi = Interval(2.0) * Interval(xb.c[1].mag()) * Interval(I.mag()) * s1 * s3;
  const Interval hii = Interval(2.0) * Interval(xb.c[0].mag()) * sqr(s3);
  const Interval hf = sqrt(sqr(hxx) + Interval(2.0) * sqr(hxi) + sqr(hii));
  const Interval wmax = sqrt(sqr(Interval(W[0])) + sqr(Interval(W[2])));
  const Interval K1 = (Interval(0.5) * hf * wmax + k.kappa * sqr(s2) * Interval(W[1])) / s2;
  Interval lamS2(0.0);
  for (int j = 0; j < 3; ++j) lamS2 += sqr(k.lam[j] * Interval(sc(j)));
  const Interval Q1(xb.dq.mag()), E1(xb.de.mag()), E0(xb.e.mag());
  const Interval K2 = (Q1 * s1 * Interval(lam0.mag()) + Q1 * s1 * Interval(W[0]) * sqrt(lamS2) +
                       s2 * (E1 * s1 * Interval(W[0]) * Interval(I.mag()) + E0 * s3 * Interval(W[2]))) /
                      s3;
  return {0.0, K1.hi, K2.hi};
}

}  // namespace

bool LqrLoop::prove_converged_set(double level) const {
  if (!(level > 0) || !std::isfinite(level)) return false;
  const Params& p = plant_.p;
  const Consts k = consts_of(plant_, K_);
  // Equilibria: v = 0, k_a u = R_L i (di/dt = 0) with u = u_e − K1 δx − K3 (i − i_e), so
  // i(δx) = k_a (u_e + K3 i_e − K1 δx)/(R_L + k_a K3), and c(x_e + δx) i(δx)² = g: a root of
  // h(δx) = c(x_e + δx) i(δx)² − g, enclosed by a sign change of h.
  const Interval den = k.RL + k.ka * k.K[2];
  if (den.contains_zero()) return false;
  auto current = [&](const Interval& dx) { return k.ka * (k.ue + k.K[2] * k.ie - k.K[0] * dx) / den; };
  auto h = [&](const Interval& dx) { return x_bounds(p, k, k.xe + dx).c[0] * sqr(current(dx)) - k.g; };
  double beta = 0.0;
  for (double b = 1e-15; b < 1e-6; b *= 4) {
    const Interval hl = h(Interval(-b)), hh = h(Interval(b));
    if ((hl.hi < 0 && hh.lo > 0) || (hl.lo > 0 && hh.hi < 0)) {
      beta = b;
      break;
    }
  }
  if (!(beta > 0)) return false;
  const Interval DX(-beta, beta), Xs = k.xe + DX, Is = current(DX);
  const Vec3 sc = scale_;
  // z* enclosed; the Jacobian at z* (λ(z*) = 0 there) enclosed over that box
  const I3 zs = {DX / Interval(sc(0)), Interval(0.0), (Is - k.ie) / Interval(sc(2))};
  const IMat Mz = jacobian_z(k, x_bounds(p, k, Xs), Is, sc);
  const auto cert = validated::prove_lyapunov(Mz, P_);
  if (!cert) return false;
  // E* = {(z − z*)ᵀP(z − z*) ≤ c*} ⊇ {V ≤ level} with c* = (√level + √V(z*))²
  const Interval vz = validated::quad_form(IMat(cert->P), zs, zs);
  const double cs = sqr(sqrt(Interval(level)) + sqrt(Interval(std::max(0.0, vz.lo), vz.hi))).hi;
  double W[3];
  for (int j = 0; j < 3; ++j) W[j] = cert->bound(cert->in_eta(unit3(j)), cs);
  const Interval X = Xs + Interval(sc(0)) * Interval(-W[0], W[0]);
  const Interval I = Is + Interval(sc(2)) * Interval(-W[2], W[2]);
  // inside the device range (no stop event) and the seed's model (i > 0)
  if (!(X.lo > p.x_min_m && X.hi < 0.0 && I.lo > 0.0)) return false;
  // drive unsaturated: u = u* − K S (z − z*), u* = u_e − K1 δx* − K3 δi*
  if (std::isfinite(p.u_min_v) || std::isfinite(p.u_max_v)) {
    const I3 ks = {k.K[0] * Interval(sc(0)), k.K[1] * Interval(sc(1)), k.K[2] * Interval(sc(2))};
    const double b = cert->bound(cert->in_eta(ks), cs);
    const Interval U = k.ue - k.K[0] * DX - k.K[2] * (Is - k.ie) + Interval(-b, b);
    if (!(U.lo > p.u_min_v && U.hi < p.u_max_v)) return false;
  }
  const auto K = remainder_constants(k, x_bounds(p, k, X, 32), I, W, sc, Interval(0.0));
  const I3 f0 = {Interval(0.0), Interval(0.0), Interval(0.0)};  // f(z*) = 0 exactly
  const auto ab = validated::annulus_bound(*cert, Mz, f0);
  return ab && ab->decreasing(cs, K);
}

namespace {

// One level c of the certified interval (V = zᵀPz, P the converged set's, eps its level):
// E_c inside the device range with i > 0 and the drive unsaturated, and V̇ < 0 on
// {eps ≤ V ≤ c}: the norm bound (validated::annulus_bound) about the nominal equilibrium,
// then, with `cover`, the cover of directions (validated::prove_annulus_decrease).
class LqrLevelProver {
 public:
  LqrLevelProver(const LqrLoop& loop, const Vec3& sc, const Mat3& P, double eps, bool cover)
      : loop_(loop), p_(loop.plant().p), k_(consts_of(loop.plant(), loop.gains())), sc_(sc), eps_(eps),
        cover_(cover) {
    xe_b_ = x_bounds(p_, k_, k_.xe);
    Mz_ = jacobian_z(k_, xe_b_, k_.ie, sc);
    cert_ = validated::prove_lyapunov(Mz_, P);
    if (!cert_) return;
    // f at the nominal equilibrium (≈ 0: rounding of i_e, u_e), in z; λ(0) = k_a u_e − R_L i_e
    lam0_ = k_.ka * k_.ue - k_.RL * k_.ie;
    f0_ = {Interval(0.0), (xe_b_.c[0] * sqr(k_.ie) - k_.g) / Interval(sc(1)), xe_b_.q * lam0_ / Interval(sc(2))};
    u_margin_ = std::min((Interval(p_.u_max_v) - k_.ue).lo, (k_.ue - Interval(p_.u_min_v)).lo);
    ks_ = {k_.K[0] * Interval(sc(0)), k_.K[1] * Interval(sc(1)), k_.K[2] * Interval(sc(2))};
    ab_ = validated::annulus_bound(*cert_, Mz_, f0_);
  }
  const std::optional<validated::LyapunovCertificate>& cert() const { return cert_; }
  bool limited() const { return std::isfinite(u_margin_); }
  long pieces = 0;
  int covers = 0;

  bool operator()(double c) {
    if (!cert_ || !(c >= eps_) || !(eps_ > 0)) return false;
    double W[3];
    for (int j = 0; j < 3; ++j) W[j] = cert_->bound(cert_->in_eta(unit3(j)), c);
    const Interval X = k_.xe + Interval(sc_(0)) * Interval(-W[0], W[0]);
    const Interval I = k_.ie + Interval(sc_(2)) * Interval(-W[2], W[2]);
    if (!(X.lo > p_.x_min_m && X.hi < 0.0 && I.lo > 0.0)) return false;
    if (limited() && !(cert_->bound(cert_->in_eta(ks_), c) < u_margin_)) return false;
    const auto K = remainder_constants(k_, x_bounds(p_, k_, X, 32), I, W, sc_, lam0_);
    if (ab_ && ab_->decreasing(eps_, K)) return true;
    if (!cover_ || !(c > eps_)) return false;
    const auto cr = validated::prove_model_annulus<3>(
        *cert_, Mz_, f0_, eps_, c,
        [this](std::span<const Interval> y, const Interval& t, Interval* r) { return remainder(y, t, r); }, sc_,
        [this](const double* z, double* s) {
          s[0] = p_.set_point_m + z[0] * sc_(0), s[1] = z[1] * sc_(1), s[2] = loop_.plant().i_e + z[2] * sc_(2);
        },
        [this](const double* s, double* f) { loop_.rhs(s, f); });
    pieces += cr.tested;
    ++covers;
    return cr.proven;
  }

  // R_k(t y)/t along the rays z = t y from the nominal equilibrium, with d = S y (physical)
  // and ξ on the segments (x_e + [0, t] d_x, i_e + [0, t] d_i):
  //   v̇:    t (½ (c″ i² d_x² + 4 c′ i d_x d_i + 2 c d_i²) − κ d_v|d_v|) / S_2;
  //   di/dt: (q′ d_x λ(0) + t (q′ d_x ∂λ·d − d_v (e′ d_x i + e_e d_i))) / S_3.
  bool remainder(std::span<const Interval> y, const Interval& t, Interval* r) const {
    const Interval seg(0.0, t.hi);
    const Interval dx = Interval(sc_(0)) * y[0], dv = Interval(sc_(1)) * y[1], di = Interval(sc_(2)) * y[2];
    const Interval X = k_.xe + seg * dx, I = k_.ie + seg * di;
    const XBounds b = x_bounds(p_, k_, X);
    // v|v| is increasing: its range over d_v comes from the ends
    const Interval dvv(next_down(dv.lo * std::abs(dv.lo)), next_up(dv.hi * std::abs(dv.hi)));
    const Interval form = b.c[2] * sqr(I) * sqr(dx) + Interval(4.0) * b.c[1] * I * dx * di +
                          Interval(2.0) * b.c[0] * sqr(di);
    r[0] = Interval(0.0);
    r[1] = t * (Interval(0.5) * form - k_.kappa * dvv) / Interval(sc_(1));
    const Interval lamd = k_.lam[0] * dx + k_.lam[1] * dv + k_.lam[2] * di;
    r[2] = (b.dq * dx * lam0_ + t * (b.dq * dx * lamd - dv * (b.de * dx * I + xe_b_.e * di))) / Interval(sc_(2));
    return true;
  }

 private:
  const LqrLoop& loop_;
  const Params& p_;
  Consts k_;
  Vec3 sc_;
  double eps_;
  bool cover_;
  XBounds xe_b_;
  IMat Mz_;
  std::optional<validated::LyapunovCertificate> cert_;
  Interval lam0_;
  I3 f0_, ks_;
  double u_margin_ = 0.0;
  std::optional<validated::AnnulusBound> ab_;
};

}  // namespace

std::optional<CertifiedInterval> LqrLoop::certify(bool cover) const {
  if (!(level_ > 0)) return std::nullopt;
  const Params& p = plant_.p;
  LqrLevelProver prove(*this, scale_, P_, level_, cover);
  const auto& cert = prove.cert();
  if (!cert) return std::nullopt;
  // upper end of the search: the level where E_c's box reaches the nearer range bound
  const double bx1 = cert->bound(cert->in_eta(unit3(0)), 1.0) * scale_(0);
  const double room = std::min(p.set_point_m - p.x_min_m, -p.set_point_m);
  const double c_max = (room / bx1) * (room / bx1);
  const auto lvl = validated::largest_proven_level([&](double c) { return prove(c); }, c_max, 4e-3, 80);
  CertifiedInterval ci;
  if (lvl && lvl->level >= level_) {
    // s0 = (x_e + d, 0, i_e): z = (d/S_1, 0, 0), V = P11 (d/S_1)² ≤ c
    const double d = (Interval(scale_(0)) * sqrt(Interval(lvl->level) / Interval(cert->P(0, 0)))).lo;
    ci.low = ci.high = std::max(0.0, d);
    ci.level_low = ci.level_high = lvl->level;
    ci.boxes = prove.pieces;
  }
  std::ostringstream os;
  os << "x0 e1 in E_c = {z^T P z <= c}, P of the converged-set certificate (A~^T P + P A~ = -I in "
        "scaled coordinates, proven Lyapunov for the Jacobian at the nominal equilibrium); V' < 0 on "
        "{eps <= V <= c} for the ODE (26) with the stored parameters, "
     << (cover ? "by the norm bound or a cover of directions z = t T u (" + std::to_string(prove.pieces) +
                     " pieces in " + std::to_string(prove.covers) + " covers; remainders of vdot and di/dt "
                     "from c, c', c'', (1/L)', (2mc/L)' on the segments from the equilibrium)"
               : std::string("from V' <= |z|^2 (-lambda_min(Q) + 2 sum |P_i| K_i) + 2 |z| |P f(0)|, "
                             "|r_i| <= K_i |z| from c, c', c'', (1/L)', (2mc/L)' on the box of E_c"))
     << "; {V <= eps} is the converged set, E_c inside the device range with i > 0"
     << (prove.limited() ? ", drive unsaturated" : "") << ", proven in outward-rounded interval arithmetic";
  ci.proof = os.str();
  return ci;
}

std::optional<CertifiedInterval> LqrLoop::certified_interval() const {
  std::call_once(cert_once_, [this] { cert_ = certify(false); });
  return cert_;
}

std::optional<CertifiedInterval> LqrLoop::certified_interval_cover(long /*extend_steps*/) const {
  std::call_once(cover_once_, [this] { cover_ = certify(true); });
  return cover_;
}

bool LqrLoop::prove_certified_level(double c, bool cover) const {
  if (!(level_ > 0)) return false;
  LqrLevelProver prove(*this, scale_, P_, level_, cover);
  return prove(c);
}

}  // namespace roasweep::ce152
