#include "models/pm_certificate.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/care.h"
#include "engine/ellipsoid_design.h"

namespace roasweep::pm {

using validated::CoverResult;
using validated::IMat;
using validated::LyapunovCertificate;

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

double FlCertifier::xi_point(const Vec4& z) const {
  auto dot = [&](const std::array<Interval, 4>& c) {
    return c[0].mid() * z(0) + c[1].mid() * z(1) + c[2].mid() * z(2) + c[3].mid() * z(3);
  };
  const double E = dot(c_E_), D = dot(c_D_), lin = dot(c_lin_), mf = dot(c_mf_);
  const double q = q_point(E);
  if (std::isnan(q)) return NAN;
  double a[4];
  plant_.a_derivs(q, a);
  if (!(a[1] > 0) || std::abs(a[0] - E) > 1e-9 * (std::abs(E) + 1e-6)) return NAN;
  const double a1 = plant_.a1, inv = 1.0 / a[1];
  return lin + (a1 * inv - 1.0) * mf + a[2] * a1 * a1 * inv * inv * inv * D * D;
}

bool FlCertifier::prove_level(const LyapunovCertificate& cert, double c, CoverResult* result,
                              const validated::CoverOptions& opt) const {
  using V4 = std::array<Interval, 4>;
  auto eta = [&](const V4& a) {
    const auto v = cert.in_eta(a);
    return V4{v[0], v[1], v[2], v[3]};
  };
  auto neg = [](V4 v) {
    for (auto& x : v) x = -x;
    return v;
  };
  auto comb = [](const V4& a, const V4& b, double u) {
    V4 r;
    for (int i = 0; i < 4; ++i) r[i] = a[i] + Interval(u) * b[i];
    return r;
  };
  const V4 e = eta(c_E_), l = eta(c_lin_), m = eta(c_mf_), dD = eta(c_D_);
  const V4 z1 = eta(V4{Interval(1.0), Interval(0.0), Interval(0.0), Interval(0.0)});
  const V4 ml = neg(l), mm = neg(m), mD = neg(dD), mz1 = neg(z1);
  const validated::BallSlabs slabs(e, cert.radius(c));
  const auto fz1 = slabs.form(z1), fmz1 = slabs.form(mz1), fD = slabs.form(dD),
             fmD = slabs.form(mD);
  const double S = sat_limit_.lo;
  QMemo memo;
  // On the slab {E ∈ range} ∩ E_c: (b)–(d), and (a) from the enclosure of ξ. Returns the
  // first condition that fails (Fail::none: all proven) and, from xi_hi on, the bounds
  // computed so far (the lower one only when the upper one holds).
  enum class Fail { none, domain, xi_hi, xi_lo };
  Interval q_last;  // the enclosure of q of the last slab that had one
  auto check = [&](const Interval& range, double* bound) {
    const auto sl = slabs.slab(range);
    if (sl.empty) return Fail::none;  // misses the ball, hence E_c
    const auto q = q_of(range, &memo);  // (b), (c): unique preimage strictly inside the domain
    if (!q) return Fail::domain;
    q_last = *q;
    const double y = (Interval(std::max({0.0, slabs.max(sl, fz1), slabs.max(sl, fmz1)})) +
                      Interval(q->mag())).hi;
    if (!(y < y_limit_)) return Fail::domain;  // (d): |y| ≤ |ζ1| + |q|
    Interval ad[3];
    a_derivs(*q, ad, 2);
    if (!(ad[1].lo > 0)) return Fail::domain;
    const Interval inv = Interval(1.0) / ad[1];
    const Interval u = (a1_ - ad[1]) * inv;                // r − 1
    const Interval v = ad[2] * sqr(a1_) * inv * sqr(inv);  // h r²
    const double Dmax = std::max({0.0, slabs.max(sl, fD), slabs.max(sl, fmD)});
    const Interval D2 = sqr(Interval(Dmax));
    // (a): the slab maximum is convex in u, so the ends of u suffice; the lower bound is
    // computed only when the upper one holds.
    double hi = -INFINITY;
    for (double uu : {u.lo, u.hi}) hi = std::max(hi, slabs.max(sl, comb(l, m, uu)));
    const double xi_hi = (Interval(hi) + Interval(std::max(0.0, v.hi)) * D2).hi;
    if (bound) *bound = xi_hi;
    if (!(xi_hi <= S)) return Fail::xi_hi;
    double lo = INFINITY;
    for (double uu : {u.lo, u.hi}) lo = std::min(lo, -slabs.max(sl, comb(ml, mm, uu)));
    const double xi_lo = (Interval(lo) + Interval(std::min(0.0, v.lo)) * D2).lo;
    if (bound) *bound = xi_lo;
    return xi_lo >= -S ? Fail::none : Fail::xi_lo;
  };
  auto test = [&](const Interval& range) { return check(range, nullptr) == Fail::none; };
  const auto all = slabs.slab(Interval::entire());
  const double eb = std::max(slabs.max(all, e), slabs.max(all, neg(e)));
  // Whether no cover can succeed because of the one-point slab E = e: every slab that
  // contains e has a bound at least T(e) = max over the slab {E = e} of (ℓ + u(e) m)ζ
  // + max(h r²(e), 0) max D² (each enclosure contains the value at e, a slab maximum is at
  // least the maximum over a subset, and the maximum over the ends of u at least the one at
  // u(e), by convexity), and the bound computed on {E = e} exceeds T(e) by rounding only
  // when the enclosure of q there is narrow (its verified bracket is 1e-13 wide or so; wider
  // than 1e-9 of |q| + 1 mm, the point is not used), far below the margin of 1e-9 αS. So
  // when it exceeds αS by the margin, every slab containing e fails, at any depth: the
  // exhaustive cover would end unproven too, and stopping here leaves the proven levels,
  // and hence the certified bits, unchanged.
  PointMemo<bool> hopeless_at;  // a narrow slab shares its ends with its neighbours
  auto hopeless = [&](double x) {
    return hopeless_at(x, [&] {
      if (slabs.slab(Interval(x)).whole) return false;  // E constant on the ball: no slabs
      double bound = 0;
      const Fail f = check(Interval(x), &bound);
      return (f == Fail::xi_hi || f == Fail::xi_lo) && std::abs(bound) > S * (1.0 + 1e-9) &&
             q_last.hi - q_last.lo <= 1e-9 * (1e-3 + q_last.mag());
    });
  };
  const double deep = std::ldexp(2 * eb, -kHopelessDepth);
  // A failing slab refutes c when ξ at the maximiser of its linear part (in E_c) is beyond
  // αS, or (unless exhaustive) when it is narrow and an end of it makes the cover hopeless.
  auto refute = [&](const Interval& range) {
    const auto sl = slabs.slab(range);
    for (const V4* w : {&l, &ml}) {
      const Vec4 zeta = cert.T * (slabs.argmax(sl, *w) * (1.0 - 1e-9));
      const double v = xi_point(zeta);
      if (!std::isnan(v) && std::abs(v) > sat_limit_.hi * (1.0 + 1e-9)) return true;
    }
    return !exhaustive_ && range.hi - range.lo <= deep && (hopeless(range.lo) || hopeless(range.hi));
  };
  const CoverResult r = validated::cover_range(Interval(-eb, eb), test, opt, refute);
  if (result) *result = r;
  return r.proven;
}

Vec4 FlCertifier::initial_zeta(double x0) const {
  double a[4];
  plant_.a_derivs(x0, a);
  return Vec4(x0, 0.0, x0 - a[0] / plant_.a1, 0.0);
}

std::optional<FlCertifier::Proof> FlCertifier::prove_candidate(const Mat& P, int design) const {
  return prove_candidate(P, design, true);
}

std::optional<FlCertifier::Proof> FlCertifier::prove_candidate(const Mat& P, int design, bool bounds) const {
  const double S = sat_limit_.lo;
  auto cert = validated::prove_lyapunov(M_, P);
  if (!cert) return std::nullopt;
  Proof pr;
  pr.cert = std::move(*cert);
  pr.design = design;
  // Level: the largest c the linear part alone allows (sup over E_c of |ℓζ| = αS), then
  // halving and bisection on c (to 5 %) until the full proof succeeds.
  const double b1 = pr.cert.bound(pr.cert.in_eta(c_lin_), 1.0);
  const double c_lin = (S / b1) * (S / b1);
  pr.level_linear = c_lin;
  validated::CoverOptions opt;
  opt.max_boxes = 400;
  const auto lvl = validated::largest_proven_level(
      [&](double c) {
        CoverResult r;
        const bool ok = prove_level(pr.cert, c, &r, opt);
        pr.tested += r.tested;
        if (ok) pr.boxes = r.tested;
        return ok;
      },
      c_lin, 0.05);
  if (!lvl) return pr;
  pr.level = lvl->level;
  pr.proofs = lvl->proofs;
  if (bounds) {
    pr.low = line_bound(pr.cert, pr.level, -1);
    pr.high = line_bound(pr.cert, pr.level, +1);
  }
  return pr;
}

void FlCertifier::refine(Proof& pr) const {
  if (!(pr.level > 0)) return;
  validated::CoverOptions opt;
  opt.max_boxes = 1000;
  const auto r = validated::refine_level(
      [&](double c) {
        CoverResult cr;
        const bool ok = pr.design == 3 ? prove_level_saturated(pr.cert, pr.H, c, &cr, opt)
                                       : prove_level(pr.cert, c, &cr, opt);
        pr.tested += cr.tested;
        if (ok) pr.boxes = cr.tested;
        return ok;
      },
      pr.level, std::min(pr.level * 1.05, pr.design == 3 ? pr.level_linear : INFINITY), 4e-3);
  pr.proofs += r.proofs;
  if (r.level > pr.level) {
    pr.level = r.level;
    pr.low = line_bound(pr.cert, pr.level, -1);
    pr.high = line_bound(pr.cert, pr.level, +1);
  }
}

double FlCertifier::line_bound(const LyapunovCertificate& cert, double level, int dir) const {
  const double q_end = dir > 0 ? qdom_.hi : -qdom_.lo;
  // V(ζ0(x)) ≤ c on [0, x̄] (mean-value form and direct evaluation, intersected).
  const IMat IP(cert.P);
  auto zeta0 = [&](const Interval& X, Interval* da) {
    Interval ad[2];
    a_derivs(X, ad, 1);
    if (da) *da = ad[1];
    return std::array<Interval, 4>{X, Interval(0.0), X - ad[0] / a1_, Interval(0.0)};
  };
  auto enclose = [&](Interval U) {
    const Interval X = dir > 0 ? U : -U;
    Interval da;
    const auto z = zeta0(X, &da);
    const double m = X.mid();
    const auto zm = zeta0(Interval(m), nullptr);
    const std::array<Interval, 4> dz = {Interval(1.0), Interval(0.0),
                                        Interval(1.0) - da / a1_, Interval(0.0)};
    return validated::curve_quadratic(IP, z, zm, dz, X, m);
  };
  auto point = [&](double u) {
    const Vec4 z = initial_zeta(dir * u);
    return z.dot(cert.P * z);
  };
  return validated::largest_proven_prefix(enclose, point, level, 0.99 * q_end);
}

Mat FlCertifier::candidate_matrix(int design, double margin) const { return candidate_matrix(design, nullptr, margin); }

Mat FlCertifier::candidate_matrix(int design, const Mat* design1, double margin) const {
  // Designs (design_invariant_ellipsoid): the invariant ellipsoid through e1 (ζ0(x0) =
  // x0 e1 + O(x0²)) that is thinnest relative to limits on linear forms:
  //  1. ℓζ (the linear part of ξ) within αS, and E = a(q) within half its range on the q
  //     domain (the preimage must exist, (b)–(c));
  //  2. in addition the factors of the nonlinear terms, mf = Lζ − v̇_x − αD within
  //     θαS/(κ x̂) and D within sqrt(θαS/κ) (κ = |a″(0)|/a′(0), θ = 0.1, x̂ the design's own
  //     estimate of the bound), so that |(r − 1) mf| and |h r² D²| stay below θαS at x̂:
  //     thinner along the velocity directions, which matters where σ is large (corn syrup).
  const Mat Mm = M_.mid();
  const double S = sat_limit_.lo;
  const double q_end = std::min(-qdom_.lo, qdom_.hi);
  Interval ad_lo[1], ad_hi[1];
  a_derivs(Interval(qdom_.lo), ad_lo, 0);
  a_derivs(Interval(qdom_.hi), ad_hi, 0);
  const double e_room = 0.5 * std::min(-ad_lo[0].hi, ad_hi[0].lo);
  Vec lE(4), lmf(4), lD(4);
  for (int i = 0; i < 4; ++i) lE(i) = c_E_[i].mid(), lmf(i) = c_mf_[i].mid(), lD(i) = c_D_[i].mid();
  const std::vector<validated::OutputLimit> out = {{ell(), S}, {lE, e_room > 0 ? e_room : 1e-300}};
  auto reach = [&](const Mat& P, const std::vector<validated::OutputLimit>& o) {
    double x = INFINITY;  // dᵀPd = 1: output k reaches its limit at x = b_k/|ℓ_k|_{P⁻¹}
    for (const auto& k : o) x = std::min(x, k.limit / std::sqrt(k.ell.dot(P.ldlt().solve(k.ell))));
    return std::isfinite(x) && x > 0 ? std::min(x, 0.9 * q_end) : 1e-4;
  };
  const Vec4 e1(1, 0, 0, 0);
  Mat P = design1 ? *design1 : validated::design_invariant_ellipsoid(Mm, e1, out, margin);
  double a0[4];
  plant_.a_derivs(0.0, a0);
  const double kap = std::abs(a0[2]) / plant_.a1, theta = 0.1;
  if (design != 2 || !(kap > 0)) return P;
  double xh = reach(P, out);
  for (int it = 0; it < 2; ++it) {  // x̂ ← sqrt(x̂ · reach(x̂)): damped fixed point
    auto o = out;
    o.push_back({lmf, theta * S / (kap * xh)});
    o.push_back({lD, std::sqrt(theta * S / kap)});
    P = validated::design_invariant_ellipsoid(Mm, e1, o, margin);
    xh = std::min(std::sqrt(xh * reach(P, o)), 0.9 * q_end);
  }
  return P;
}

FlCertifier::Result FlCertifier::certify_detail() const {
  Result res;
  if (!(qdom_.lo < 0 && qdom_.hi > 0)) return res;
  // Design 1; design 2 as well when the nonlinear terms cost design 1 more than 30 % of its
  // linear level (they do where σ is large); else MᵀP + PM = −I as the last resort.
  // Design 2 starts from design 1's matrix (its first step designs the same one). The line
  // bounds decide between proofs; with one proof they are computed once, at its refined
  // level (the same bounds: they depend on the matrix and the level alone).
  std::vector<Proof> proofs;
  const Mat P1 = candidate_matrix(1);
  if (auto p = prove_candidate(P1, 1, false)) proofs.push_back(std::move(*p));
  if (proofs.empty() || proofs[0].level < 0.7 * proofs[0].level_linear)
    if (auto p = prove_candidate(candidate_matrix(2, &P1), 2, false)) proofs.push_back(std::move(*p));
  if (proofs.empty())
    if (auto p = prove_candidate(lyapunov(M_.mid(), Mat::Identity(4, 4)), 0, false))
      proofs.push_back(std::move(*p));
  // The saturated loop's invariant ellipsoids (Hu–Lin sector), beside the unsaturated ones.
  if (saturated_) {
    const auto eps = saturated_margins();
    for (auto& p : saturated_proofs(eps)) proofs.push_back(std::move(p));
  }
  if (proofs.empty()) return res;
  const bool choose = proofs.size() > 1;
  auto bound = [&](Proof& pr) {
    pr.low = line_bound(pr.cert, pr.level, -1);
    pr.high = line_bound(pr.cert, pr.level, +1);
  };
  if (choose)
    for (Proof& pr : proofs) bound(pr);
  std::size_t bl = 0, bh = 0;
  for (std::size_t k = 1; k < proofs.size(); ++k) {
    if (proofs[k].low > proofs[bl].low) bl = k;
    if (proofs[k].high > proofs[bh].high) bh = k;
  }
  const double before = proofs[bl].level;
  refine(proofs[bl]);  // recomputes the bounds when the level rose
  if (!choose && !(proofs[bl].level > before)) bound(proofs[bl]);
  if (bh != bl) refine(proofs[bh]);
  res.low = proofs[bl];
  res.high = proofs[bh];
  return res;
}

std::optional<CertifiedInterval> FlCertifier::certify() const {
  const Result r = certify_detail();
  if (!r.low || !r.high) return std::nullopt;
  return certify_from(r);
}

CertifiedInterval FlCertifier::certify_from(const Result& r) const {
  CertifiedInterval ci;
  ci.low = r.low->low;
  ci.high = r.high->high;
  ci.level_low = r.low->level;
  ci.level_high = r.high->level;
  ci.boxes = r.low->boxes +
             (r.high->design != r.low->design || r.high->H != r.low->H ? r.high->boxes : 0);
  std::ostringstream os;
  os.precision(4);
  const bool sl = r.low->design == 3, sh = r.high->design == 3;
  if (!sl && !sh) {
    os << "x0 maps by (9) into E_c = {zeta^T P zeta <= c} of the exactly linear FL loop; "
          "P = invariant ellipsoid designed thin along xi (design "
       << r.low->design << "/" << r.high->design
       << "); M^T P + P M < 0 and, on E_c, |xi| <= alpha S, a'(x-y) > 0, w in (";
  } else {
    os << "x0 maps by (9) into E_c = {zeta^T P zeta <= c}, an invariant ellipsoid of the "
          "saturated FL loop zeta' = M zeta + e4 (sat(xi) - xi)/r (Hu-Lin sector, design "
       << r.low->design << "/" << r.high->design << ", H = (";
    const Vec4& H = (sl ? r.low : r.high)->H;
    for (int i = 0; i < 4; ++i) os << (i ? ", " : "") << H(i);
    os << ")" << (sl && sh && r.low->H != r.high->H ? " on the low side" : "")
       << "); M^T P + P M < 0, |H zeta| <= alpha S on E_c, V' < 0 at the saturated vertex "
          "zeta' = M zeta + e4 (H zeta - xi)/r on every slab of E_c"
       << (sl && sh ? "" : " (the other side: |xi| <= alpha S on its E_c)")
       << ", and a'(x-y) > 0, w in (";
  }
  os << (qdom_.lo + plant_.d) * 1e3 << ", " << (qdom_.hi + plant_.d) * 1e3 << ") mm, |y| < "
     << y_limit_ * 1e3 << " mm proven in outward-rounded interval arithmetic on " << ci.boxes
     << " slabs";
  ci.proof = os.str();
  return ci;
}

}  // namespace roasweep::pm
