#include "engine/saturated_lmi.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include "engine/barrier_step.h"
#include "engine/care.h"

namespace roasweep::validated {

namespace {

// Primal log-barrier method for  maximise cᵀx  s.t.  F_i(x) = F_i0 + Σ_k x_k F_ik ⪰ 0:
// for increasing t, Newton's method (with backtracking) on t·(−cᵀx) − Σ_i log det F_i(x)
// from a strictly feasible start. Gradient −t c_k − tr(F_i⁻¹F_ik) and Hessian
// tr(F_i⁻¹F_ik F_i⁻¹F_il), summed over the blocks, in closed form.
struct Block {
  Mat F0;
  std::vector<Mat> Fk;  // one per variable (zero matrices where a variable is absent)
};

class LmiBarrier {
 public:
  LmiBarrier(std::vector<Block> blocks, Vec c) : blocks_(std::move(blocks)), c_(std::move(c)) {
    for (const auto& b : blocks_) degree_ += static_cast<double>(b.F0.rows());
  }

  Mat value_of(const Block& b, const Vec& x) const {
    Mat F = b.F0;
    for (int k = 0; k < x.size(); ++k)
      if (x(k) != 0.0) F += x(k) * b.Fk[k];
    return F;
  }

  double value(const Vec& x, double t) const {
    double f = -t * c_.dot(x);
    for (const auto& b : blocks_) {
      const Eigen::LLT<Mat> llt(value_of(b, x));
      if (llt.info() != Eigen::Success) return INFINITY;
      const Mat L = llt.matrixL();
      for (int i = 0; i < L.rows(); ++i) {
        if (!(L(i, i) > 0)) return INFINITY;
        f -= 2.0 * std::log(L(i, i));
      }
    }
    return std::isfinite(f) ? f : INFINITY;
  }

  // With F = LLᵀ and W_k = L⁻¹F_kL⁻ᵀ: gradient −tr W_k, Hessian ⟨W_k, W_l⟩ (a Gram matrix,
  // positive semidefinite also in rounded arithmetic). False outside the domain.
  bool derivatives(const Vec& x, double t, Vec& g, Mat& H) const {
    const int nv = static_cast<int>(x.size());
    g = -t * c_;
    H = Mat::Zero(nv, nv);
    for (const auto& b : blocks_) {
      const Eigen::LLT<Mat> llt(value_of(b, x));
      if (llt.info() != Eigen::Success) return false;
      const int s = static_cast<int>(b.F0.rows());
      Mat W(s * s, nv);
      for (int k = 0; k < nv; ++k) {
        Mat Z = llt.matrixL().solve(b.Fk[k]);
        Z = llt.matrixL().solve(Z.transpose()).eval();  // L⁻¹F_kL⁻ᵀ (F_k symmetric)
        g(k) -= Z.trace();
        W.col(k) = Eigen::Map<const Vec>(Z.data(), s * s);
      }
      H.noalias() += W.transpose() * W;
    }
    return g.allFinite() && H.allFinite();
  }

  // Centres x for weight t; false if Newton breaks down (non-finite step).
  bool centre(Vec& x, double t, int& steps) const {
    double f = value(x, t);
    if (!std::isfinite(f)) return false;
    for (int it = 0; it < 200; ++it) {
      Vec g;
      Mat H;
      if (!derivatives(x, t, g, H)) return false;
      // Newton step with a diagonal (Jacobi) scaling: the entries of Q, Y and τ differ by
      // many orders of magnitude.
      const Vec sc = H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
      const Mat Hs = sc.asDiagonal() * H * sc.asDiagonal();
      const Vec dx = -(sc.asDiagonal() * Hs.llt().solve(sc.asDiagonal() * g)).eval();
      if (!dx.allFinite()) return false;
      const double dec = -g.dot(dx);
      ++steps;
      if (!(dec >= 0)) return false;
      if (dec < 1e-8) return true;
      if (!barrier::backtrack(x, f, dx, dec, [&](const auto& xn) { return value(xn, t); }))
        return true;  // no progress possible at this precision
    }
    return true;
  }

  // Path following from the strictly feasible x: t ← 10 t until the gap bound
  // degree/t is below rel_gap·|cᵀx| (or the iterate's objective exceeds `cap`, or `done`
  // holds after a centring).
  template <class Done>
  bool solve(Vec& x, double rel_gap, double cap, int& steps, Done done) const {
    double t = 1e-2 * degree_ / std::max(std::abs(c_.dot(x)), 1e-6);  // near the analytic centre
    for (int outer = 0; outer < 20; ++outer) {
      Vec y = x;
      if (!centre(y, t, steps)) return outer > 0;
      x = y;
      if (done(x)) return true;
      const double obj = std::abs(c_.dot(x));
      if (degree_ / t < rel_gap * obj || obj > cap) return true;
      t *= 10.0;
    }
    return true;
  }
  bool solve(Vec& x, double rel_gap, double cap, int& steps) const {
    return solve(x, rel_gap, cap, steps, [](const Vec&) { return false; });
  }

 private:
  std::vector<Block> blocks_;
  Vec c_;
  double degree_ = 0.0;
};

// The design problem in scaled coordinates ζ = S ζ̂, time τ̂ = ω t, input in units of u:
// Â = S⁻¹AS/ω, b̂ = S⁻¹b u/ω, F̂ = FS/u, with its strictly feasible start Q̂ and the output
// limits ℓ̂ = Sℓ (ℓ̂ᵀQ̂ℓ̂ ≤ b²).
struct ScaledProblem {
  int n = 0;
  Mat I, S, Si, As, M1h, ds, Qh;
  Vec bs, Fs;
  double es = 0.0, dq = 0.0;
  std::vector<std::pair<Vec, double>> lims;
};

// The vertices given, or the one unsaturated vertex; nullopt when one is malformed.
std::optional<std::vector<SectorVertex>> checked_vertices(std::span<const SectorVertex> vertices, int n) {
  std::vector<SectorVertex> vx(vertices.begin(), vertices.end());
  if (vx.empty()) vx.push_back({Vec::Zero(n), 1.0});
  for (auto& v : vx) {
    if (v.g.size() == 0) v.g = Vec::Zero(n);
    if (v.g.size() != n || !v.g.allFinite() || !(v.gain > 0)) return std::nullopt;
  }
  return vx;
}

std::optional<ScaledProblem> scaled_problem(const Mat& A, const Vec& b, const Vec& F, double u, const Mat& d,
                                            double eps, std::span<const OutputLimit> limits) {
  ScaledProblem pr;
  const int n = pr.n = static_cast<int>(A.rows());
  const Mat I = pr.I = Mat::Identity(n, n);
  const Mat M1 = A + b * F.transpose();
  // Strictly feasible start: Q0 with (M1 + eps/2)Q0 + Q0(M1 + eps/2)ᵀ = −I (then both
  // vertices hold with Y = F Q0, H = F). Its diagonal scales the coordinates.
  const Mat M1e = M1 + 0.5 * eps * I;
  if (!(eigenvalues(M1e).real().maxCoeff() < 0))
    return std::nullopt;
  Mat Q0 = lyapunov(M1e.transpose(), I);
  if (!Q0.allFinite()) return std::nullopt;
  Vec sc(n);
  for (int i = 0; i < n; ++i) {
    if (!(Q0(i, i) > 0)) return std::nullopt;
    sc(i) = std::sqrt(Q0(i, i));
  }
  pr.S = sc.asDiagonal();
  pr.Si = sc.cwiseInverse().asDiagonal();
  const Mat& S = pr.S;
  const Mat& Si = pr.Si;
  const Mat M1s = Si * M1 * S;
  const double om = M1s.norm();
  if (!(om > 0) || !std::isfinite(om)) return std::nullopt;
  pr.As = Si * A * S / om;
  pr.bs = Si * b * (u / om);
  pr.Fs = S * F / u;  // as a column: F̂ᵀ
  pr.ds = Si * d;
  pr.es = eps / om;
  pr.M1h = pr.As + pr.bs * pr.Fs.transpose();
  Mat& Qh = pr.Qh = lyapunov((pr.M1h + 0.5 * pr.es * I).transpose(), I);
  if (!Qh.allFinite()) return std::nullopt;
  const double fq = pr.Fs.dot(Qh * pr.Fs);
  if (!(fq > 0)) return std::nullopt;
  // Output limits in the scaled coordinates: ℓ̂ = Sℓ, ℓ̂ᵀQ̂ℓ̂ ≤ b².
  double fl = fq;
  for (const auto& o : limits) {
    if (o.ell.size() != n || !(o.limit > 0)) return std::nullopt;
    const Vec e = S * o.ell;
    pr.lims.emplace_back(e, o.limit * o.limit);
    fl = std::max(fl, e.dot(Qh * e) / (o.limit * o.limit));
  }
  Qh *= 0.5 / fl;  // [1, F̂Q̂; ., Q̂] ≻ 0 and every output within half its limit
  double dq = 0;
  for (int j = 0; j < pr.ds.cols(); ++j) dq = std::max(dq, pr.ds.col(j).dot(Qh.llt().solve(pr.ds.col(j))));
  if (!(dq > 0) || !std::isfinite(dq)) return std::nullopt;
  pr.ds /= std::sqrt(dq);  // τ in units of 1/dq: the start has τ = 1/2
  pr.dq = dq;
  return pr;
}

// The variables: the upper triangle of Q̂ (its entries (i, k), i ≤ k), then Ŷ (n), then τ.
std::vector<std::pair<int, int>> triangle(int n) {
  std::vector<std::pair<int, int>> idx;
  for (int i = 0; i < n; ++i)
    for (int k = i; k < n; ++k) idx.emplace_back(i, k);
  return idx;
}

// The symmetric unit matrix of Q̂'s variable (i, k).
Mat sym_unit(int n, const std::pair<int, int>& ik) {
  Mat e = Mat::Zero(n, n);
  e(ik.first, ik.second) = 1.0;
  e(ik.second, ik.first) = 1.0;
  return e;
}

// Blocks: the unsaturated vertex, the saturated vertices, [1, Ŷ; Ŷᵀ, Q̂], Q̂ − τ d̂_j d̂_jᵀ,
// the output limits, Q̂ ⪯ R I.
// A saturated vertex (g, γ): Q(Â + b̂ĝᵀ)ᵀ + (Â + b̂ĝᵀ)Q + γ(b̂Ŷ + Ŷᵀb̂ᵀ) + εQ ⪯ 0 (ĝ = S g/u).
std::vector<Block> lmi_blocks(const ScaledProblem& pr, const std::vector<SectorVertex>& vx, double u,
                              const std::vector<std::pair<int, int>>& idx) {
  const int n = pr.n, m = static_cast<int>(idx.size()), nv = m + n + 1;
  auto E = [&](int j) { return sym_unit(n, idx[j]); };
  const Block zero{Mat::Zero(n, n), std::vector<Mat>(nv, Mat::Zero(n, n))};
  std::vector<Block> blocks;
  Block b1 = zero;
  for (int j = 0; j < m; ++j) {
    const Mat Ej = E(j);
    b1.Fk[j] = -(Ej * pr.M1h.transpose() + pr.M1h * Ej + pr.es * Ej);
  }
  blocks.push_back(b1);
  for (const auto& v : vx) {
    Block b2 = zero;
    const Mat Av = pr.As + pr.bs * (pr.S * v.g / u).transpose();
    for (int j = 0; j < m; ++j) {
      const Mat Ej = E(j);
      b2.Fk[j] = -(Ej * Av.transpose() + Av * Ej + pr.es * Ej);
    }
    for (int i = 0; i < n; ++i) {
      Vec ei = Vec::Zero(n);
      ei(i) = 1.0;
      b2.Fk[m + i] = -v.gain * (pr.bs * ei.transpose() + ei * pr.bs.transpose());
    }
    blocks.push_back(b2);
  }
  Block b3{Mat::Zero(n + 1, n + 1), std::vector<Mat>(nv, Mat::Zero(n + 1, n + 1))};
  b3.F0(0, 0) = 1.0;
  for (int j = 0; j < m; ++j) b3.Fk[j].bottomRightCorner(n, n) = E(j);
  for (int i = 0; i < n; ++i) {
    b3.Fk[m + i](0, 1 + i) = 1.0;
    b3.Fk[m + i](1 + i, 0) = 1.0;
  }
  blocks.push_back(b3);
  for (int c = 0; c < pr.ds.cols(); ++c) {
    Block b4 = zero;
    for (int j = 0; j < m; ++j) b4.Fk[j] = E(j);
    b4.Fk[m + n] = -pr.ds.col(c) * pr.ds.col(c).transpose();
    blocks.push_back(b4);
  }
  for (const auto& [e, b2] : pr.lims) {
    Block bl{Mat::Constant(1, 1, b2), std::vector<Mat>(nv, Mat::Zero(1, 1))};
    for (int j = 0; j < m; ++j) bl.Fk[j](0, 0) = -e.dot(E(j) * e);
    blocks.push_back(bl);
  }
  // Q̂ ⪯ R I: a bound far above the start (R = 1e6 λ_max(Q̂0)) that keeps the barrier
  // problem bounded (the feasible set may contain rays of growing Q̂ at constant τ).
  const double R = 1e6 * Eigen::SelfAdjointEigenSolver<Mat>(pr.Qh).eigenvalues().maxCoeff();
  Block b5 = zero;
  b5.F0 = R * pr.I;
  for (int j = 0; j < m; ++j) b5.Fk[j] = -E(j);
  blocks.push_back(b5);
  return blocks;
}

// Phase I when the start x violates a perturbed saturated vertex (blocks 1..nsat): a slack s
// on those blocks (F_j + sI ⪰ 0), driven below 0 by the barrier method on −s; then τ restarted
// strictly inside Q̂ ⪰ τ d̂d̂ᵀ. False when no robust design is found from x.
bool phase_one(const std::vector<Block>& blocks, int nsat, const ScaledProblem& pr,
               const std::vector<std::pair<int, int>>& idx, Vec& x, int& newton) {
  const int n = pr.n, m = static_cast<int>(idx.size()), nv = m + n + 1;
  double worst = 0;
  for (int k = 1; k <= nsat; ++k) {
    const Block& bl = blocks[static_cast<std::size_t>(k)];
    Mat Fv = bl.F0;
    for (int j = 0; j < nv; ++j) Fv += x(j) * bl.Fk[j];
    worst = std::max(worst, -Eigen::SelfAdjointEigenSolver<Mat>(Fv).eigenvalues().minCoeff());
  }
  if (!(worst > 0)) return true;
  std::vector<Block> ph = blocks;
  for (auto& bl : ph) bl.Fk.push_back(Mat::Zero(bl.F0.rows(), bl.F0.cols()));
  for (int k = 1; k <= nsat; ++k) ph[static_cast<std::size_t>(k)].Fk.back() = Mat::Identity(n, n);
  // τ ≥ 0: without it the barrier of Q̂ ⪰ τd̂d̂ᵀ decreases without bound as τ → −∞ (τ is
  // not in phase I's objective), so no centring converges and every one takes its full
  // iteration budget.
  Block bt{Mat::Zero(1, 1), std::vector<Mat>(nv + 1, Mat::Zero(1, 1))};
  bt.Fk[m + n](0, 0) = 1.0;
  ph.push_back(std::move(bt));
  Vec c1 = Vec::Zero(nv + 1);
  c1(nv) = -1.0;
  Vec x1(nv + 1);
  x1 << x, 2.0 * worst + 1e-9;
  const LmiBarrier phase1(ph, c1);
  phase1.solve(x1, 1e-9, INFINITY, newton, [&](const Vec& y) { return y(nv) < 0; });
  if (!(x1(nv) < 0)) return false;  // no robust design from here
  x = x1.head(nv);
  // Phase I leaves τ anywhere (even < 0): restart it strictly inside Q̂ ⪰ τ d̂d̂ᵀ.
  Mat Q1 = Mat::Zero(n, n);
  for (int j = 0; j < m; ++j) Q1(idx[j].first, idx[j].second) = Q1(idx[j].second, idx[j].first) = x(j);
  const Eigen::LLT<Mat> l1(Q1);
  if (l1.info() != Eigen::Success) return false;
  double dm = 0;
  for (int j = 0; j < pr.ds.cols(); ++j) dm = std::max(dm, pr.ds.col(j).dot(l1.solve(pr.ds.col(j))));
  if (!(dm > 0) || !std::isfinite(dm)) return false;
  x(m + n) = 0.5 / dm;
  return true;
}

}  // namespace

std::optional<SaturatedDesign> design_saturated_ellipsoid(const Mat& A, const Vec& b, const Vec& F,
                                                          double u, const Mat& d, double eps,
                                                          std::span<const SectorVertex> vertices,
                                                          std::span<const OutputLimit> limits,
                                                          double rel_gap) {
  const int n = static_cast<int>(A.rows());
  if (n < 1 || A.cols() != n || b.size() != n || F.size() != n || d.rows() != n || d.cols() < 1 ||
      !(u > 0) || !(eps >= 0) || !A.allFinite() || !b.allFinite() || !F.allFinite() ||
      !d.allFinite())
    return std::nullopt;
  const auto vx = checked_vertices(vertices, n);
  if (!vx) return std::nullopt;
  const auto pr = scaled_problem(A, b, F, u, d, eps, limits);
  if (!pr) return std::nullopt;
  const std::vector<std::pair<int, int>> idx = triangle(n);
  const int m = static_cast<int>(idx.size()), nv = m + n + 1;
  const std::vector<Block> blocks = lmi_blocks(*pr, *vx, u, idx);
  Vec cvec = Vec::Zero(nv);
  cvec(m + n) = 1.0;

  Vec x(nv);
  for (int j = 0; j < m; ++j) x(j) = pr->Qh(idx[j].first, idx[j].second);
  x.segment(m, n) = pr->Qh * pr->Fs;  // Ŷ = F̂Q̂ (a row, stored as a column)
  x(m + n) = 0.5;
  SaturatedDesign out;
  if (!phase_one(blocks, static_cast<int>(vx->size()), *pr, idx, x, out.newton)) return std::nullopt;
  const LmiBarrier sdp(blocks, cvec);
  if (!sdp.solve(x, rel_gap, 1e12, out.newton)) return std::nullopt;
  Mat Q = Mat::Zero(n, n);
  for (int j = 0; j < m; ++j) Q(idx[j].first, idx[j].second) = Q(idx[j].second, idx[j].first) = x(j);
  const Eigen::LLT<Mat> llt(Q);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Mat Pq = llt.solve(pr->I);  // P̂ = Q̂⁻¹
  const Vec Hh = Pq * x.segment(m, n);  // Ĥᵀ = Q̂⁻¹Ŷᵀ
  out.P = pr->Si * Pq * pr->Si;   // ζ̂ᵀP̂ζ̂ = ζᵀ S⁻¹P̂S⁻¹ ζ
  out.P = 0.5 * (out.P + out.P.transpose());
  out.H = pr->Si * Hh * u;    // Ĥζ̂ = Hζ/u
  out.reach = std::sqrt(std::max(0.0, x(m + n)) / pr->dq);
  if (!out.P.allFinite() || !out.H.allFinite()) return std::nullopt;
  return out;
}

}  // namespace roasweep::validated
