// Seed 000's certified ellipsoid for the SATURATED loop (docs/models.md §5, "Invariant
// ellipsoid of the saturated loop"): the Hu–Lin sector design (engine/saturated_lmi.h) as
// the candidate, and its proof on a slab cover of E_c in outward-rounded intervals.
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include <Eigen/Eigenvalues>

#include "engine/saturated_lmi.h"
#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"

namespace roasweep::pm {

using validated::CoverResult;
using validated::IMat;
using validated::LyapunovCertificate;

namespace {

// R(k) = kᵀp4ᵀ + p4 k (p4 = P e4): the symmetric part contributed by a row k in the last
// row of the dynamics, 2ζᵀP e4 kζ = ζᵀR(k)ζ.
IMat rank_two(const std::array<Interval, 4>& k, const Mat& P) {
  IMat R(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) R(i, j) = k[i] * Interval(P(j, 3)) + Interval(P(i, 3)) * k[j];
  return R;
}

}  // namespace

bool FlCertifier::prove_level_saturated(const LyapunovCertificate& cert, const Vec4& H, double c,
                                        CoverResult* result,
                                        const validated::CoverOptions& opt) const {
  using V4 = std::array<Interval, 4>;
  if (result) *result = CoverResult{};
  const double S = sat_limit_.lo;
  const V4 Hi = {Interval(H(0)), Interval(H(1)), Interval(H(2)), Interval(H(3))};
  // (3): sup over E_c of |Hζ| ≤ |TᵀH| radius(c) ≤ αS.
  if (!(cert.bound(cert.in_eta(Hi), c) <= S)) return false;
  // (2) at r = 1, n = 0 and its perturbations: −N(δ, w) = S0 − δ R(k) + w R(c_D) with
  // S0 = −(MᵀP + PM) − R(H − ℓ), k = H − ℓ + m_f.
  V4 g0, k;
  for (int i = 0; i < 4; ++i) {
    g0[i] = Hi[i] - c_lin_[i];
    k[i] = g0[i] + c_mf_[i];
  }
  const IMat IP(cert.P);
  IMat S0 = transpose(M_) * IP + IP * M_;
  for (auto& v : S0.a) v = -v;
  S0 = S0 - rank_two(g0, cert.P);
  Mat m = S0.mid();
  m = 0.5 * (m + m.transpose());
  const Eigen::LLT<Mat> llt(m);
  if (llt.info() != Eigen::Success) return false;
  const Mat X = Mat(llt.matrixL()).inverse().transpose();  // Xᵀ (mid S0) X ≈ I
  if (!X.allFinite()) return false;
  const IMat IX(X), IXt = transpose(IX);
  const IMat C0 = IXt * S0 * IX, C1 = IXt * rank_two(k, cert.P) * IX,
             C2 = IXt * rank_two(c_D_, cert.P) * IX;
  auto definite = [&](double delta, double w) {  // XᵀS0X − δ XᵀR(k)X + w XᵀR(c_D)X ≻ 0
    IMat C(4, 4);
    for (std::size_t i = 0; i < C.a.size(); ++i)
      C.a[i] = C0.a[i] - Interval(delta) * C1.a[i] + Interval(w) * C2.a[i];
    return validated::gershgorin_lower(C) > 0.0;
  };
  if (!definite(0.0, 0.0)) return false;

  auto eta = [&](const V4& a) {
    const auto v = cert.in_eta(a);
    return V4{v[0], v[1], v[2], v[3]};
  };
  auto neg = [](V4 v) {
    for (auto& x : v) x = -x;
    return v;
  };
  const V4 e = eta(c_E_), dD = eta(c_D_);
  const V4 z1 = eta(V4{Interval(1.0), Interval(0.0), Interval(0.0), Interval(0.0)});
  const validated::BallSlabs slabs(e, cert.radius(c));
  const auto fz1 = slabs.form(z1), fmz1 = slabs.form(neg(z1)), fD = slabs.form(dD),
             fmD = slabs.form(neg(dD));
  auto test = [&](const Interval& range) {
    const auto sl = slabs.slab(range);
    if (sl.empty) return true;  // misses the ball, hence E_c
    const auto q = q_of(range);  // (b), (c)
    if (!q) return false;
    const double y = (Interval(std::max({0.0, slabs.max(sl, fz1), slabs.max(sl, fmz1)})) +
                      Interval(q->mag())).hi;
    if (!(y < y_limit_)) return false;  // (d)
    Interval ad[3];
    a_derivs(*q, ad, 2);
    if (!(ad[1].lo > 0)) return false;
    const Interval inv = Interval(1.0) / ad[1];
    const Interval delta = ad[1] / a1_ - Interval(1.0);  // 1/r − 1
    const Interval hr = ad[2] * a1_ * sqr(inv);          // h r
    const double Dmax = std::max({0.0, slabs.max(sl, fD), slabs.max(sl, fmD)});
    const double w = (abs(hr) * Interval(Dmax)).hi;      // |h r D| ≤ w on the slab
    if (!std::isfinite(w) || !delta.is_finite()) return false;
    for (double dl : {delta.lo, delta.hi})
      for (double ww : {-w, w})
        if (!definite(dl, ww)) return false;
    return true;
  };
  const auto all = slabs.slab(Interval::entire());
  const double eb = std::max(slabs.max(all, e), slabs.max(all, neg(e)));
  const CoverResult r = validated::cover_range(Interval(-eb, eb), test, opt);
  if (result) *result = r;
  return r.proven;
}

std::vector<double> FlCertifier::saturated_margins() const {
  const Mat Mm = M_.mid();
  const double decay = -eigenvalues(Mm).real().maxCoeff();
  if (!(decay > 0)) return {};
  // One margin: of 0.2 and 0.6 × the decay rate, 0.2 gave the larger interval on each of 75
  // Fig. 5 points (5 media × 5 slew rates × β ∈ {1e-8, 1e-6, 3.16e-6}), so the second design
  // (half the cost) is not made.
  return {0.2 * decay};
}

FlCertifier::Proof FlCertifier::prove_saturated(const Mat& P, const Vec4& H) const {
  Proof pr;
  pr.design = 3;
  pr.H = H;
  auto cert = validated::prove_lyapunov(M_, P);  // (1)
  if (!cert) return pr;
  pr.cert = std::move(*cert);
  const double S = sat_limit_.lo;
  const std::array<Interval, 4> Hi = {Interval(H(0)), Interval(H(1)), Interval(H(2)), Interval(H(3))};
  const double bh = pr.cert.bound(pr.cert.in_eta(Hi), 1.0);
  const double c_max = (S / bh) * (S / bh) * (1.0 - 1e-9);  // (3) allows no more
  pr.level_linear = c_max;
  validated::CoverOptions opt;
  opt.max_boxes = 400;
  const auto lvl = validated::largest_proven_level(
      [&](double c) {
        CoverResult r;
        const bool ok = prove_level_saturated(pr.cert, pr.H, c, &r, opt);
        if (ok) pr.boxes = r.tested;
        return ok;
      },
      c_max, 0.05, 12);
  if (!lvl) return pr;
  pr.level = lvl->level;
  pr.proofs = lvl->proofs;
  pr.low = line_bound(pr.cert, pr.level, -1);
  pr.high = line_bound(pr.cert, pr.level, +1);
  return pr;
}

std::vector<FlCertifier::Proof> FlCertifier::saturated_proofs(std::span<const double> eps) const {
  // The candidates: the Hu–Lin design for the linearised loop (r = 1, n = 0), then made
  // robust to the nonlinear terms: the saturated vertex M + e4 (H − ℓ + δ(H − ℓ + m_f) − w D)
  // at the corners of the (δ, w) box that the first design's ellipsoid spans (δ = 1/r − 1,
  // w = h r D over its E and D ranges, floating-point estimates), reaching along the line's
  // initial states ζ0(±x̂)/x̂ rather than e1; that robust ellipsoid is proven.
  std::vector<Proof> out;
  const Mat Mm = M_.mid();
  const Vec l = ell();
  const Vec b = Vec::Unit(4, 3);
  const Mat A0 = Mm - b * l.transpose();  // the loop with the input removed: M = A0 + e4 ℓ
  const double S = sat_limit_.lo;
  Vec lE(4), lD(4), kmf(4);
  for (int i = 0; i < 4; ++i) {
    lE(i) = c_E_[i].mid();
    lD(i) = c_D_[i].mid();
    kmf(i) = c_mf_[i].mid() - c_lin_[i].mid();
  }
  // E = a(q) within half its range on the q domain (the preimage must exist: (b)–(c)).
  Interval ad_lo[1], ad_hi[1];
  a_derivs(Interval(qdom_.lo), ad_lo, 0);
  a_derivs(Interval(qdom_.hi), ad_hi, 0);
  const double e_room = 0.5 * std::min(-ad_lo[0].hi, ad_hi[0].lo);
  if (!(e_room > 0)) return out;
  const validated::OutputLimit lim[1] = {{lE, e_room}};
  for (double ep : eps) {
    // Round 0: the linearised design; its ellipsoid sets the (δ, w) box and the directions.
    auto d0 = validated::design_saturated_ellipsoid(A0, b, l, S, Vec::Unit(4, 0), ep, {}, lim, 0.3);
    if (!d0) continue;
    const auto ldl = d0->P.ldlt();
    const double Emax = std::sqrt(lE.dot(ldl.solve(lE))), Dmax = std::sqrt(lD.dot(ldl.solve(lD)));
    // (floating point, sampled over its q range: only the candidate depends on it)
    double ql = q_point(-Emax), qh = q_point(Emax);
    if (std::isnan(ql)) ql = qdom_.lo;
    if (std::isnan(qh)) qh = qdom_.hi;
    double dlo = 0, dhi = 0, hrm = 0;
    for (int k = 0; k <= 32; ++k) {
      double a[4];
      plant_.a_derivs(ql + (qh - ql) * k / 32.0, a);
      if (!(a[1] > 0)) continue;
      dlo = std::min(dlo, a[1] / plant_.a1 - 1.0);
      dhi = std::max(dhi, a[1] / plant_.a1 - 1.0);
      hrm = std::max(hrm, std::abs(a[2] * plant_.a1 / (a[1] * a[1])));
    }
    const double w = hrm * Dmax;
    if (!std::isfinite(w)) continue;
    const double xr = std::min(d0->reach, 0.9 * std::min(-qdom_.lo, qdom_.hi));
    Mat dir(4, 2);
    dir.col(0) = initial_zeta(xr) / xr;
    dir.col(1) = initial_zeta(-xr) / xr;
    // Round 1: robust to the box (scaled down when its LMIs are infeasible), then proven.
    for (double shrink : {1.0, 0.6, 0.35}) {
      std::vector<validated::SectorVertex> vx;
      for (double dl : {dlo, dhi})
        for (double ww : {-w, w})
          vx.push_back({shrink * (dl * kmf - ww * lD), 1.0 + shrink * dl});
      // Stopped at a relative gap of 0.3: a point of the central path with slack in every
      // inequality.
      const auto d = validated::design_saturated_ellipsoid(A0, b, l, S, dir, ep, vx, lim, 0.3);
      if (!d) continue;
      Proof pr = prove_saturated(d->P, Vec4(d->H));
      if (pr.level > 0) out.push_back(std::move(pr));
      break;
    }
  }
  return out;
}

std::optional<CertifiedInterval> PmClosedLoop::certified_interval_saturated(long max_steps) const {
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (sat_steps_ == max_steps) return sat_;
  sat_steps_ = max_steps;
  sat_.reset();
  if (printed_sign_) return sat_;
  const double stroke = plant_.p.stroke_m > 0 ? plant_.p.stroke_m : std::numeric_limits<double>::infinity();
  FlCertifier fc(plant_, K_, stroke);
  fc.set_saturated(true);
  if (!(max_steps > 0)) {
    sat_ = fc.certify();  // throws nothing by design (certified_interval)
    return sat_;
  }
  try {
    FlCertifier::ExtendOptions opt;
    opt.max_steps = max_steps;
    sat_ = fc.certify_extended(opt);
  } catch (const std::exception&) {
    sat_ = fc.certify();
  }
  return sat_;
}

}  // namespace roasweep::pm
