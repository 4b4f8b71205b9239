#include "engine/validated_segment.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "engine/validated_flow_detail.h"

namespace roasweep::validated {

namespace {

using detail::PNorm;

// A half of a segment waiting to be carried: its start time, step, node, sensitivity,
// error bound and depth of halving.
struct Part {
  double t = 0.0, h = 0.0;
  std::vector<double> z, s;
  double e = 0.0;
  int depth = 0;
  double u_lo = -1.0, u_hi = 1.0;  // the part's range of the start's u
};

// The segment's tube in progress: reference node z, sensitivity s and the proven bound e of
// |E|_N, advanced one validated step at a time (the method: engine/validated_segment.h).
class SegmentTube {
 public:
  SegmentTube(const FlowModel& model, const LyapunovCertificate& nc, const PNorm& pn, const PNorm& pt,
              double kappa, double c, const Vec& z0, const Vec& s0, double eps0, bool branches, double ref_h)
      : model_(model), pn_(pn), pt_(pt), P_(nc.P), n_(model.n), kappa_(kappa),
        branches_(branches && model.jac_branches), ref_h_(ref_h),
        sqrt_c_(sqrt(Interval(c)).lo), ax_(detail::axis_extents(nc, model.n)),
        z_(z0.data(), z0.data() + model.n), s_(s0.data(), s0.data() + model.n), e_(eps0) {
    Linv_ = Mat(Eigen::LLT<Mat>(P_).matrixL()).inverse();
    for (auto* v : {&zn_, &sn_, &f_, &p_, &g_, &q_}) v->resize(n_);
    for (auto* v : {&Z_, &Hs_, &Hr_, &B_, &F_, &D_, &Ds_, &Q_}) v->resize(n_);
    JH_.resize(n_ * n_);
    JR_.resize(n_ * n_);
    JB_.resize(n_ * n_);
  }

  double e() const { return e_; }
  Vec z() const { return Eigen::Map<const Vec>(z_.data(), n_); }
  Vec s() const { return Eigen::Map<const Vec>(s_.data(), n_); }

  // Both ends of the segment and their error balls proven inside E_c.
  bool inside() {
    double m = 0.0;
    for (int sign : {-1, 1}) {
      for (int i = 0; i < n_; ++i) Z_[i] = Interval(z_[i]) + Interval(sign) * Interval(s_[i]);
      m = std::max(m, pt_.upper(Z_));
    }
    return (Interval(m) + Interval(kappa_) * Interval(e_)).hi <= sqrt_c_;
  }

  const char* step(double h) {
    double d = 0.0, jump = 0.0;
    if (const char* why = reference_arc(h, d, jump)) return why;
    return detail::confirm_tube(model_, Hs_, ax_, P_, Linv_, e_, h, d, jump, B_, JB_, e_next_, branches_,
                                ref_h_ > 0 ? INFINITY : 1.0);
  }

  void accept() {
    z_ = zn_;
    s_ = sn_;
    e_ = e_next_;
  }

  // With ref_h: the last step's growth above stiff_growth (√c/κ) h / growth_time (√c/κ:
  // the error bound that alone would fill E_c).
  bool too_fast(const SegmentOptions& so, double h) const {
    return growth() > so.stiff_growth * (sqrt_c_ / kappa_) * h / so.growth_time;
  }

  // The last step's increase of the error bound, and |s|_N.
  double growth() const { return e_next_ - e_; }
  double s_norm() {
    for (int i = 0; i < n_; ++i) Z_[i] = Interval(s_[i]);
    return pn_.upper(Z_);
  }

  // The set {z + u s + E} is the union of its halves {z ± s′ + u′ s′ + E′}, s′ = s/2 and
  // z ± s′ rounded: |E′|_N ≤ e + |z ± s/2 − fl(z ± s′)|_N + 2 |s/2 − s′|_N (the rounding,
  // in intervals). The tube continues with the lower half; the upper one is returned.
  Part split(double t, double h, int depth) {
    Part up{t, h, std::vector<double>(n_), std::vector<double>(n_), 0.0, depth};
    std::vector<double> lo(n_);
    double r[2] = {0.0, 0.0};
    for (int sign : {-1, 1}) {
      std::vector<double>& zc = sign < 0 ? lo : up.z;
      for (int i = 0; i < n_; ++i) {
        up.s[i] = 0.5 * s_[i];
        zc[i] = z_[i] + sign * up.s[i];
        Z_[i] = Interval(z_[i]) + Interval(sign) * Interval(up.s[i]) - Interval(zc[i]);
        Q_[i] = Interval(0.5) * Interval(s_[i]) - Interval(up.s[i]);
      }
      r[sign > 0] = (Interval(pn_.upper(Z_)) + Interval(2.0) * Interval(pn_.upper(Q_))).hi;
    }
    up.e = (Interval(e_) + Interval(r[1])).hi;
    z_ = lo;
    s_ = up.s;
    e_ = (Interval(e_) + Interval(r[0])).hi;
    return up;
  }

  void set(const Part& p) {
    z_ = p.z;
    s_ = p.s;
    e_ = p.e;
  }

 private:
  // ż = f(z), ṡ = (f(z + s) − f(z − s))/2 at (z, s): the stage (kz, ks).
  void rhs(const double* z, const double* s, double* kz, double* ks) {
    tp_.resize(n_);
    tm_.resize(n_);
    fp_.resize(n_);
    fm_.resize(n_);
    for (int i = 0; i < n_; ++i) {
      tp_[i] = z[i] + s[i];
      tm_[i] = z[i] - s[i];
    }
    model_.f_point(z, kz);
    model_.f_point(tp_.data(), fp_.data());
    model_.f_point(tm_.data(), fm_.data());
    for (int i = 0; i < n_; ++i) ks[i] = 0.5 * (fp_[i] - fm_[i]);
  }

  // The next nodes (zn, sn) by RK4 from (z, s): one step of h, or with ref_h substeps of at
  // most ref_h (a guess either way); f, p the derivatives at the start.
  void rk4(double h) {
    const int m = ref_h_ > 0 ? std::max(1, static_cast<int>(std::ceil(h / ref_h_))) : 1;
    const double hs = h / m;
    std::vector<double> kz[4], ks[4], az(n_), as(n_);
    zn_ = z_;
    sn_ = s_;
    for (int sub = 0; sub < m; ++sub) {
      for (int k = 0; k < 4; ++k) {
        kz[k].resize(n_);
        ks[k].resize(n_);
        const double c = k == 0 ? 0.0 : (k == 3 ? hs : 0.5 * hs);
        for (int i = 0; i < n_; ++i) {
          az[i] = k == 0 ? zn_[i] : zn_[i] + c * kz[k - 1][i];
          as[i] = k == 0 ? sn_[i] : sn_[i] + c * ks[k - 1][i];
        }
        rhs(az.data(), as.data(), kz[k].data(), ks[k].data());
      }
      if (sub == 0)
        for (int i = 0; i < n_; ++i) {
          f_[i] = kz[0][i];
          p_[i] = ks[0][i];
        }
      for (int i = 0; i < n_; ++i) {
        zn_[i] += hs / 6.0 * (kz[0][i] + 2 * kz[1][i] + 2 * kz[2][i] + kz[3][i]);
        sn_[i] += hs / 6.0 * (ks[0][i] + 2 * ks[1][i] + 2 * ks[2][i] + ks[3][i]);
      }
    }
  }

  // The RK4 step and the quadratic arcs z̃(τ) = z + τf + ½τ²g, s(τ) = s + τp + ½τ²q through
  // its nodes; d bounds |δ_z|_N + |δ_s|_N over the step, jump the arcs' gap to the next nodes.
  const char* reference_arc(double h, double& d, double& jump) {
    const Interval T(0.0, h), T2 = Interval(0.5) * sqr(T), Hh(h), H2 = Interval(0.5) * sqr(Hh);
    rk4(h);
    for (int i = 0; i < n_; ++i) {
      g_[i] = 2.0 * (zn_[i] - z_[i] - h * f_[i]) / (h * h);
      q_[i] = 2.0 * (sn_[i] - s_[i] - h * p_[i]) / (h * h);
      if (!std::isfinite(g_[i]) || !std::isfinite(q_[i])) return "reference not finite";
      Z_[i] = Interval(z_[i]);
      const Interval zarc = Z_[i] + T * Interval(f_[i]) + T2 * Interval(g_[i]);
      const Interval sarc = Interval(s_[i]) + T * Interval(p_[i]) + T2 * Interval(q_[i]);
      Hs_[i] = zarc + Interval(-1.0, 1.0) * sarc;  // the segment's hull over the step
      Hr_[i] = zarc;                                // the reference arc's hull
    }
    if ((model_.admissible && !model_.admissible(Hs_)) || !model_.jac_box(Hs_, JH_.data()) ||
        !model_.f_box(Z_, F_.data()))
      return "segment left the admissible set";
    if (ref_h_ > 0) {
      if (!stiff_defect(T, T2, d)) return "segment left the admissible set";
    } else {
      defects(JH_.data(), T, T2);
      d = (Interval(pn_.upper(D_)) + Interval(pn_.upper(Ds_))).hi;
      if (branches_) {
        const auto [bz, bs] = branch_defect(Hs_, T, T2);
        d = std::min(d, (Interval(bz) + Interval(bs)).hi);
      }
    }
    for (int i = 0; i < n_; ++i) Q_[i] = Z_[i] + Hh * Interval(f_[i]) + H2 * Interval(g_[i]) - Interval(zn_[i]);
    jump = pn_.upper(Q_);
    for (int i = 0; i < n_; ++i)
      Q_[i] = Interval(s_[i]) + Hh * Interval(p_[i]) + H2 * Interval(q_[i]) - Interval(sn_[i]);
    jump = (Interval(jump) + Interval(pn_.upper(Q_))).hi;
    return nullptr;
  }

  // The defects' enclosures over the step for one Jacobian enclosure J (n·n) of the hull:
  // δ_z(τ) ∈ (f − F(z)) + τ(g − J f) − ½τ² J g and δ_s(τ) ∈ (J s − p) + τ(J p − q) + ½τ² J q
  // in D_ and Ds_.
  void defects(const Interval* J, const Interval& T, const Interval& T2) {
    for (int i = 0; i < n_; ++i) {
      Interval jf(0.0), jg(0.0), js(0.0), jp(0.0), jq(0.0);
      for (int j = 0; j < n_; ++j) {
        const Interval& a = J[i * n_ + j];
        jf += a * Interval(f_[j]);
        jg += a * Interval(g_[j]);
        js += a * Interval(s_[j]);
        jp += a * Interval(p_[j]);
        jq += a * Interval(q_[j]);
      }
      D_[i] = (Interval(f_[i]) - F_[i]) + T * (Interval(g_[i]) - jf) - T2 * jg;
      Ds_[i] = (js - Interval(p_[i])) + T * (jp - Interval(q_[i])) + T2 * jq;
    }
  }

  // Both defects are affine in the mean-value matrix, which lies in the convex hull of the
  // branches' matrices on the box: sup |δ_z|_N + sup |δ_s|_N ≤ the largest of each over the
  // branches: (that bound of |δ_z|_N, of |δ_s|_N), infinite when a branch is not admissible.
  std::pair<double, double> branch_defect(std::span<const Interval> box, const Interval& T, const Interval& T2) {
    JK_.resize(static_cast<std::size_t>(FlowModel::kMaxBranches * n_ * n_));
    const int k = model_.jac_branches(box, JK_.data());
    if (k <= 0) return {INFINITY, INFINITY};
    double dz = 0.0, ds = 0.0;
    for (int b = 0; b < k; ++b) {
      defects(JK_.data() + b * n_ * n_, T, T2);
      dz = std::max(dz, pn_.upper(D_));
      ds = std::max(ds, pn_.upper(Ds_));
    }
    return {dz, ds};
  }

  // With ref_h: d ≥ sup |δ_z|_N + sup |δ_s|_N with δ_z bounded by the Jacobian over the
  // reference arc's hull (f(z̃(τ)) − f(z_k) is a mean value on the chord, inside the arc's
  // hull) and δ_s by the one over the segment's hull; each the smaller of the interval
  // hull's and the branches' bound. False when the arc's hull is not admissible.
  bool stiff_defect(const Interval& T, const Interval& T2, double& d) {
    if (!model_.jac_box(Hr_, JR_.data())) return false;
    defects(JR_.data(), T, T2);
    double dz = pn_.upper(D_);
    defects(JH_.data(), T, T2);
    double ds = pn_.upper(Ds_);
    if (branches_) {
      dz = std::min(dz, branch_defect(Hr_, T, T2).first);
      ds = std::min(ds, branch_defect(Hs_, T, T2).second);
    }
    d = (Interval(dz) + Interval(ds)).hi;
    return true;
  }

  const FlowModel& model_;
  const PNorm& pn_;  // the error's norm
  const PNorm& pt_;  // the target's norm
  const Mat& P_;
  const int n_;
  const double kappa_;
  const bool branches_;
  const double ref_h_;
  const double sqrt_c_;
  const std::vector<double> ax_;
  Mat Linv_;
  std::vector<double> z_, s_, zn_, sn_, f_, p_, g_, q_, tp_, tm_, fp_, fm_;
  std::vector<Interval> Z_, Hs_, Hr_, B_, F_, D_, Ds_, Q_, JH_, JR_, JB_, JK_;
  double e_;
  double e_next_ = 0.0;
};

}  // namespace

FlowResult prove_segment_enters(const FlowModel& model, const LyapunovCertificate& cert, double c,
                                const Vec& z0, const Vec& s0, double eps0, const SegmentOptions& sopt) {
  FlowResult res;
  const FlowOptions& opt = sopt.flow;
  const LyapunovCertificate& nc = opt.norm ? *opt.norm : cert;
  const PNorm pn(nc.P), pt(cert.P);
  if (!pn.ok() || !pt.ok() || !(c > 0) || !(eps0 >= 0) || z0.size() != model.n || s0.size() != model.n) {
    res.failed = "bad input";
    return res;
  }
  double kappa = 1.0;  // |u|_target ≤ κ |u|_N
  if (opt.norm && std::isnan(kappa = detail::norm_conversion(nc.P, cert.P))) {
    res.failed = "norm conversion not proven";
    return res;
  }
  SegmentTube tube(model, nc, pn, pt, kappa, c, z0, s0, eps0, sopt.branches, sopt.ref_h);
  std::vector<Part> todo;  // the halves still to carry
  Part cur{0.0, opt.h};    // the part carried: its time, step, depth and range of u
  const bool stiff = sopt.ref_h > 0;
  const double h_min = stiff && sopt.h_min > 0 ? std::min(sopt.h_min, opt.h) : opt.h / 4;
  long k = 0;
  bool in = false;
  for (bool first = true; first || !todo.empty(); first = false) {
    if (!first) {
      cur = todo.back();
      todo.pop_back();
      tube.set(cur);
    }
    if (sopt.observe_part) sopt.observe_part(cur.u_lo, cur.u_hi);
    if (sopt.observe) sopt.observe(cur.t, tube.z(), tube.s(), tube.e());
    in = tube.inside();
    while (!in && k < opt.max_steps && cur.t < opt.t_max) {
      const char* why = tube.step(cur.h);
      ++k;
      if (stiff && !why && cur.h * 0.5 >= h_min && tube.too_fast(sopt, cur.h)) {
        cur.h *= 0.5;  // with ref_h: a step whose bound grows too fast is retried at h/2
        continue;
      }
      const double grown = stiff ? tube.growth() * (sopt.ref_h / cur.h) : tube.growth();  // per ref_h
      const bool grows = !why && cur.depth < sopt.max_split && grown > sopt.split_growth * tube.s_norm() &&
                         tube.e() < 0.5 * tube.s_norm();  // halving the segment pays
      if (grows || (why && cur.h * 0.5 < h_min && cur.depth < sopt.max_split)) {
        todo.push_back(tube.split(cur.t, cur.h, ++cur.depth));  // carry one half now, the other later
        todo.back().u_lo = 0.5 * (cur.u_lo + cur.u_hi);
        todo.back().u_hi = cur.u_hi;
        cur.u_hi = todo.back().u_lo;
        ++res.splits;
        if (sopt.observe_part) sopt.observe_part(cur.u_lo, cur.u_hi);
        if (sopt.observe) sopt.observe(cur.t, tube.z(), tube.s(), tube.e());
        in = tube.inside();
        continue;
      }
      if (why) {
        if (cur.h * 0.5 < h_min) {
          res.failed = why;
          break;
        }
        cur.h *= 0.5;
        continue;
      }
      tube.accept();
      cur.t += cur.h;
      cur.h = std::min(opt.h, 1.25 * cur.h);
      res.e_max = std::max(res.e_max, tube.e());
      if (sopt.observe) sopt.observe(cur.t, tube.z(), tube.s(), tube.e());
      if (!std::isfinite(tube.e())) {
        res.failed = "error bound not finite";
        break;
      }
      in = k % opt.check_every == 0 && tube.inside();
    }
    if (!in) break;
    res.t_enter = std::max(res.t_enter, cur.t);
  }
  res.steps = k;
  res.e_end = tube.e();
  res.proven = in;
  if (!in) res.t_enter = 0.0;
  if (!in && !*res.failed) res.failed = "horizon reached";
  return res;
}

}  // namespace roasweep::validated
