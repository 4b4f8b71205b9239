#include "engine/validated_flow.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/validated_flow_detail.h"

namespace roasweep::validated {

namespace {

using detail::exp_upper;
using detail::lognorm_bound;
using detail::PNorm;

}  // namespace

std::optional<LyapunovCertificate> norm_certificate(const Mat& W_in) {
  const Mat W = 0.5 * (W_in + W_in.transpose());
  if (!W.allFinite() || !prove_positive_definite(IMat(W))) return std::nullopt;
  const Eigen::LLT<Mat> llt(W);
  if (llt.info() != Eigen::Success) return std::nullopt;
  LyapunovCertificate c;
  c.P = W;
  c.T = Mat(llt.matrixL()).inverse().transpose();
  if (!c.T.allFinite()) return std::nullopt;
  const IMat IT(c.T);
  c.g = gershgorin_lower(transpose(IT) * IMat(W) * IT);
  if (!(c.g > 0)) return std::nullopt;
  return c;
}

double p_norm_upper(const Mat& P, std::span<const Interval> u) {
  const PNorm pn(P);
  return pn.ok() ? pn.upper(u) : INFINITY;
}

namespace {

using detail::axis_extents;
using detail::norm_conversion;

// A validated integration in progress: the RK4 reference node z and the proven bound e of
// the error's norm (nc's P) around it, advanced one validated step at a time (the method:
// engine/validated_flow.h).
class FlowTube {
 public:
  FlowTube(const FlowModel& model, const LyapunovCertificate& nc, const PNorm& pn, const PNorm& pt,
           double kappa, double c, const Vec& z0, double r0)
      : model_(model), pn_(pn), pt_(pt), P_(nc.P), n_(model.n), kappa_(kappa),
        sqrt_c_(sqrt(Interval(c)).lo), ax_(axis_extents(nc, model.n)),
        z_(z0.data(), z0.data() + model.n), e_(r0) {
    const Eigen::LLT<Mat> llt(P_);
    Linv_ = Mat(llt.matrixL()).inverse();
    for (auto* v : {&f_, &k1_, &k2_, &k3_, &k4_, &tmp_, &zn_, &g_}) v->resize(n_);
    for (auto* v : {&Z_, &H_, &B_, &F_, &D_, &Q_}) v->resize(n_);
    JH_.resize(n_ * n_);
    JB_.resize(n_ * n_);
  }

  double e() const { return e_; }

  // The node and its error ball proven inside E_c: |z|_target + κ e ≤ √c.
  bool inside() {
    for (int i = 0; i < n_; ++i) Z_[i] = Interval(z_[i]);
    return (Interval(pt_.upper(Z_)) + Interval(kappa_) * Interval(e_)).hi <= sqrt_c_;
  }

  // One validated step of size h from (z, e); nullptr on success (the next node and its
  // bound are taken by accept()), else why it failed (the caller halves h).
  const char* step(double h) {
    double d = 0.0, jump = 0.0;
    if (const char* why = reference_arc(h, d, jump)) return why;
    return detail::confirm_tube(model_, H_, ax_, P_, Linv_, e_, h, d, jump, B_, JB_, e_next_);
  }

  void accept() {
    z_ = zn_;
    e_ = e_next_;
  }

 private:
  void rk4(double h) {
    model_.f_point(z_.data(), k1_.data());
    for (int i = 0; i < n_; ++i) tmp_[i] = z_[i] + 0.5 * h * k1_[i];
    model_.f_point(tmp_.data(), k2_.data());
    for (int i = 0; i < n_; ++i) tmp_[i] = z_[i] + 0.5 * h * k2_[i];
    model_.f_point(tmp_.data(), k3_.data());
    for (int i = 0; i < n_; ++i) tmp_[i] = z_[i] + h * k3_[i];
    model_.f_point(tmp_.data(), k4_.data());
    for (int i = 0; i < n_; ++i) zn_[i] = z_[i] + h / 6.0 * (k1_[i] + 2 * k2_[i] + 2 * k3_[i] + k4_[i]);
  }

  // The RK4 step and the quadratic arc through its nodes: d bounds the arc's defect and jump
  // the gap between the arc's end and the next node (both in the error's norm).
  const char* reference_arc(double h, double& d, double& jump) {
    const Interval T(0.0, h), T2 = Interval(0.5) * sqr(T), Hh(h);
    rk4(h);
    for (int i = 0; i < n_; ++i) {
      f_[i] = k1_[i];
      g_[i] = 2.0 * (zn_[i] - z_[i] - h * f_[i]) / (h * h);
      if (!std::isfinite(g_[i])) return "reference not finite";
      Z_[i] = Interval(z_[i]);
      H_[i] = Z_[i] + T * Interval(f_[i]) + T2 * Interval(g_[i]);  // the quadratic arc's hull
    }
    if ((model_.admissible && !model_.admissible(H_)) || !model_.jac_box(H_, JH_.data()) ||
        !model_.f_box(Z_, F_.data()))
      return "reference left the admissible set";
    // defect δ(τ) ∈ (f_k − F(z_k)) + τ (g_k − J(H) f_k) − ½τ² J(H) g_k
    for (int i = 0; i < n_; ++i) {
      Interval jf(0.0), jg(0.0);
      for (int j = 0; j < n_; ++j) {
        jf += JH_[i * n_ + j] * Interval(f_[j]);
        jg += JH_[i * n_ + j] * Interval(g_[j]);
      }
      D_[i] = (Interval(f_[i]) - F_[i]) + T * (Interval(g_[i]) - jf) - T2 * jg;
      Q_[i] = Z_[i] + Hh * Interval(f_[i]) + Interval(0.5) * sqr(Hh) * Interval(g_[i]) - Interval(zn_[i]);
    }
    d = pn_.upper(D_);
    jump = pn_.upper(Q_);
    return nullptr;
  }

  const FlowModel& model_;
  const PNorm& pn_;  // the error's norm
  const PNorm& pt_;  // the target's norm
  const Mat& P_;
  const int n_;
  const double kappa_;
  const double sqrt_c_;
  const std::vector<double> ax_;
  Mat Linv_;
  std::vector<double> z_, f_, k1_, k2_, k3_, k4_, tmp_, zn_, g_;
  std::vector<Interval> Z_, H_, B_, F_, D_, Q_, JH_, JB_;
  double e_;
  double e_next_ = 0.0;
};

}  // namespace

FlowResult prove_flow_enters(const FlowModel& model, const LyapunovCertificate& cert, double c,
                             const Vec& z0, double r0, const FlowOptions& opt) {
  FlowResult res;
  const LyapunovCertificate& nc = opt.norm ? *opt.norm : cert;
  const PNorm pn(nc.P), pt(cert.P);
  if (!pn.ok() || !pt.ok() || !(c > 0) || !(r0 >= 0)) {
    res.failed = "bad input";
    return res;
  }
  double kappa = 1.0;  // |u|_target ≤ κ |u|_W (κ = 1 for the same matrix)
  if (opt.norm) {
    kappa = norm_conversion(nc.P, cert.P);
    if (std::isnan(kappa)) {
      res.failed = "norm conversion not proven";
      return res;
    }
  }
  FlowTube tube(model, nc, pn, pt, kappa, c, z0, r0);
  if (tube.inside()) {
    res.proven = true;
    res.e_end = tube.e();
    return res;
  }
  double h = opt.h;
  const double h_min = opt.h / 4;
  double t = 0.0;
  long k = 0;
  while (k < opt.max_steps && t < opt.t_max) {
    const char* why = tube.step(h);
    ++k;
    if (why) {
      if (h * 0.5 < h_min) {
        res.failed = why;
        res.steps = k;
        res.e_end = tube.e();
        return res;
      }
      h *= 0.5;
      continue;
    }
    tube.accept();
    t += h;
    h = std::min(opt.h, 1.25 * h);
    res.steps = k;
    res.e_max = std::max(res.e_max, tube.e());
    if (!std::isfinite(tube.e())) {
      res.failed = "error bound not finite";
      return res;
    }
    if (k % opt.check_every == 0 && tube.inside()) {
      res.proven = true;
      res.t_enter = t;
      res.e_end = tube.e();
      return res;
    }
  }
  res.steps = k;
  res.failed = "horizon reached";
  res.e_end = tube.e();
  return res;
}

}  // namespace roasweep::validated
