// Seed 000's certified inner interval extended outward by validated integration of the
// nonlinear loop (engine/validated_flow.h): the loop as a validated flow model, the
// extension of each side until the flow provably enters the certified ellipsoid, and
// PmClosedLoop::certified_interval_extended (docs/certificates.md).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "models/pm_certificate.h"

namespace roasweep::pm {

// ------------------------------------------------------ extension by validated flow --

std::function<void(const double*, double*)> FlCertifier::point_rhs(double xi_tol_abs) const {
  const Mat Mm = M_.mid();
  const double S = sat_limit_.mid(), a1 = plant_.a1;
  return [this, Mm, S, a1, xi_tol_abs](const double* z, double* f) {
    const Vec4 zeta(z[0], z[1], z[2], z[3]);
    const double xi = xi_point(zeta, xi_tol_abs);
    double a[4];
    plant_.a_derivs(q_point(a1 * (z[0] - z[2])), a);
    const double dz = xi - std::clamp(xi, -S, S);
    const Vec4 lin = Mm * zeta;
    for (int i = 0; i < 4; ++i) f[i] = lin(i);
    f[3] -= dz * a[1] / a1;
  };
}

validated::FlowModel FlCertifier::flow_model() const {
  validated::FlowModel fm;
  fm.n = 4;
  fm.f_point = point_rhs();
  // ξ, its gradient and the deadzone over a box; false when not admissible
  struct Terms {
    Interval xi, grad[4], dz, dzp, ap, app;
  };
  auto terms = [this](std::span<const Interval> z, Terms& t, bool grad) {
    const Interval* zp = z.data();
    const Interval E = dot4(c_E_, zp), D = dot4(c_D_, zp), lin = dot4(c_lin_, zp), mf = dot4(c_mf_, zp);
    const auto q = q_of(E);  // (b), (c)
    if (!q) return false;
    if (!((abs(z[0] - *q)).hi < y_limit_)) return false;  // (d): y = x − q
    Interval ad[4];
    a_derivs(*q, ad, 3);
    if (!(ad[1].lo > 0)) return false;
    const Interval inv = Interval(1.0) / ad[1], a1s = sqr(a1_);
    const Interval u = a1_ * inv - Interval(1.0);
    const Interval v = ad[2] * a1s * sqr(inv) * inv;
    t.xi = lin + u * mf + v * sqr(D);
    t.ap = ad[1];
    t.app = ad[2];
    const Interval S = sat_limit_;
    // deadzone dz(ξ) = ξ − sat(ξ) for every level in [S.lo, S.hi]: increasing in ξ
    const Interval pos(std::max(0.0, (Interval(t.xi.lo) - Interval(S.hi)).lo),
                       std::max(0.0, (Interval(t.xi.hi) - Interval(S.lo)).hi));
    const Interval neg(std::min(0.0, (Interval(t.xi.lo) + Interval(S.lo)).lo),
                       std::min(0.0, (Interval(t.xi.hi) + Interval(S.hi)).hi));
    t.dz = pos + neg;
    if (t.xi.lo > -S.lo && t.xi.hi < S.lo) t.dzp = Interval(0.0);
    else if (t.xi.lo > S.hi || t.xi.hi < -S.hi) t.dzp = Interval(1.0);
    else t.dzp = Interval(0.0, 1.0);
    if (grad) {
      const Interval du = -(a1_ * ad[2] * sqr(inv) * inv);
      const Interval dv = a1s * (ad[3] * ad[1] - Interval(3.0) * sqr(ad[2])) * sqr(sqr(inv)) * inv;
      const Interval cE = mf * du + sqr(D) * dv, cD = Interval(2.0) * v * D;
      for (int j = 0; j < 4; ++j) t.grad[j] = c_lin_[j] + u * c_mf_[j] + cE * c_E_[j] + cD * c_D_[j];
    }
    return true;
  };
  fm.f_box = [this, terms](std::span<const Interval> z, Interval* f) {
    Terms t;
    if (!terms(z, t, false)) return false;
    for (int i = 0; i < 4; ++i) {
      Interval s(0.0);
      for (int j = 0; j < 4; ++j) s += M_(i, j) * z[j];
      f[i] = s;
    }
    f[3] -= t.dz * t.ap / a1_;  // (sat(ξ) − ξ)/r
    return true;
  };
  fm.jac_box = [this, terms](std::span<const Interval> z, Interval* J) {
    Terms t;
    if (!terms(z, t, true)) return false;
    for (int i = 0; i < 16; ++i) J[i] = M_.a[i];
    if (t.dzp.hi == 0.0 && t.dz.lo == 0.0 && t.dz.hi == 0.0) return true;  // unsaturated
    // ∂/∂ζ_j of −dz(ξ) a′(q)/a′(0), ∂q/∂ζ = c_E/a′(q)
    const Interval h = t.app / t.ap;
    for (int j = 0; j < 4; ++j)
      J[12 + j] -= (t.dzp * t.ap * t.grad[j] + t.dz * h * c_E_[j]) / a1_;
    return true;
  };
  // (b)–(d) are checked by f_box and jac_box themselves (fm.admissible left empty)
  return fm;
}

bool FlCertifier::branch_jacobian(std::span<const Interval> z, int branch, Interval* J) const {
  const Interval E = dot4(c_E_, z.data()), D = dot4(c_D_, z.data());
  const auto q = q_of(E);  // (b), (c)
  if (!q || !((abs(z[0] - *q)).hi < y_limit_)) return false;  // (d): y = x − q
  Interval ad[4], am[4];
  a_derivs(*q, ad, 3);
  if (!(ad[1].lo > 0)) return false;
  for (int i = 0; i < 16; ++i) J[i] = M_.a[i];
  if (branch == 0) return true;
  // a′ and a″ also by their centred forms a^(k)(qm) + a^(k+1)(Q)(Q − qm), intersected with
  // the direct (interval Horner) enclosures, which overestimate by an order of magnitude
  const double qm = q->mid();
  a_derivs(Interval(qm), am, 2);
  const Interval dq = *q - Interval(qm);
  ad[2] = intersect(ad[2], am[2] + ad[3] * dq);
  ad[1] = intersect(ad[1], am[1] + ad[2] * dq);
  // ∂g4/∂ζ = (1 − ρ)(c_E + (α − σ)e2) − αe4 + k_E c_E + k_D c_D, with ρ′ = dρ/dE, w′ = dw/dE:
  // k_E = −ρ′(E + (α − σ)ζ2) − a′(0) w′ D² + branch·ρ′ αS, k_D = −2 a′(0) w D
  const Interval inv = Interval(1.0) / ad[1], as = alpha_ - sigma_;
  const Interval rho = ad[1] / a1_, drho = ad[2] * inv / a1_;
  const Interval w = ad[2] * sqr(inv), dw = (ad[3] * ad[1] - Interval(2.0) * sqr(ad[2])) * sqr(sqr(inv));
  const Interval kE = -drho * (E + as * z[1]) - a1_ * dw * sqr(D) + drho * Interval(branch) * sat_limit_;
  const Interval kD = -(Interval(2.0) * a1_ * w * D), cE = Interval(1.0) - rho + kE;
  for (int j = 0; j < 4; ++j) J[12 + j] = cE * c_E_[j] + kD * c_D_[j];
  J[13] += (Interval(1.0) - rho) * as;
  J[15] -= alpha_;
  return true;
}

FlCertifier::Rates FlCertifier::rates() const {
  const Mat Mm = M_.mid();
  const auto lam = eigenvalues(Mm);
  return {std::max({lam.cwiseAbs().maxCoeff(), plant_.sigma, plant_.p.alpha_per_s}), lam.real().cwiseAbs().minCoeff()};
}

validated::SegmentOptions FlCertifier::corner_segment_options(const ExtendOptions& opt, validated::FlowOptions fo,
                                                              double rate) const {
  validated::SegmentOptions so{fo, {}, {}, opt.corner_sharp, opt.corner_sharp ? opt.corner_split : 0};
  // A stiff loop (the fastest rate over stiff_ratio times the slowest mode's): the validated
  // step stiff_step / (the slowest rate), the reference's RK4 substeps corner_step / rate.
  const double slow = rates().slowest;
  if (opt.corner_sharp && opt.stiff_step > 0 && rate > opt.stiff_ratio * slow) {
    so.ref_h = fo.h;
    so.h_min = fo.h;
    so.flow.h = std::max(fo.h, opt.stiff_step / slow);
    so.stiff_growth = opt.stiff_growth;
    so.growth_time = 1.0 / slow;
  }
  return so;
}

FlCertifier::Extension FlCertifier::extend(const Proof& proof, int dir, double start,
                                           const ExtendOptions& opt) const {
  Extension ext;
  ext.bound = start;
  if (!(proof.level > 0)) return ext;
  // The target E_c must be forward invariant for the loop integrated below and lie in the
  // basin: proven here again for the proof's own matrix and level (the saturated loop's
  // sector conditions for design 3, (a)–(d) of the exactly linear loop otherwise), so a
  // target that is not proven (e.g. a level too large) extends nothing. The covers allow
  // more slabs than the level searches did, so every level those proved passes again.
  const bool target = proof.design == 3 ? prove_level_saturated(proof.cert, proof.H, proof.level)
                                        : prove_level(proof.cert, proof.level);
  if (!target) return ext;
  const validated::FlowModel fm = flow_model();
  const Mat Mm = M_.mid();
  const double rate = rates().fastest;
  validated::FlowOptions fo;
  fo.h = (opt.corner ? opt.corner_step : 0.25) / rate;
  fo.t_max = opt.t_max_s;
  fo.max_steps = static_cast<long>(opt.t_max_s / fo.h) + 1;
  fo.check_every = 4;
  // Two norms for the error bound: the ellipsoid's own P, and the Lyapunov matrix W of M
  // (MᵀW + WM = −I), round in the loop's own time scales (P is thin along ξ, so its
  // log-norm on saturated arcs is large); a piece is tried in W first, then in P.
  const auto wc = validated::norm_certificate(lyapunov(Mm, Mat::Identity(4, 4)));
  const double q_end = dir > 0 ? qdom_.hi : -qdom_.lo;
  long used = 0;  // validated steps, proven or not
  double b = start, w = std::max(opt.min_piece_m, 0.05 * start);
  while (w >= opt.min_piece_m && b < 0.99 * q_end && b < opt.stop_at_m && used < opt.max_steps) {
    const double e = std::min(b + w, 0.99 * q_end);
    // ζ0 over X = dir·[b, e]: centre ζ0(mid), radius by the mean-value form ζ0′(X)(X − mid)
    const Interval X = dir > 0 ? Interval(b, e) : Interval(-e, -b);
    const double xm = X.mid();
    const Vec4 z0 = initial_zeta(xm);
    Interval ad[2];
    a_derivs(X, ad, 1);
    const Interval dX = X - Interval(xm);
    // ζ0(x) − ζ0(xm) = ζ0′(ξ)(x − xm): ζ0′ = (1, 0, 1 − a′/a′(0), 0), plus the rounding of
    // the double centre against the exact ζ0(xm)
    Interval a0[1];
    a_derivs(Interval(xm), a0, 0);
    const Interval z3m = Interval(xm) - a0[0] / a1_;
    const std::array<Interval, 4> diff = {dX, Interval(0.0),
                                          (Interval(1.0) - ad[1] / a1_) * dX + (z3m - Interval(z0(2))),
                                          Interval(0.0)};
    const Vec zc = z0;
    validated::FlowResult fr;
    for (int norm = wc ? 0 : 1; norm < 2 && !fr.proven && used < opt.max_steps; ++norm) {
      fo.norm = norm == 0 ? &*wc : nullptr;
      fo.max_steps = std::min<long>(static_cast<long>(opt.t_max_s / fo.h) + 1, opt.max_steps - used);
      const double r0 = validated::p_norm_upper(norm == 0 ? wc->P : proof.cert.P, diff);
      fr = opt.corner ? prove_piece_corner(proof, X, corner_segment_options(opt, fo, rate))
                      : validated::prove_flow_enters(fm, proof.cert, proof.level, zc, r0, fo);
      used += std::max<long>(fr.steps, 1);
    }
    if (fr.proven) {
      b = e;
      ++ext.pieces;
      ext.steps += fr.steps;
      ext.t_max = std::max(ext.t_max, fr.t_enter);
      w *= 2.0;
    } else {
      w *= 0.5;
    }
  }
  ext.bound = b;
  return ext;
}

std::optional<CertifiedInterval> FlCertifier::certify_extended(const ExtendOptions& opt) const {
  const Result r = certify_detail();
  if (!r.low || !r.high) return std::nullopt;
  auto ci = certify_from(r);
  const Extension lo = extend(*r.low, -1, r.low->low, opt);
  const Extension hi = extend(*r.high, +1, r.high->high, opt);
  const Rates rt = rates();
  const bool stiff = opt.corner_sharp && opt.stiff_step > 0 && rt.fastest > opt.stiff_ratio * rt.slowest;
  std::ostringstream os;
  os.precision(4);
  os << "; extended by validated integration of the saturated FL loop zeta' = M zeta + e4 (sat(xi) - xi)/r "
     << (!opt.corner ? "(RK4 reference, defect and P-log-norm bounds in outward-rounded interval arithmetic, "
                       "no stop event on the tube)"
         : opt.corner_sharp
             ? std::string("(each piece of the line carried as a segment z~ + u s + E across the saturation corner, "
                           "the kink by the branch Jacobians of sat, the log-norm and the defects bounded branch by "
                           "branch (their convex hull), the segment halved in flight where its bound grows; ") +
                   (stiff ? "a stiff loop (fastest rate > stiff_ratio x the slowest mode's): validated steps up to "
                            "stiff_step / the slowest rate, the reference in RK4 substeps; "
                          : "") +
                   "RK4 reference and secant sensitivity, defect and log-norm bounds in outward-rounded interval "
                   "arithmetic, no stop event on the tube)"
             : "(each piece of the line carried as a segment z~ + u s + E across the saturation corner, "
               "the kink by the hull of the branch Jacobians; RK4 reference and secant sensitivity, defect and "
               "P-log-norm bounds in outward-rounded interval arithmetic, no stop event on the tube)")
     << " until inside E_c: low "
     << ci.low * 1e3 << " -> " << lo.bound * 1e3 << " mm (" << lo.pieces << " pieces), high "
     << ci.high * 1e3 << " -> " << hi.bound * 1e3 << " mm (" << hi.pieces << " pieces), entry within "
     << std::max(lo.t_max, hi.t_max) << " s";
  ci.low = lo.bound;
  ci.high = hi.bound;
  ci.proof += os.str();
  return ci;
}

std::optional<CertifiedInterval> PmClosedLoop::certified_interval_extended(long max_steps) const {
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (ext_steps_ == max_steps) return ext_;
  ext_steps_ = max_steps;
  ext_.reset();
  if (printed_sign_ || !certified_interval()) return ext_;
  try {
    const double stroke = plant_.p.stroke_m > 0 ? plant_.p.stroke_m : std::numeric_limits<double>::infinity();
    FlCertifier::ExtendOptions opt;
    opt.max_steps = max_steps;
    ext_ = FlCertifier(plant_, K_, stroke).certify_extended(opt);
  } catch (const std::exception&) {
    ext_ = certified_interval();
  }
  return ext_;
}

}  // namespace roasweep::pm
