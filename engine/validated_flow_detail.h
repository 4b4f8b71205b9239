// Building blocks of the validated flows (engine/validated_flow.cpp and
// engine/validated_segment.cpp): norms over boxes, the proven logarithmic-norm bound, the
// exponential's upper bound and the norm conversion. Internal to the engine.
#pragma once
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "engine/interval.h"
#include "engine/linalg.h"
#include "engine/validated.h"
#include "engine/validated_flow.h"

namespace roasweep::validated::detail {

// |u|_P over boxes: P = LLᵀ + R with L a double Cholesky factor and R the rounding residual
// enclosed in intervals, so |u|_P² ≤ |Lᵀu|² + ‖R‖_F |u|² (both in interval arithmetic).
class PNorm {
 public:
  explicit PNorm(const Mat& P) : n_(static_cast<int>(P.rows())) {
    const Eigen::LLT<Mat> llt(P);
    L_ = llt.matrixL();
    if (llt.info() != Eigen::Success || !L_.allFinite()) {
      ok_ = false;
      return;
    }
    Interval r2(0.0);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) {
        Interval s(P(i, j));
        for (int k = 0; k < n_; ++k) s -= Interval(L_(i, k)) * Interval(L_(j, k));
        r2 += sqr(s);
      }
    rnorm_ = sqrt(r2).hi;
  }
  bool ok() const { return ok_; }
  double upper(std::span<const Interval> u) const {
    Interval q(0.0), u2(0.0);
    for (int j = 0; j < n_; ++j) {
      Interval s(0.0);  // (Lᵀu)_j = Σ_i L_ij u_i
      for (int i = j; i < n_; ++i) s += Interval(L_(i, j)) * u[i];
      q += sqr(s);
      u2 += sqr(u[j]);
    }
    const Interval t = q + Interval(rnorm_) * u2;  // exactly ≥ 0; rounding may cross 0
    return sqrt(Interval(std::max(0.0, t.lo), t.hi)).hi;
  }

 private:
  int n_;
  Mat L_;
  double rnorm_ = 0.0;
  bool ok_ = true;
};

// A proven t with JᵀP + PJ ≺ 2tP for every J of the interval matrix (the P-logarithmic
// norm bound); NaN when the proof fails.
inline double lognorm_bound(const IMat& J, const Mat& P, const Mat& Linv) {
  const int n = J.rows;
  const Mat Jm = J.mid();
  const Mat S = Linv * (Jm.transpose() * P + P * Jm) * Linv.transpose() * 0.5;
  const Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) return NAN;
  const double lam = es.eigenvalues().maxCoeff();
  Mat Jr(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Jr(i, j) = J(i, j).rad();
  const Mat Pa = P.cwiseAbs();
  const double rad = (Linv.cwiseAbs() * (Jr.transpose() * Pa + Pa * Jr) * Linv.cwiseAbs().transpose()).norm();
  double t = lam + rad + 1e-9 * std::abs(lam) + 1e-12;
  const IMat IP(P);
  const IMat S2 = transpose(J) * IP + IP * J;
  for (int attempt = 0; attempt < 4; ++attempt) {
    IMat C(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) C(i, j) = Interval(2.0) * Interval(t) * IP(i, j) - S2(i, j);
    if (prove_positive_definite(C)) return t;
    t += std::max(1e-6 * std::abs(t), rad + 1e-9) * (1 << (2 * attempt));
  }
  return NAN;
}

// Upper bound of exp(x) given as a double upper bound x of the exponent. For x > 1:
// exp(x) = exp(y)^(2^k), y = x/2^k ≤ 2^-8 exact (a power of two), exp(y) ≤ Σ_{j≤6} y^j/j!
// + 2 y^7/7! (Taylor's remainder e^θ y^7/7!, e^θ ≤ 2), squared k times in intervals
// (+inf past the range of doubles).
inline double exp_upper(double x) {
  if (std::isnan(x)) return NAN;
  if (x > 1.0) {
    if (!std::isfinite(x)) return INFINITY;
    int k = 0;
    double y = x;
    while (y > 0x1p-8) y *= 0.5, ++k;
    const Interval Y(y);
    Interval E(2.0);  // the remainder's factor 2, then Horner from the top
    for (int j = 7; j >= 1; --j) E = Interval(1.0) + Y * E / Interval(static_cast<double>(j));
    for (int i = 0; i < k && std::isfinite(E.hi); ++i) E = sqr(Interval(E.hi));
    return std::isfinite(E.hi) ? E.hi : INFINITY;
  }
  const Interval X(x);
  if (x >= 0) return (Interval(1.0) + X + sqr(X)).hi;          // Σ_{k≥2} x^k/k! ≤ x² (x ≤ 1)
  if (x >= -1) return (Interval(1.0) + X + Interval(0.5) * sqr(X)).hi;  // alternating tail ≤ 0
  return 1.0;  // exp(x) ≤ 1 for x ≤ 0
}

// κ with |u|_target ≤ κ |u|_W, proven by κ² W − target ≻ 0; NaN when not proven.
inline double norm_conversion(const Mat& W, const Mat& target) {
  const int n = static_cast<int>(W.rows());
  const Mat Lw = Mat(Eigen::LLT<Mat>(W).matrixL()).inverse();
  const Eigen::SelfAdjointEigenSolver<Mat> es(Lw * target * Lw.transpose(), Eigen::EigenvaluesOnly);
  double k2 = es.eigenvalues().maxCoeff() * (1 + 1e-6) + 1e-300;
  bool ok = false;
  for (int a = 0; a < 6 && !ok; ++a, k2 *= 1.01) {
    IMat C(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) C(i, j) = Interval(k2) * Interval(W(i, j)) - Interval(target(i, j));
    ok = prove_positive_definite(C);
  }
  return ok ? sqrt(Interval(k2)).hi : NAN;
}

// The proven extent of the unit ball of nc's norm along each axis.
inline std::vector<double> axis_extents(const LyapunovCertificate& nc, int n) {
  std::vector<double> ax(n);
  for (int i = 0; i < n; ++i) {
    std::vector<Interval> e(n, Interval(0.0));
    e[i] = Interval(1.0);
    ax[i] = nc.bound(nc.in_eta(e), 1.0);
  }
  return ax;
}

// The largest proven P-log-norm bound of model.jac_branches' matrices on the box B: by the
// log-norm's convexity a bound over their convex hull (NaN when not admissible or not
// proven). JB: scratch, resized.
inline double branch_lognorm(const FlowModel& model, std::span<const Interval> B, const Mat& P, const Mat& Linv,
                             std::vector<Interval>& JB) {
  const int n = static_cast<int>(B.size());
  JB.resize(static_cast<std::size_t>(FlowModel::kMaxBranches * n * n));
  const int k = model.jac_branches(B, JB.data());
  if (k <= 0) return NAN;
  double mu = -INFINITY;
  for (int b = 0; b < k; ++b) {
    IMat J(n, n);
    for (int i = 0; i < n * n; ++i) J.a[i] = JB[b * n * n + i];
    const double mb = lognorm_bound(J, P, Linv);
    if (std::isnan(mb)) return NAN;
    mu = std::max(mu, mb);
  }
  return mu;
}

// The a-priori bound Ē of the error over a step of length h, from the bound e at its start
// and the defect bound d: the tube (the step's hull H widened by Ē along the extents ax) is
// checked admissible and its interval Jacobian's P-log-norm bounded, and Ē is confirmed
// when the error cannot reach it within the step. On success the bound at the next node
// (plus `jump`) is in e_next and the result is nullptr; else why not. B and JB are the
// caller's scratch (n and n·n entries). Why Ē bounds the error on the whole step: ε is
// continuous; were ε > Ē somewhere in the step, at the first τ* with ε(τ*) = Ē the solution
// is in the tube on [0, τ*], so D⁺ε ≤ μ ε + d there and ε(τ*) ≤ e G + d τ* G ≤ esup < Ē
// (G = max(1, e^{μh}) ≥ e^{μτ}), a contradiction. muh_max only limits the search: the bound
// e^{μh} is exact for any μh (exp_upper).
inline const char* confirm_tube(const FlowModel& model, std::span<const Interval> H,
                                std::span<const double> ax, const Mat& P, const Mat& Linv, double e,
                                double h, double d, double jump, std::vector<Interval>& B,
                                std::vector<Interval>& JB, double& e_next, bool branches = false,
                                double muh_max = 1.0) {
  const int n = static_cast<int>(H.size());
  const Interval Hh(h);
  double ebar = e * 1.01 + 2.0 * d * h + 1e-300;
  for (int attempt = 0; attempt < 4; ++attempt) {
    for (int i = 0; i < n; ++i) B[i] = H[i] + Interval(-ebar, ebar) * Interval(ax[i]);
    if ((model.admissible && !model.admissible(B)) || !model.jac_box(B, JB.data()))
      return "tube left the admissible set";
    IMat J(n, n);
    for (int i = 0; i < n * n; ++i) J.a[i] = JB[i];
    double mu = lognorm_bound(J, P, Linv);
    if (branches) {  // the smaller of two proven bounds (NaN: that one not proven)
      const double mb = branch_lognorm(model, B, P, Linv, JB);
      if (std::isnan(mu) || mb < mu) mu = mb;
    }
    if (!std::isfinite(mu)) return "log-norm bound failed";
    const double muh = (Interval(mu) * Hh).hi;
    if (muh > muh_max) return "step too large for the log-norm";  // a limit of the search, not of the bound
    const double E = exp_upper(muh), G = std::max(1.0, E);
    const double esup = (Interval(e) * Interval(G) + Interval(d) * Hh * Interval(G)).hi;
    if (esup < ebar) {
      e_next = (Interval(e) * Interval(E) + Interval(d) * Hh * Interval(G) + Interval(jump)).hi;
      return nullptr;
    }
    ebar = 1.5 * esup;
  }
  return "a-priori bound not confirmed";
}

}  // namespace roasweep::validated::detail
