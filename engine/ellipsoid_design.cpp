#include "engine/ellipsoid_design.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "engine/barrier_step.h"
#include "engine/care.h"

namespace roasweep::validated {

namespace {

// Log-barrier Newton method for
//   minimise τ  s.t.  1 − dᵀPd ≥ 0,  G(P) = −(MᵀP + PM) − εI ⪰ 0,  P ≻ 0,
//                     τ b_k² − ℓ_kᵀP⁻¹ℓ_k ≥ 0   (k = 1..K)
// in variables (P upper triangle, τ); all inputs already scaled. Small fixed-capacity
// matrices (n ≤ 6): no heap allocation in the Newton loop.
constexpr int kMaxN = 6, kMaxM = kMaxN * (kMaxN + 1) / 2 + 1;
using SMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxN, kMaxN>;
using SVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxN, 1>;
using XVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxM, 1>;
using HMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxM, kMaxM>;

double trace_prod(const SMat& A, const SMat& B) { return (A.array() * B.transpose().array()).sum(); }

class BarrierSdp {
 public:
  BarrierSdp(const Mat& M, const Vec& d, std::span<const OutputLimit> out, double eps)
      : M_(M), d_(d), eps_(eps), n_(static_cast<int>(M.rows())) {
    for (const auto& o : out) out_.push_back({SVec(o.ell), o.limit});
    for (int i = 0; i < n_; ++i)
      for (int k = i; k < n_; ++k) {
        idx_[m_] = {i, k};
        SMat E = SMat::Zero(n_, n_);
        E(i, k) = 1.0;
        E(k, i) = 1.0;
        G_[m_] = -(M_.transpose() * E + E * M_);
        a_[m_] = d_(i) * d_(k) * (i == k ? 1.0 : 2.0);  // dᵀ E d
        ++m_;
      }
  }

  // Solves from the start point P0 (strictly feasible); returns the best P found.
  Mat solve(const Mat& P0) {
    XVec x(m_ + 1);
    pack(SMat(P0), x);
    double tau0 = 0;
    const SMat P0inv = SMat(P0).inverse();
    for (const auto& o : out_) tau0 = std::max(tau0, o.ell.dot(P0inv * o.ell) / (o.limit * o.limit));
    x(m_) = 2.0 * tau0 + 1e-300;
    const double nb = 1.0 + 2.0 * n_ + static_cast<double>(out_.size());  // barrier degree
    double t = nb / x(m_);
    XVec best = x;
    for (int outer = 0; outer < 12; ++outer) {
      if (!centre(x, t)) break;
      best = x;
      if (nb / t < 1e-3 * x(m_)) break;  // P's shape only guides the proof
      t *= 10.0;
    }
    return Mat(unpack(best));
  }

 private:
  struct Out {
    SVec ell;
    double limit;
  };
  void pack(const SMat& P, XVec& x) const {
    for (int j = 0; j < m_; ++j) x(j) = P(idx_[j].first, idx_[j].second);
  }
  SMat unpack(const XVec& x) const {
    SMat P(n_, n_);
    for (int j = 0; j < m_; ++j) {
      P(idx_[j].first, idx_[j].second) = x(j);
      P(idx_[j].second, idx_[j].first) = x(j);
    }
    return P;
  }
  SMat gmat(const SMat& P) const {
    return -(M_.transpose() * P + P * M_) - eps_ * SMat::Identity(n_, n_);
  }

  // φ(x) at barrier weight t; +inf outside the domain.
  double value(const XVec& x, double t) const {
    const SMat P = unpack(x);
    const double s = 1.0 - d_.dot(P * d_);
    if (!(s > 0)) return INFINITY;
    const Eigen::LLT<SMat> lp(P), lg(gmat(P));
    if (lp.info() != Eigen::Success || lg.info() != Eigen::Success) return INFINITY;
    double f = t * x(m_) - std::log(s);
    const SMat Lp = lp.matrixL(), Lg = lg.matrixL();
    for (int i = 0; i < n_; ++i) f -= 2.0 * (std::log(Lp(i, i)) + std::log(Lg(i, i)));
    for (const auto& o : out_) {
      const double h = x(m_) * o.limit * o.limit - o.ell.dot(lp.solve(o.ell));
      if (!(h > 0)) return INFINITY;
      f -= std::log(h);
    }
    return std::isfinite(f) ? f : INFINITY;
  }

  void derivatives(const XVec& x, double t, XVec& g, HMat& H) const {
    const int m = m_;
    g = XVec::Zero(m + 1);
    H = HMat::Zero(m + 1, m + 1);
    g(m) = t;
    const SMat P = unpack(x);
    const SMat Pinv = P.inverse();
    const SMat Ginv = gmat(P).inverse();
    // −log(1 − dᵀPd)
    const double s = 1.0 - d_.dot(P * d_);
    for (int j = 0; j < m; ++j) {
      g(j) += a_[j] / s;
      for (int l = 0; l < m; ++l) H(j, l) += a_[j] * a_[l] / (s * s);
    }
    // −log det G(P), −log det P: Y_j = G⁻¹ G_j, Z_j = P⁻¹ E_j (E_j has one or two 1s)
    std::array<SMat, kMaxM> Y, Z;
    for (int j = 0; j < m; ++j) {
      const auto [i, k] = idx_[j];
      Y[j] = Ginv * G_[j];
      Z[j] = SMat::Zero(n_, n_);
      Z[j].col(k) += Pinv.col(i);
      if (i != k) Z[j].col(i) += Pinv.col(k);
      g(j) -= Y[j].trace() + Z[j].trace();
    }
    for (int j = 0; j < m; ++j)
      for (int l = j; l < m; ++l) {
        const double v = trace_prod(Y[j], Y[l]) + trace_prod(Z[j], Z[l]);
        H(j, l) += v;
        if (l != j) H(l, j) += v;
      }
    // −log(τ b² − ℓᵀP⁻¹ℓ)
    for (const auto& o : out_) {
      const SVec y = Pinv * o.ell;
      const double b2 = o.limit * o.limit;
      const double h = x(m) * b2 - o.ell.dot(y);
      XVec dh(m + 1);
      std::array<SVec, kMaxM> u;
      for (int j = 0; j < m; ++j) {
        const auto [i, k] = idx_[j];
        u[j] = SVec::Zero(n_);  // E_j y
        u[j](i) += y(k);
        if (i != k) u[j](k) += y(i);
        dh(j) = y.dot(u[j]);
      }
      dh(m) = b2;
      g -= dh / h;
      H += dh * dh.transpose() / (h * h);
      for (int j = 0; j < m; ++j) {
        const SVec pu = Pinv * u[j];
        for (int l = 0; l < m; ++l) H(j, l) += 2.0 * u[l].dot(pu) / h;  // −∇²h/h
      }
    }
  }

  // Newton's method with backtracking for fixed t; false if it breaks down.
  bool centre(XVec& x, double t) const {
    double f = value(x, t);
    if (!std::isfinite(f)) return false;
    for (int it = 0; it < 60; ++it) {
      XVec g;
      HMat H;
      derivatives(x, t, g, H);
      const Eigen::LDLT<HMat> ldlt(H);
      const XVec dx = -ldlt.solve(g);
      if (!dx.allFinite()) return false;
      const double dec = -g.dot(dx);  // Newton decrement squared
      if (!(dec >= 0)) return false;
      if (dec < 1e-7) return true;
      if (!barrier::backtrack(x, f, dx, dec, [&](const auto& xn) { return value(xn, t); }))
        return true;  // no progress possible at this precision
    }
    return true;
  }

  SMat M_;
  SVec d_;
  std::vector<Out> out_;
  double eps_;
  int n_, m_ = 0;
  std::array<std::pair<int, int>, kMaxM> idx_{};
  std::array<SMat, kMaxM> G_;
  std::array<double, kMaxM> a_{};
};

}  // namespace

Mat design_invariant_ellipsoid(const Mat& M, const Vec& d, std::span<const OutputLimit> outputs,
                               double margin) {
  const int n = static_cast<int>(M.rows());
  const Mat P0 = lyapunov(M, Mat::Identity(n, n));
  const double s0 = d.dot(P0 * d);
  const Mat fallback = P0 / s0;
  if (!P0.allFinite() || !(s0 > 0) || outputs.empty() || n > kMaxN) return fallback;
  // Scale the coordinates so that the start matrix has unit diagonal: ζ = S ζ̂.
  Vec sc(n);
  for (int i = 0; i < n; ++i) {
    if (!(P0(i, i) > 0)) return fallback;
    sc(i) = 1.0 / std::sqrt(P0(i, i));
  }
  const Mat S = sc.asDiagonal(), Sinv = sc.cwiseInverse().asDiagonal();
  Mat Mh = Sinv * M * S;
  Mh /= Mh.norm();  // the Lyapunov inequality is homogeneous in M
  const Vec dh = Sinv * d;
  std::vector<OutputLimit> oh;
  for (const auto& o : outputs) oh.push_back({S * o.ell, o.limit});
  Mat Ph0 = lyapunov(Mh, Mat::Identity(n, n));
  const double sh = dh.dot(Ph0 * dh);
  if (!Ph0.allFinite() || !(sh > 0)) return fallback;
  Ph0 /= 2.0 * sh;  // dᵀPd = 1/2, and −(MᵀP + PM) = I/(2 sh)
  BarrierSdp sdp(Mh, dh, oh, margin / (2.0 * sh));
  const Mat Ph = sdp.solve(Ph0);
  Mat P = Sinv * Ph * Sinv;
  const double dd = d.dot(P * d);
  if (!P.allFinite() || !(dd > 0)) return fallback;
  P /= dd;
  return 0.5 * (P + P.transpose());
}

}  // namespace roasweep::validated
