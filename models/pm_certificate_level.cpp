// Seed 000's certified inner interval of the unsaturated loop: the proof of a level c on a
// slab cover of E_c (prove_level, conditions (a)-(d) of models/pm_certificate.h), the
// candidate matrices, and the search for the largest proven level along the line.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/care.h"
#include "engine/ellipsoid_design.h"
#include "models/pm_certificate.h"

namespace roasweep::pm {

using validated::CoverResult;
using validated::IMat;
using validated::LyapunovCertificate;

namespace {

using V4 = std::array<Interval, 4>;

V4 negated(V4 v) {
  for (auto& x : v) x = -x;
  return v;
}

// a + u b, componentwise.
V4 combined(const V4& a, const V4& b, double u) {
  V4 r;
  for (int i = 0; i < 4; ++i) r[i] = a[i] + Interval(u) * b[i];
  return r;
}

}  // namespace

// prove_level's conditions on the slabs {E ∈ range} ∩ E_c of one level c: the forms of ξ
// in η (the certificate's whitened coordinates), the slabs of E over the ball E_c, and the
// memos of the cover (the preimages q, the one-point slabs already judged hopeless).
class FlCertifier::SlabCheck {
 public:
  // The first condition that fails on a slab (none: all proven).
  enum class Fail { none, domain, xi_hi, xi_lo };

  SlabCheck(const FlCertifier& fc, const LyapunovCertificate& cert, double c)
      : fc_(fc),
        cert_(cert),
        e_(eta(fc.c_E_)),
        l_(eta(fc.c_lin_)),
        m_(eta(fc.c_mf_)),
        dD_(eta(fc.c_D_)),
        ml_(negated(l_)),
        mm_(negated(m_)),
        slabs_(e_, cert.radius(c)),
        S_(fc.sat_limit_.lo) {
    const V4 z1 = eta(V4{Interval(1.0), Interval(0.0), Interval(0.0), Interval(0.0)});
    fz1_ = slabs_.form(z1);
    fmz1_ = slabs_.form(negated(z1));
    fD_ = slabs_.form(dD_);
    fmD_ = slabs_.form(negated(dD_));
    const auto all = slabs_.slab(Interval::entire());
    eb_ = std::max(slabs_.max(all, e_), slabs_.max(all, negated(e_)));
    deep_ = std::ldexp(2 * eb_, -kHopelessDepth);
  }

  // E ranges over [-eb, eb] on E_c.
  double eb() const { return eb_; }

  // On the slab {E ∈ range} ∩ E_c: (b)–(d), and (a) from the enclosure of ξ. Returns the
  // first condition that fails and, from xi_hi on, the bounds computed so far in `bound`
  // (the lower one only when the upper one holds).
  Fail check(const Interval& range, double* bound) {
    margin_ = -INFINITY;
    const auto sl = slabs_.slab(range);
    if (sl.empty) return Fail::none;  // misses the ball, hence E_c
    const auto q = fc_.q_of(range, &memo_);  // (b), (c): unique preimage strictly inside the domain
    if (!q) return Fail::domain;
    q_last_ = *q;
    const double y = (Interval(std::max({0.0, slabs_.max(sl, fz1_), slabs_.max(sl, fmz1_)})) +
                      Interval(q->mag())).hi;
    if (!(y < fc_.y_limit_)) return Fail::domain;  // (d): |y| ≤ |ζ1| + |q|
    Interval ad[3];
    fc_.a_derivs(*q, ad, 2);
    if (!(ad[1].lo > 0)) return Fail::domain;
    const Interval inv = Interval(1.0) / ad[1];
    const Interval u = (fc_.a1_ - ad[1]) * inv;                // r − 1
    const Interval v = ad[2] * sqr(fc_.a1_) * inv * sqr(inv);  // h r²
    const double Dmax = std::max({0.0, slabs_.max(sl, fD_), slabs_.max(sl, fmD_)});
    const Interval D2 = sqr(Interval(Dmax));
    // (a): the slab maximum is convex in u, so the ends of u suffice; the lower bound is
    // computed only when the upper one holds.
    double hi = -INFINITY;
    for (double uu : {u.lo, u.hi}) hi = std::max(hi, slabs_.max(sl, combined(l_, m_, uu)));
    const double xi_hi = (Interval(hi) + Interval(std::max(0.0, v.hi)) * D2).hi;
    if (bound) *bound = xi_hi;
    margin_ = xi_hi;
    if (!(xi_hi <= S_)) return Fail::xi_hi;
    double lo = INFINITY;
    for (double uu : {u.lo, u.hi}) lo = std::min(lo, -slabs_.max(sl, combined(ml_, mm_, uu)));
    const double xi_lo = (Interval(lo) + Interval(std::min(0.0, v.lo)) * D2).lo;
    if (bound) *bound = xi_lo;
    margin_ = std::max(xi_hi, -xi_lo);
    return xi_lo >= -S_ ? Fail::none : Fail::xi_lo;
  }

  // The larger of the bounds |ξ| of the last check (−inf: none computed).
  double margin() const { return margin_; }

  // Whether no cover can succeed because of the one-point slab E = x: every slab that
  // contains x has a bound at least T(x) = max over the slab {E = x} of (ℓ + u(x) m)ζ
  // + max(h r²(x), 0) max D² (each enclosure contains the value at x, a slab maximum is at
  // least the maximum over a subset, and the maximum over the ends of u at least the one at
  // u(x), by convexity), and the bound computed on {E = x} exceeds T(x) by rounding only
  // when the enclosure of q there is narrow (its verified bracket is 1e-13 wide or so; wider
  // than 1e-9 of |q| + 1 mm, the point is not used), far below the margin of 1e-9 αS. So
  // when it exceeds αS by the margin, every slab containing x fails, at any depth: the
  // exhaustive cover would end unproven too, and stopping here leaves the proven levels,
  // and hence the certified bits, unchanged.
  bool hopeless(double x) {
    return hopeless_at_(x, [&] {
      if (slabs_.slab(Interval(x)).whole) return false;  // E constant on the ball: no slabs
      double bound = 0;
      const Fail f = check(Interval(x), &bound);
      return (f == Fail::xi_hi || f == Fail::xi_lo) && std::abs(bound) > S_ * (1.0 + 1e-9) &&
             q_last_.hi - q_last_.lo <= 1e-9 * (1e-3 + q_last_.mag());
    });
  }

  // A failing slab refutes c when ξ at the maximiser of its linear part (in E_c) is beyond
  // αS, or (unless exhaustive) when it is narrow and an end of it makes the cover hopeless.
  bool refute(const Interval& range) {
    const auto sl = slabs_.slab(range);
    for (const V4* w : {&l_, &ml_}) {
      const Vec4 zeta = cert_.T * (slabs_.argmax(sl, *w) * (1.0 - 1e-9));
      const double v = fc_.xi_point(zeta);
      if (!std::isnan(v) && std::abs(v) > fc_.sat_limit_.hi * (1.0 + 1e-9)) return true;
    }
    return !fc_.exhaustive_ && range.hi - range.lo <= deep_ && (hopeless(range.lo) || hopeless(range.hi));
  }

 private:
  // A form in ζ as one in η.
  V4 eta(const V4& a) const {
    const auto v = cert_.in_eta(a);
    return V4{v[0], v[1], v[2], v[3]};
  }

  const FlCertifier& fc_;
  const LyapunovCertificate& cert_;
  const V4 e_, l_, m_, dD_, ml_, mm_;
  const validated::BallSlabs slabs_;
  validated::BallSlabs::Form fz1_, fmz1_, fD_, fmD_;
  const double S_;
  double eb_ = 0.0, deep_ = 0.0, margin_ = -INFINITY;
  QMemo memo_;
  Interval q_last_;  // the enclosure of q of the last slab that had one
  PointMemo<bool> hopeless_at_;  // a narrow slab shares its ends with its neighbours
};

bool FlCertifier::prove_level(const LyapunovCertificate& cert, double c, CoverResult* result,
                              const validated::CoverOptions& opt) const {
  return prove_level(cert, c, result, opt, nullptr);
}

bool FlCertifier::prove_level(const LyapunovCertificate& cert, double c, CoverResult* result,
                              const validated::CoverOptions& opt, double* focus) const {
  SlabCheck slabs(*this, cert, c);
  const double eb = slabs.eb();
  if (!focus_) focus = nullptr;
  validated::CoverOptions o = opt;
  if (focus && std::isfinite(*focus)) o.focus = *focus * eb;
  double tightest = -INFINITY, tight_at = NAN;
  const CoverResult r = validated::cover_range(
      Interval(-eb, eb),
      [&](const Interval& range) {
        const bool ok = slabs.check(range, nullptr) == SlabCheck::Fail::none;
        if (ok && slabs.margin() > tightest) tightest = slabs.margin(), tight_at = range.mid();
        return ok;
      },
      o,
      [&](const Interval& range) { return slabs.refute(range); });
  // The next level's cover starts where this proven one was tightest: a failing cover
  // ends there soonest (the slabs that a cover tests, and so whether it is proven, do not
  // depend on the order).
  if (focus && eb > 0 && r.proven && std::isfinite(tight_at)) *focus = tight_at / eb;
  if (result) *result = r;
  return r.proven;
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
  pr.focus = NAN;
  const auto lvl = validated::largest_proven_level(
      [&](double c) {
        CoverResult r;
        const bool ok = prove_level(pr.cert, c, &r, opt, &pr.focus);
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
                                       : prove_level(pr.cert, c, &cr, opt, &pr.focus);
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
