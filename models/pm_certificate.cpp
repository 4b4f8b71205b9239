// Seed 000's certified inner interval of the unsaturated loop: FlCertifier's forms of the
// feedback-linearised loop, the inverse of the change of variables (9) over intervals, and
// ξ as a function of ζ (models/pm_certificate.h); the level proofs and their search are in
// models/pm_certificate_level.cpp.
#include "models/pm_certificate.h"

#include <algorithm>
#include <cmath>

namespace roasweep::pm {

using validated::IMat;

FlCertifier::FlCertifier(const Plant& plant, const RowVec4& K, double stroke_m)
    : FlCertifier(plant, K, stroke_m, Interval(plant.sigma)) {}

FlCertifier::FlCertifier(const Plant& plant, const RowVec4& K, double stroke_m, const Interval& sigma)
    : FlCertifier(plant, K, stroke_m,
                  Enclosure{sigma, Interval(plant.a1), Interval(plant.d), Interval(plant.magnet->coefficient())}) {}

FlCertifier::FlCertifier(const Plant& plant, const RowVec4& K, double stroke_m, const Enclosure& enc)
    : plant_(plant), K_(K) {
  const Params& p = plant_.p;
  y_limit_ = std::min(p.servo_travel_m, stroke_m);
  a1_ = enc.a1;
  sigma_ = enc.sigma;
  const Interval wn(p.omega_n_per_s);
  W_ = wn * wn;
  Z2_ = Interval(2.0) * Interval(p.zeta) * wn;
  alpha_ = Interval(p.alpha_per_s);
  sat_limit_ = alpha_ * Interval(p.slew_rate_m_per_s);
  d_ = enc.d;
  g_ = Interval(p.g_m_per_s2);
  coef_ = enc.coef;
  family_eps_ = enc.a0_eps;

  // M = A − BK of (6)–(7): the last row is ṽ_y′ = −2ζω_n ṽ_y − ω_n² ỹ + ω_n² ũ, ũ = −Kζ.
  const Interval k[4] = {Interval(K_(0)), Interval(K_(1)), Interval(K_(2)), Interval(K_(3))};
  M_ = IMat(4, 4);
  M_(0, 1) = Interval(1.0);
  M_(1, 0) = a1_;
  M_(1, 1) = -sigma_;
  M_(1, 2) = -a1_;
  M_(2, 3) = Interval(1.0);
  const std::array<Interval, 4> L = {-W_ * k[0], -W_ * k[1], -W_ - W_ * k[2], -Z2_ - W_ * k[3]};
  for (int j = 0; j < 4; ++j) M_(3, j) = L[j];
  c_E_ = {a1_, Interval(0.0), -a1_, Interval(0.0)};
  c_D_ = {Interval(0.0), Interval(1.0), Interval(0.0), Interval(-1.0)};
  c_lin_ = {L[0], L[1], L[2], L[3] + alpha_};
  // Lζ − v̇_x − αD with v̇_x = −σζ2 + a′(0)(ζ1 − ζ3), D = ζ2 − ζ4
  c_mf_ = {L[0] - a1_, L[1] + sigma_ - alpha_, L[2] + a1_, L[3] + alpha_};

  // q domain: w = q + d inside the valid range, then the connected part around 0 on which
  // a′ > 0 is proven (pieces of 0.25 mm, failing pieces bisected 6 times).
  const double wlo = std::max(p.capture_distance_m, plant_.magnet->w_min());
  // escape_distance 0 means no distance cut (the default): the field data bound the set.
  const double whi = p.escape_distance_m > 0 ? std::min(p.escape_distance_m, plant_.magnet->w_max())
                                             : plant_.magnet->w_max();
  const double qa = (Interval(wlo) - d_).hi, qb = (Interval(whi) - d_).lo;
  auto increasing = [&](auto&& self, const Interval& q, int depth) -> bool {
    Interval o[2];
    a_derivs(q, o, 1);  // a′ alone (the same enclosure of a′ as with the higher derivatives)
    if (o[1].lo > 0) return true;
    if (depth >= 6) return false;
    const double m = q.mid();
    return self(self, Interval(q.lo, m), depth + 1) && self(self, Interval(m, q.hi), depth + 1);
  };
  const double h = 0.25e-3;
  double hi = 0.0, lo = 0.0;
  if (qa < 0.0 && qb > 0.0) {
    for (double q = 0.0; q < qb; q += h) {
      const double e = std::min(q + h, qb);
      if (!increasing(increasing, Interval(q, e), 0)) break;
      hi = e;
    }
    for (double q = 0.0; q > qa; q -= h) {
      const double e = std::max(q - h, qa);
      if (!increasing(increasing, Interval(e, q), 0)) break;
      lo = e;
    }
  }
  qdom_ = Interval(lo, hi);
}

void FlCertifier::a_derivs(const Interval& q, Interval* out, int n) const {
  // With ψ = 1/p (p the fitted 1/B²): F_m/m = kC p′/p² = −kC ψ′, so a = g + kC ψ′ and
  // a^(k) = kC ψ^(k+1). ψ's Taylor coefficients follow from p's by the recurrence of 1/p:
  // t0 = 1/p0, t_k = −(Σ_{j=1..k} p_j t_{k−j})/p0 (p_j, t_k: Taylor coefficients).
  Interval pv[5];
  plant_.magnet->inv_b2().eval_derivs(q + d_, pv, n + 2);  // p^(k), k ≤ n + 1
  const double fact[5] = {1.0, 1.0, 2.0, 6.0, 24.0};
  Interval pt[5], t[5];
  for (int k = 0; k <= n + 1; ++k) pt[k] = k < 2 ? pv[k] : pv[k] / Interval(fact[k]);
  t[0] = Interval(1.0) / pt[0];
  for (int k = 1; k <= n + 1; ++k) {
    Interval s(0.0);
    for (int j = 1; j <= k; ++j) s += pt[j] * t[k - j];
    t[k] = -(s * t[0]);
  }
  out[0] = g_ + coef_ * t[1];  // ψ′ = t1
  if (family_eps_ >= 0) out[0] = family_a(q, out[0]);
  for (int k = 1; k <= n; ++k) out[k] = coef_ * (Interval(fact[k + 1]) * t[k + 1]);  // ψ^(k+1)
}

double FlCertifier::q_point(double e) const {
  const double qa = qdom_.lo, qb = qdom_.hi;
  const double kc = plant_.magnet->coefficient(), g = plant_.p.g_m_per_s2;
  double q = std::clamp(e / plant_.a1, qa, qb);
  for (int it = 0; it < 30; ++it) {
    double pv[3];  // a = g − kC p′/p², a′ = −kC (p″/p² − 2p′²/p³)
    plant_.magnet->inv_b2().eval_derivs_fixed<3>(q + plant_.d, pv);
    const double ip = 1.0 / pv[0];
    const double a = g - kc * pv[1] * ip * ip;
    const double da = -kc * (pv[2] * ip * ip - 2.0 * pv[1] * pv[1] * ip * ip * ip);
    if (!(da > 0)) return NAN;
    const double qn = std::clamp(q - (a - e) / da, qa, qb);
    const double step = std::abs(qn - q);
    q = qn;
    if (step <= 1e-12 * (1e-6 + std::abs(q))) break;  // quadratic: this step was the last
  }
  return q;
}

// q_of's two ends, each a function of one end of e alone: a verified lower end ql with
// a(ql) ≤ e.lo (from the point estimate q_point(e.lo)) and a verified upper end qh with
// a(qh) ≥ e.hi. `q0`: q_point of the same e.
std::optional<double> FlCertifier::q_end(double e, double q0, int side) const {
  const double qa = qdom_.lo, qb = qdom_.hi;
  if (std::isnan(q0)) return std::nullopt;
  auto a_of = [&](double q) {
    Interval pv[2];
    plant_.magnet->inv_b2().eval_derivs(Interval(q) + d_, pv, 2);
    const Interval a = g_ - coef_ * (pv[1] / sqr(pv[0]));
    return family_eps_ >= 0 ? family_a(Interval(q), a) : a;
  };
  for (double del = 1e-15 + 1e-13 * std::abs(q0); del < 1e-3; del *= 16) {
    if (side < 0) {
      const double ql = q0 - del;
      if (!(ql > qa)) break;
      if (a_of(ql).hi <= e) return ql;
    } else {
      const double qh = q0 + del;
      if (!(qh < qb)) break;
      if (a_of(qh).lo >= e) return qh;
    }
  }
  return std::nullopt;
}

std::optional<Interval> FlCertifier::q_of(const Interval& e) const { return q_of(e, nullptr); }

std::optional<Interval> FlCertifier::q_of(const Interval& e, QMemo* memo) const {
  const double qa = qdom_.lo, qb = qdom_.hi;
  if (!(qb > qa) || !e.is_finite()) return std::nullopt;
  // a is increasing on the domain: a(q_lo) ≤ e.lo and a(q_hi) ≥ e.hi bracket every
  // preimage, and q_lo, q_hi strictly inside the domain make the preimages exist there.
  auto point = [&](double x) { return memo ? memo->point(x, [&] { return q_point(x); }) : q_point(x); };
  auto end = [&](double x, int side) {
    auto f = [&] { return q_end(x, point(x), side); };
    return memo ? (side < 0 ? memo->lo : memo->hi)(x, f) : f();
  };
  const auto ql = end(e.lo, -1);
  if (!ql) return std::nullopt;
  const auto qh = end(e.hi, +1);
  if (!qh) return std::nullopt;
  return Interval(*ql, *qh);
}

Interval FlCertifier::xi_from(const Forms& f, const Interval& q) const {
  Interval ad[4];
  a_derivs(q, ad);
  if (!(ad[1].lo > 0)) return Interval::entire();
  const Interval r = a1_ / ad[1];
  const Interval u = (a1_ - ad[1]) / ad[1];  // r − 1
  const Interval h = ad[2] / ad[1];
  return f.lin + u * f.mf + h * sqr(r) * sqr(f.D);
}

std::optional<FlCertifier::Box> FlCertifier::inverse(const Box& z) const {
  const auto q = q_of(dot4(c_E_, z.data()));
  if (!q) return std::nullopt;
  Interval ad[4];
  a_derivs(*q, ad);
  if (!(ad[1].lo > 0)) return std::nullopt;
  // x = ζ1, v_x = ζ2, y = x − q, v_y = v_x − a′(0)(ζ2 − ζ4)/a′(q)  (from (9b))
  return Box{z[0], z[1], z[0] - *q, z[1] - a1_ * (z[1] - z[3]) / ad[1]};
}

Interval FlCertifier::xi(const Box& z) const {
  Forms f;
  for (int i = 0; i < 4; ++i) f.z[i] = z[i];
  f.E = dot4(c_E_, z.data());
  f.D = dot4(c_D_, z.data());
  f.lin = dot4(c_lin_, z.data());
  f.mf = dot4(c_mf_, z.data());
  const auto q = q_of(f.E);
  if (!q) return Interval::entire();
  return xi_from(f, *q);
}

Vec FlCertifier::ell() const {
  Vec l(4);
  for (int i = 0; i < 4; ++i) l(i) = c_lin_[i].mid();
  return l;
}

double FlCertifier::xi_point(const Vec4& z, double tol_abs) const {
  auto dot = [&](const std::array<Interval, 4>& c) {
    return c[0].mid() * z(0) + c[1].mid() * z(1) + c[2].mid() * z(2) + c[3].mid() * z(3);
  };
  const double E = dot(c_E_), D = dot(c_D_), lin = dot(c_lin_), mf = dot(c_mf_);
  const double q = q_point(E);
  if (std::isnan(q)) return NAN;
  double a[4];
  plant_.a_derivs(q, a);
  if (!(a[1] > 0) || std::abs(a[0] - E) > 1e-9 * (std::abs(E) + 1e-6) + tol_abs) return NAN;
  const double a1 = plant_.a1, inv = 1.0 / a[1];
  return lin + (a1 * inv - 1.0) * mf + a[2] * a1 * a1 * inv * inv * inv * D * D;
}

Vec4 FlCertifier::initial_zeta(double x0) const {
  double a[4];
  plant_.a_derivs(x0, a);
  return Vec4(x0, 0.0, x0 - a[0] / plant_.a1, 0.0);
}

}  // namespace roasweep::pm
