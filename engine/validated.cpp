#include "engine/validated.h"

#include <algorithm>
#include <cmath>

#include "engine/care.h"

namespace roasweep::validated {

// ------------------------------------------------------------------ interval matrices --

IMat::IMat(const Mat& m) : IMat(static_cast<int>(m.rows()), static_cast<int>(m.cols())) {
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) (*this)(i, j) = Interval(m(i, j));
}

Mat IMat::mid() const {
  Mat m(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = (*this)(i, j).mid();
  return m;
}

IMat operator*(const IMat& A, const IMat& B) {
  IMat C(A.rows, B.cols);
  for (int i = 0; i < A.rows; ++i)
    for (int j = 0; j < B.cols; ++j) {
      Interval s(0.0);
      for (int k = 0; k < A.cols; ++k) s += A(i, k) * B(k, j);
      C(i, j) = s;
    }
  return C;
}

IMat operator+(const IMat& A, const IMat& B) {
  IMat C(A.rows, A.cols);
  for (std::size_t k = 0; k < A.a.size(); ++k) C.a[k] = A.a[k] + B.a[k];
  return C;
}

IMat operator-(const IMat& A, const IMat& B) {
  IMat C(A.rows, A.cols);
  for (std::size_t k = 0; k < A.a.size(); ++k) C.a[k] = A.a[k] - B.a[k];
  return C;
}

IMat transpose(const IMat& A) {
  IMat C(A.cols, A.rows);
  for (int i = 0; i < A.rows; ++i)
    for (int j = 0; j < A.cols; ++j) C(j, i) = A(i, j);
  return C;
}

double gershgorin_lower(const IMat& S) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < S.rows; ++i) {
    Interval r = S(i, i);
    for (int j = 0; j < S.cols; ++j)
      if (j != i) r -= Interval(S(i, j).mag());
    best = std::min(best, r.lo);
  }
  return best;
}

bool prove_positive_definite(const IMat& S) {
  Mat m = S.mid();
  m = 0.5 * (m + m.transpose());
  const Eigen::LLT<Mat> llt(m);
  if (llt.info() != Eigen::Success) return false;
  const Mat L = llt.matrixL();
  const Mat X = L.inverse().transpose();  // Xᵀ (mid S) X ≈ I
  if (!X.allFinite()) return false;
  const IMat IX(X);
  const IMat C = transpose(IX) * S * IX;
  return gershgorin_lower(C) > 0.0;
}

// ------------------------------------------------------------------ Lyapunov matrices --

double LyapunovCertificate::radius(double c) const {
  return sqrt(Interval(c) / Interval(g)).hi;
}

std::vector<Interval> LyapunovCertificate::in_eta(std::span<const Interval> a) const {
  const int n = static_cast<int>(T.rows());
  std::vector<Interval> r(n, Interval(0.0));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) r[j] += Interval(T(i, j)) * a[i];
  return r;
}

double LyapunovCertificate::bound(std::span<const Interval> a_eta, double c) const {
  Interval s(0.0);
  for (const Interval& v : a_eta) s += sqr(v);
  return (sqrt(s) * Interval(radius(c))).hi;
}

std::optional<LyapunovCertificate> prove_lyapunov(const IMat& M, const Mat& P_in) {
  const int n = M.rows;
  Mat P = 0.5 * (P_in + P_in.transpose());  // exactly symmetric
  if (!P.allFinite()) return std::nullopt;
  const IMat IP(P);
  if (!prove_positive_definite(IP)) return std::nullopt;
  // S = −(MᵀP + PM) ≻ 0 for every M in the interval matrix.
  IMat S = transpose(M) * IP + IP * M;
  for (auto& v : S.a) v = -v;
  if (!prove_positive_definite(S)) return std::nullopt;
  const Eigen::LLT<Mat> llt(P);
  if (llt.info() != Eigen::Success) return std::nullopt;
  LyapunovCertificate cert;
  cert.P = P;
  cert.T = Mat(llt.matrixL()).inverse().transpose();  // TᵀPT ≈ I
  if (!cert.T.allFinite()) return std::nullopt;
  const IMat IT(cert.T);
  cert.g = gershgorin_lower(transpose(IT) * IP * IT);
  if (!(cert.g > 0.0)) return std::nullopt;
  (void)n;
  return cert;
}

bool AnnulusBound::decreasing(double eps, std::span<const double> K) const {
  if (!(eps > 0) || K.size() != prow.size()) return false;
  Interval s(0.0);
  for (std::size_t i = 0; i < K.size(); ++i) s += Interval(prow[i]) * Interval(K[i]);
  const Interval r_lo(sqrt(Interval(eps) / Interval(lp)).lo);
  return (Interval(-lq) + Interval(2.0) * s + Interval(2.0) * Interval(pf) / r_lo).hi < 0;
}

std::optional<AnnulusBound> annulus_bound(const LyapunovCertificate& cert, const IMat& M,
                                          std::span<const Interval> f0) {
  const int n = M.rows;
  const IMat IP(cert.P);
  IMat Q = transpose(M) * IP + IP * M;
  for (auto& v : Q.a) v = -v;
  AnnulusBound ab;
  ab.lq = gershgorin_lower(Q);
  if (!(ab.lq > 0)) return std::nullopt;
  Interval pf2(0.0);
  for (int i = 0; i < n; ++i) {
    Interval pf(0.0), row(0.0), rs(0.0);
    for (int j = 0; j < n; ++j) {
      pf += IP(i, j) * f0[j];
      row += sqr(IP(i, j));
      rs += Interval(IP(i, j).mag());
    }
    pf2 += sqr(pf);
    ab.prow.push_back(sqrt(row).hi);
    ab.lp = std::max(ab.lp, rs.hi);  // Gershgorin: λ_max(P) ≤ largest row sum of |P|
  }
  ab.pf = sqrt(pf2).hi;
  if (!std::isfinite(ab.pf) || !std::isfinite(ab.lp)) return std::nullopt;
  return ab;
}

// ---------------------------------------------------------------------- box covers --

CoverResult cover_ball(int n, double rho, const BoxTest& test, const CoverOptions& opt,
                       const BoxTest& refute) {
  CoverResult res;
  const double rho2 = sqr(Interval(rho)).hi;
  struct Item {
    std::vector<Interval> box;
    int depth;
  };
  std::vector<Item> stack;
  stack.push_back({std::vector<Interval>(n, Interval(-rho, rho)), 0});
  while (!stack.empty()) {
    Item it = std::move(stack.back());
    stack.pop_back();
    Interval r2(0.0);
    for (const Interval& v : it.box) r2 += sqr(v);
    if (r2.lo > rho2) {
      ++res.skipped;
      continue;
    }
    if (res.tested >= opt.max_boxes) return res;
    ++res.tested;
    res.depth = std::max(res.depth, it.depth);
    if (test(it.box)) {
      ++res.accepted;
      continue;
    }
    if (refute && refute(it.box)) {
      res.refuted = true;
      return res;
    }
    if (it.depth >= opt.max_depth) return res;
    int w = 0;
    for (int i = 1; i < n; ++i)
      if (it.box[i].hi - it.box[i].lo > it.box[w].hi - it.box[w].lo) w = i;
    const double m = it.box[w].mid();
    Item a{it.box, it.depth + 1}, b{std::move(it.box), it.depth + 1};
    a.box[w].hi = m;
    b.box[w].lo = m;
    stack.push_back(std::move(b));
    stack.push_back(std::move(a));
  }
  res.proven = true;
  return res;
}

// -------------------------------------------------------------------- ball slabs --

BallSlabs::BallSlabs(std::span<const Interval> e, double rho) : rho_(rho) {
  const int n = static_cast<int>(e.size());
  em_ = Vec(n);
  Interval er2(0.0), ne2(0.0);
  for (int i = 0; i < n; ++i) {
    em_(i) = e[i].mid();
    er2 += sqr(Interval(next_up(std::max(e[i].hi - em_(i), em_(i) - e[i].lo))));
    ne2 += sqr(Interval(em_(i)));
  }
  // eᵀη ∈ [a, b] for the true e implies emᵀη ∈ [a, b] ± |e − em| rho.
  widen_ = sqrt(er2) * Interval(rho);
  ne_ = sqrt(ne2);
  eh_ = em_.norm() > 0 ? Vec(em_ / em_.norm()) : Vec(Vec::Zero(n));
}

BallSlabs::Slab BallSlabs::slab(const Interval& range) const {
  Slab s;
  const Interval a = Interval(range.lo) - widen_, b = Interval(range.hi) + widen_;
  if (!(ne_.lo > 0)) {
    s.whole = a.lo <= 0 && b.hi >= 0;
    s.empty = !s.whole;
    return s;
  }
  s.t_lo = Interval(std::max(-rho_, (a / ne_).lo));
  s.t_hi = Interval(std::min(rho_, (b / ne_).hi));
  s.empty = s.t_lo.lo > s.t_hi.hi;
  return s;
}

BallSlabs::Form BallSlabs::form(std::span<const Interval> w) const {
  const int n = static_cast<int>(w.size());
  // wᵀη ≤ wmᵀη + |w − wm| rho
  Form f;
  Interval wr2(0.0), w2(0.0), wpar(0.0);
  for (int i = 0; i < n; ++i) {
    const double wm = w[i].mid();
    wr2 += sqr(Interval(next_up(std::max(w[i].hi - wm, wm - w[i].lo))));
    w2 += sqr(Interval(wm));
    wpar += Interval(wm) * Interval(em_(i));
  }
  f.extra = sqrt(wr2) * Interval(rho_);
  f.w2 = w2;
  f.wpar = ne_.lo > 0 ? wpar / ne_ : Interval(0.0);
  Interval wperp2 = w2 - sqr(f.wpar);
  wperp2.lo = std::max(0.0, wperp2.lo);
  f.wperp = sqrt(wperp2);
  return f;
}

double BallSlabs::max(const Slab& s, const Form& f) const {
  if (s.empty) return -INFINITY;
  const Interval R(rho_);
  const Interval full = R * sqrt(f.w2);
  if (s.whole) return (full + f.extra).hi;
  // |w|² may underflow to a lower bound of 0 for a nonzero w: then only the bound of the
  // whole ball, rho |w| (never below the slab's maximum), is safe.
  if (!(f.w2.lo > 0)) return (full + f.extra).hi;
  const Interval tstar = R * f.wpar / sqrt(f.w2);
  auto value_at = [&](const Interval& t) {
    Interval r2 = sqr(R) - sqr(t);
    r2.lo = std::max(0.0, r2.lo);  // |t| ≤ rho holds for the exact end
    return f.wpar * t + f.wperp * sqrt(r2);
  };
  if (tstar.lo > s.t_hi.hi) return (value_at(s.t_hi) + f.extra).hi;  // increasing on the range
  if (tstar.hi < s.t_lo.lo) return (value_at(s.t_lo) + f.extra).hi;  // decreasing on the range
  return (full + f.extra).hi;
}

Vec BallSlabs::argmax(const Slab& s, std::span<const Interval> w) const {
  const int n = static_cast<int>(w.size());
  Vec wm(n);
  for (int i = 0; i < n; ++i) wm(i) = w[i].mid();
  if (s.empty || wm.norm() == 0) return Vec::Zero(n);
  if (s.whole) return rho_ * wm / wm.norm();
  const double wpar = wm.dot(eh_);
  const Vec perp = wm - wpar * eh_;
  const double np = perp.norm();
  const double t = std::clamp(rho_ * wpar / wm.norm(), s.t_lo.mid(), s.t_hi.mid());
  const double r = std::sqrt(std::max(0.0, rho_ * rho_ - t * t));
  return t * eh_ + (np > 0 ? Vec(r * perp / np) : Vec(Vec::Zero(n)));
}

CoverResult cover_range(const Interval& range, const PieceTest& test, const CoverOptions& opt,
                        const PieceTest& refute) {
  CoverResult res;
  std::vector<std::pair<Interval, int>> stack{{range, 0}};
  while (!stack.empty()) {
    const auto [X, depth] = stack.back();
    stack.pop_back();
    if (res.tested >= opt.max_boxes) return res;
    ++res.tested;
    res.depth = std::max(res.depth, depth);
    if (test(X)) {
      ++res.accepted;
      continue;
    }
    if (refute && refute(X)) {
      res.refuted = true;
      return res;
    }
    if (depth >= opt.max_depth) return res;
    const double m = X.mid();
    const bool right_first = opt.focus >= m;  // false for NaN
    stack.push_back({right_first ? Interval(X.lo, m) : Interval(m, X.hi), depth + 1});
    stack.push_back({right_first ? Interval(m, X.hi) : Interval(X.lo, m), depth + 1});
  }
  res.proven = true;
  return res;
}

// ------------------------------------------------------------------- level search --

std::optional<LevelResult> largest_proven_level(const std::function<bool(double)>& prove,
                                                double c_max, double rel_tol, int max_halvings) {
  LevelResult r;
  if (!(c_max > 0) || !std::isfinite(c_max)) return std::nullopt;
  ++r.proofs;
  if (prove(c_max)) {
    r.level = c_max;
    return r;
  }
  double hi = c_max, lo = 0.0;
  for (int k = 1; k <= max_halvings; ++k) {
    const double c = std::ldexp(c_max, -k);
    ++r.proofs;
    if (prove(c)) {
      lo = c;
      break;
    }
    hi = c;
  }
  if (!(lo > 0)) return std::nullopt;
  const LevelResult f = refine_level(prove, lo, hi, rel_tol);
  r.level = f.level;
  r.proofs += f.proofs;
  return r;
}

LevelResult refine_level(const std::function<bool(double)>& prove, double lo, double hi,
                         double rel_tol) {
  LevelResult r;
  while (hi > lo * (1.0 + rel_tol)) {
    const double mid = std::sqrt(lo * hi);
    if (!(mid > lo && mid < hi)) break;
    ++r.proofs;
    (prove(mid) ? lo : hi) = mid;
  }
  r.level = lo;
  return r;
}

double largest_proven_prefix(const std::function<Interval(Interval)>& enclose,
                             const std::function<double(double)>& point, double c, double x_max) {
  if (!(x_max > 0) || !(c > 0)) return 0.0;
  // Place x̄ where the point values reach c (1 − 1e-7): the first crossing found by
  // bisection between 0 (g = 0) and x_max.
  const double target = c * (1.0 - 1e-7);
  double xbar = x_max;
  if (!(point(x_max) <= target)) {
    double lo = 0.0, hi = x_max;
    for (int k = 0; k < 200 && hi - lo > 1e-15 * x_max; ++k) {
      const double mid = 0.5 * (lo + hi);
      (point(mid) <= target ? lo : hi) = mid;
    }
    xbar = lo;
  }
  if (!(xbar > 0)) return 0.0;
  // Prove g ≤ c on [0, x̄], pieces left to right: the first piece that cannot be proven
  // (and is too small to split) ends the proven prefix at its left end.
  std::vector<Interval> stack{Interval(0.0, xbar)};
  const double min_width = xbar * 1e-12;
  long pieces = 0;
  while (!stack.empty()) {
    const Interval X = stack.back();
    stack.pop_back();
    if (++pieces > 20000) return X.lo;
    if (enclose(X).hi <= c) continue;
    if (X.hi - X.lo <= min_width) return X.lo;
    const double m = X.mid();
    stack.push_back(Interval(m, X.hi));
    stack.push_back(Interval(X.lo, m));
  }
  return xbar;
}

// ------------------------------------------------------------------- polynomials --

Interval quad_form(const IMat& P, std::span<const Interval> u, std::span<const Interval> v) {
  Interval s(0.0);
  for (int i = 0; i < P.rows; ++i)
    for (int j = 0; j < P.cols; ++j) s += u[i] * P(i, j) * v[j];
  return s;
}

Interval curve_quadratic(const IMat& P, std::span<const Interval> z, std::span<const Interval> zm,
                         std::span<const Interval> dz, const Interval& X, double m) {
  const Interval direct = quad_form(P, z, z);
  const Interval mv = quad_form(P, zm, zm) + Interval(2.0) * quad_form(P, z, dz) * (X - Interval(m));
  return disjoint(direct, mv) ? direct : intersect(direct, mv);
}

std::vector<Interval> taylor_shift(std::vector<Interval> a, const Interval& s0) {
  const int n = static_cast<int>(a.size()) - 1;
  for (int i = 0; i < n; ++i)
    for (int j = n - 1; j >= i; --j) a[j] += s0 * a[j + 1];
  return a;
}

bool positive_on_half_line(std::span<const Interval> a) {
  if (a.empty() || !(a[0].lo > 0)) return false;
  for (const Interval& v : a)
    if (!(v.lo >= 0)) return false;  // NaN-safe: an entire() coefficient fails
  return true;
}

}  // namespace roasweep::validated
