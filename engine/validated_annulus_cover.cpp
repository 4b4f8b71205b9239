#include "engine/validated_annulus_cover.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace roasweep::validated {

namespace {

// Σ_j A(i, j) x_j over a box x (a linear form: each x_j appears once, so its range is exact
// up to outward rounding).
Interval row_dot(const IMat& A, int i, std::span<const Interval> x) {
  Interval s(0.0);
  for (int j = 0; j < A.cols; ++j) s += A(i, j) * x[j];
  return s;
}

// Upper bound of |(A u_c)_i| r_i summed, times 2: the first-order term of a quadratic form's
// centred form over a box of radii r around u_c.
Interval gradient_term(const IMat& A, std::span<const Interval> uc, std::span<const double> r) {
  Interval s(0.0);
  for (int i = 0; i < A.rows; ++i)
    if (r[i] > 0) s += Interval(2.0) * Interval(row_dot(A, i, uc).mag()) * Interval(r[i]);
  return s;
}

// A piece of a face of the cube: u in the box, u[fixed] = ±1.
struct Piece {
  std::vector<Interval> u;
  int fixed;  // the coordinate held at ±1 (the cube face)
  int depth;
};

// What the cover proves on one piece of directions z = t T u (u on the piece): the forms of
// V = zᵀPz and of V̇ = zᵀ(MᵀP + PM)z + 2zᵀP(f(0) + R(z)) in u, enclosed over the piece.
class RayForms {
 public:
  enum class Verdict { proven, vacuous, open };

  RayForms(const LyapunovCertificate& cert, const IMat& M, std::span<const Interval> f0)
      : n_(static_cast<int>(cert.P.rows())), g_(cert.g), IT_(cert.T) {
    const IMat IP(cert.P), ITt = transpose(IT_);
    PT_ = IP * IT_;                                // P y = PT u
    Pt_ = ITt * IP * IT_;                          // V(t T u) = t² uᵀ Pt u
    Qt_ = ITt * (transpose(M) * IP + IP * M) * IT_;  // yᵀ(MᵀP + PM)y = uᵀ Qt u
    fl_.assign(n_, Interval(0.0));                 // yᵀP f(0) = fl · u
    for (int j = 0; j < n_; ++j)
      for (int k = 0; k < n_; ++k) fl_[j] += PT_(k, j) * f0[k];
    uc_.resize(n_);
    y_.resize(n_);
    py_.resize(n_);
    r_.resize(n_);
    rad_.resize(n_);
  }

  // Whether V̇ < 0 is proven on the piece's part of {eps ≤ V ≤ c} (vacuous: it has none).
  Verdict test(const Piece& p, const Interval& ieps, const Interval& ic, const RayRemainder& remainder) {
    const int n = n_;
    for (int i = 0; i < n; ++i) {
      uc_[i] = Interval(p.u[i].mid());
      rad_[i] = i == p.fixed ? 0.0 : std::max((Interval(p.u[i].hi) - uc_[i]).hi, (uc_[i] - Interval(p.u[i].lo)).hi);
    }
    // uᵀ Pt u over the piece: the larger of the direct lower bound, the centred form (the
    // second-order term dᵀ Pt d ≥ 0 dropped) and g |u|² ≥ g (|u|∞ = 1 on a face).
    const Interval pc = quad_form(Pt_, uc_, uc_);
    const Interval pg = gradient_term(Pt_, uc_, rad_);
    Interval d2(0.0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) d2 += Interval(Pt_(i, j).mag()) * Interval(rad_[i]) * Interval(rad_[j]);
    const Interval pd = quad_form(Pt_, p.u, p.u);
    const double v_lo = std::max({pd.lo, (pc - pg).lo, g_});
    const double v_hi = std::min(pd.hi, (pc + pg + d2).hi);
    if (!(v_lo > 0 && std::isfinite(v_hi))) return Verdict::open;
    const double t_hi = sqrt(ic / Interval(v_lo)).hi;
    const double t_lo = sqrt(ieps / Interval(v_hi)).lo;
    if (t_lo > t_hi) return Verdict::vacuous;  // the cone's points of V ≤ c all have V < eps
    const Interval t(t_lo, t_hi);
    // the quadratic term, centred form (dᵀ Qt d ≤ 0 dropped)
    const Interval q = quad_form(Qt_, uc_, uc_) + gradient_term(Qt_, uc_, rad_);
    if (!(q.hi < 0 && t_lo > 0)) return Verdict::open;
    for (int i = 0; i < n; ++i) {
      y_[i] = row_dot(IT_, i, p.u);
      py_[i] = row_dot(PT_, i, p.u);
    }
    if (!remainder(y_, t, r_.data())) return Verdict::open;
    Interval s = q;
    Interval F(0.0);
    for (int j = 0; j < n; ++j) F += fl_[j] * p.u[j];
    s += Interval(2.0) * F / t;
    for (int k = 0; k < n; ++k) s += Interval(2.0) * py_[k] * r_[k];
    return s.hi < 0 ? Verdict::proven : Verdict::open;
  }

  // The centre of the piece last tested.
  const std::vector<Interval>& centre() const { return uc_; }

 private:
  int n_;
  double g_;
  IMat IT_, PT_, Pt_, Qt_;
  std::vector<Interval> fl_, uc_, y_, py_, r_;
  std::vector<double> rad_;
};

}  // namespace

AnnulusCoverResult prove_annulus_decrease(const LyapunovCertificate& cert, const IMat& M,
                                          std::span<const Interval> f0, double eps, double c,
                                          const RayRemainder& remainder,
                                          const AnnulusCoverOptions& opt, const PointDerivative& vdot) {
  AnnulusCoverResult res;
  const int n = static_cast<int>(cert.P.rows());
  if (!(eps > 0) || !(c >= eps) || !std::isfinite(c) || M.rows != n || static_cast<int>(f0.size()) != n)
    return res;
  RayForms forms(cert, M, f0);
  std::vector<Piece> stack;
  for (int k = n - 1; k >= 0; --k)
    for (double s : {1.0, -1.0}) {
      Piece p{std::vector<Interval>(n, Interval(-1.0, 1.0)), k, 0};
      p.u[k] = Interval(s);
      stack.push_back(std::move(p));
    }
  const Interval ieps(eps), ic(c);
  while (!stack.empty()) {
    Piece p = std::move(stack.back());
    stack.pop_back();
    if (res.tested >= opt.max_pieces) return res;
    ++res.tested;
    res.depth = std::max(res.depth, p.depth);
    const RayForms::Verdict verdict = forms.test(p, ieps, ic, remainder);
    if (verdict == RayForms::Verdict::vacuous) ++res.vacuous;
    if (verdict != RayForms::Verdict::open) continue;
    if (vdot) {
      Vec ucm(n);
      for (int i = 0; i < n; ++i) ucm(i) = forms.centre()[i].lo;
      // the point of the boundary V = c on the ray through the piece's centre
      const Vec yz = cert.T * ucm;
      const Vec z = std::sqrt(c / std::max(yz.dot(cert.P * yz), 1e-300)) * yz;
      if (vdot(z.data()) >= 0) {
        res.refuted = true;
        return res;
      }
    }
    if (p.depth >= opt.max_depth) return res;
    int w = -1;
    for (int i = 0; i < n; ++i)
      if (i != p.fixed && (w < 0 || p.u[i].hi - p.u[i].lo > p.u[w].hi - p.u[w].lo)) w = i;
    const double m = p.u[w].mid();
    Piece a{p.u, p.fixed, p.depth + 1}, b{std::move(p.u), p.fixed, p.depth + 1};
    a.u[w].hi = m;
    b.u[w].lo = m;
    stack.push_back(std::move(b));
    stack.push_back(std::move(a));
  }
  res.proven = true;
  return res;
}

}  // namespace roasweep::validated
