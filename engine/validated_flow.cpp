#include "engine/validated_flow.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace roasweep::validated {

namespace {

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
double lognorm_bound(const IMat& J, const Mat& P, const Mat& Linv) {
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

// Upper bound of exp(x) for x ≤ 1 given as a double upper bound of the exponent.
double exp_upper(double x) {
  const Interval X(x);
  if (x >= 0) return (Interval(1.0) + X + sqr(X)).hi;          // Σ_{k≥2} x^k/k! ≤ x² (x ≤ 1)
  if (x >= -1) return (Interval(1.0) + X + Interval(0.5) * sqr(X)).hi;  // alternating tail ≤ 0
  return 1.0;  // exp(x) ≤ 1 for x ≤ 0
}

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

FlowResult prove_flow_enters(const FlowModel& model, const LyapunovCertificate& cert, double c,
                             const Vec& z0, double r0, const FlowOptions& opt) {
  FlowResult res;
  const int n = model.n;
  const LyapunovCertificate& nc = opt.norm ? *opt.norm : cert;
  const Mat& P = nc.P;  // the error's norm
  const PNorm pn(P), pt(cert.P);
  if (!pn.ok() || !pt.ok() || !(c > 0) || !(r0 >= 0)) {
    res.failed = "bad input";
    return res;
  }
  // κ: |u|_target ≤ κ |u|_W, proven by κ² W − P_target ≻ 0 (κ = 1 for the same matrix)
  double kappa = 1.0;
  if (opt.norm) {
    const Mat Lw = Mat(Eigen::LLT<Mat>(P).matrixL()).inverse();
    const Eigen::SelfAdjointEigenSolver<Mat> es(Lw * cert.P * Lw.transpose(), Eigen::EigenvaluesOnly);
    double k2 = es.eigenvalues().maxCoeff() * (1 + 1e-6) + 1e-300;
    bool ok = false;
    for (int a = 0; a < 6 && !ok; ++a, k2 *= 1.01) {
      IMat C(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) C(i, j) = Interval(k2) * Interval(P(i, j)) - Interval(cert.P(i, j));
      ok = prove_positive_definite(C);
    }
    if (!ok) {
      res.failed = "norm conversion not proven";
      return res;
    }
    kappa = sqrt(Interval(k2)).hi;
  }
  const Eigen::LLT<Mat> llt(P);
  const Mat Linv = Mat(llt.matrixL()).inverse();
  // extent of the unit ball of the error's norm along each axis (proven)
  std::vector<double> ax(n);
  for (int i = 0; i < n; ++i) {
    std::vector<Interval> e(n, Interval(0.0));
    e[i] = Interval(1.0);
    ax[i] = nc.bound(nc.in_eta(e), 1.0);
  }
  const double sqrt_c = sqrt(Interval(c)).lo;
  std::vector<double> z(z0.data(), z0.data() + n), f(n), k1(n), k2(n), k3(n), k4(n), tmp(n), zn(n), g(n);
  std::vector<Interval> Z(n), H(n), B(n), F(n), D(n), Q(n), JH(n * n), JB(n * n);
  double e = r0;
  double h = opt.h;
  const double h_min = opt.h / 4;
  auto rk4 = [&]() {
    model.f_point(z.data(), k1.data());
    for (int i = 0; i < n; ++i) tmp[i] = z[i] + 0.5 * h * k1[i];
    model.f_point(tmp.data(), k2.data());
    for (int i = 0; i < n; ++i) tmp[i] = z[i] + 0.5 * h * k2[i];
    model.f_point(tmp.data(), k3.data());
    for (int i = 0; i < n; ++i) tmp[i] = z[i] + h * k3[i];
    model.f_point(tmp.data(), k4.data());
    for (int i = 0; i < n; ++i) zn[i] = z[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  };
  auto inside = [&]() {
    for (int i = 0; i < n; ++i) Z[i] = Interval(z[i]);
    return (Interval(pt.upper(Z)) + Interval(kappa) * Interval(e)).hi <= sqrt_c;
  };
  if (inside()) {
    res.proven = true;
    res.e_end = e;
    return res;
  }
  // One validated step of size h from (z, e): the next node in zn, its error bound in e_next;
  // nullptr on success, else why it failed (the caller halves h).
  double e_next = 0.0;
  auto step = [&]() -> const char* {
    const Interval T(0.0, h), T2 = Interval(0.5) * sqr(T), Hh(h);
    rk4();
    for (int i = 0; i < n; ++i) {
      f[i] = k1[i];
      g[i] = 2.0 * (zn[i] - z[i] - h * f[i]) / (h * h);
      if (!std::isfinite(g[i])) return "reference not finite";
      Z[i] = Interval(z[i]);
      H[i] = Z[i] + T * Interval(f[i]) + T2 * Interval(g[i]);  // the quadratic arc's hull
    }
    if ((model.admissible && !model.admissible(H)) || !model.jac_box(H, JH.data()) || !model.f_box(Z, F.data()))
      return "reference left the admissible set";
    // defect δ(τ) ∈ (f_k − F(z_k)) + τ (g_k − J(H) f_k) − ½τ² J(H) g_k
    for (int i = 0; i < n; ++i) {
      Interval jf(0.0), jg(0.0);
      for (int j = 0; j < n; ++j) {
        jf += JH[i * n + j] * Interval(f[j]);
        jg += JH[i * n + j] * Interval(g[j]);
      }
      D[i] = (Interval(f[i]) - F[i]) + T * (Interval(g[i]) - jf) - T2 * jg;
      Q[i] = Z[i] + Hh * Interval(f[i]) + Interval(0.5) * sqr(Hh) * Interval(g[i]) - Interval(zn[i]);
    }
    const double d = pn.upper(D), jump = pn.upper(Q);
    double ebar = e * 1.01 + 2.0 * d * h + 1e-300;
    for (int attempt = 0; attempt < 4; ++attempt) {
      for (int i = 0; i < n; ++i) B[i] = H[i] + Interval(-ebar, ebar) * Interval(ax[i]);
      if ((model.admissible && !model.admissible(B)) || !model.jac_box(B, JB.data())) return "tube left the admissible set";
      IMat J(n, n);
      for (int i = 0; i < n * n; ++i) J.a[i] = JB[i];
      const double mu = lognorm_bound(J, P, Linv);
      const double muh = (Interval(mu) * Hh).hi;
      if (!std::isfinite(mu)) return "log-norm bound failed";
      if (muh > 1.0) return "step too large for the log-norm";
      const double E = exp_upper(muh), G = std::max(1.0, E);
      const double esup = (Interval(e) * Interval(G) + Interval(d) * Hh * Interval(G)).hi;
      if (esup < ebar) {
        e_next = (Interval(e) * Interval(E) + Interval(d) * Hh * Interval(G) + Interval(jump)).hi;
        return nullptr;
      }
      ebar = 1.5 * esup;
    }
    return "a-priori bound not confirmed";
  };
  double t = 0.0;
  long k = 0;
  while (k < opt.max_steps && t < opt.t_max) {
    const char* why = step();
    ++k;
    if (why) {
      if (h * 0.5 < h_min) {
        res.failed = why;
        res.steps = k;
        res.e_end = e;
        return res;
      }
      h *= 0.5;
      continue;
    }
    z = zn;
    e = e_next;
    t += h;
    h = std::min(opt.h, 1.25 * h);
    res.steps = k;
    res.e_max = std::max(res.e_max, e);
    if (!std::isfinite(e)) {
      res.failed = "error bound not finite";
      return res;
    }
    if (k % opt.check_every == 0 && inside()) {
      res.proven = true;
      res.t_enter = t;
      res.e_end = e;
      return res;
    }
  }
  res.steps = k;
  res.failed = "horizon reached";
  res.e_end = e;
  return res;
}

}  // namespace roasweep::validated
