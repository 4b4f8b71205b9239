// Mode `corner` of roasweep_saturated_arcs: how wide a piece of the ROA' line an affine
// (first-order in the piece's parameter) set model carries through the saturation corner
// ξ = ±αS into the certified ellipsoid (docs/certificates.md, "Crossing the corner").
//
// A piece x0 = m + u·ρ, u ∈ [−1, 1], is represented as z(t; u) ∈ z̃(t) + u s(t) + E(t),
// |E|_N ≤ ε(t): z̃ the reference from m, s = ρ ∂z/∂x0 (variational equation along z̃, the
// Jacobian of z̃'s own branch of sat; a transversal crossing needs no jump of s because sat
// is continuous) and ε the remainder, grown as
//   ε′ ≤ μ_N(J(z̃)) ε + R₂ + [window] |e4|_N φ (|∇ξ·s| + ξ₂ + |∇ξ|_N* ε),
// R₂ the smooth second-order source max_u |g(z̃ + us) − g(z̃) − u J s|_N (g: f with z̃'s
// branch of sat), the last term the kink of sat while αS lies within Δ = |∇ξ·s| + ξ₂ +
// |∇ξ|_N* ε of ξ̃ (φ = a′(q)/a′(0), ξ₂ the second-order part of ξ over the piece), for the
// part τ ≈ 2Δ/|ξ̃′| of a step that the band needs to pass the corner.
// A MEASUREMENT, NOT A PROOF: everything is floating point at the reference (μ, R₂ and ξ₂ by
// sampling u ∈ {±½, ±1}), i.e. an optimistic estimate of what a validated version (interval
// enclosures over the tube) can reach; the true remainder of the piece's two ends, simulated
// beside it, is printed as a check that ε bounds it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"

using namespace roasweep;

namespace {

struct Corner {
  const pm::Plant& plant;
  pm::FlCertifier fc;
  validated::FlowModel fm;
  double S;  // αS
  Corner(const pm::PmClosedLoop& L)
      : plant(L.plant()), fc(L.plant(), L.gains()), fm(), S(L.plant().p.alpha_per_s * L.plant().p.slew_rate_m_per_s) {
    fc.set_saturated(true);
    fm = fc.flow_model();
  }
  Vec4 f(const Vec4& z) const {
    Vec4 r;
    fm.f_point(z.data(), r.data());
    return r;
  }
  // φ = a′(q)/a′(0) with a(q) = a′(0)(ζ1 − ζ3) (Newton from q = ζ1 − ζ3)
  double phi(const Vec4& z) const {
    const double e = plant.a1 * (z(0) - z(2));
    double q = z(0) - z(2), a[4];
    for (int it = 0; it < 40; ++it) {
      plant.a_derivs(q, a);
      const double dq = (a[0] - e) / a[1];
      q -= dq;
      if (std::abs(dq) < 1e-16) break;
    }
    plant.a_derivs(q, a);
    return a[1] / plant.a1;
  }
  // Jacobian of the branch of sat at z (a point box: sat′ ∈ {0, 1} off the corner)
  Mat4 jac(const Vec4& z) const {
    Interval b[4], J[16];
    for (int i = 0; i < 4; ++i) b[i] = Interval(z(i));
    Mat4 m = Mat4::Constant(NAN);
    if (!fm.jac_box(std::span<const Interval>(b, 4), J)) return m;
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = J[i].mid();
    return m;
  }
  double xi(const Vec4& z) const { return fc.xi_point(z); }
  // Jacobian of g, f with the branch `br` (+1, −1: saturated; 0: not) of sat extended
  // smoothly: M − e4 ∇(φ (ξ − br αS)) (central differences; an estimate).
  Mat4 jac_branch(const Vec4& z, int br) const {
    Mat4 J = fc.closed_loop().mid();
    if (br == 0) return J;
    for (int j = 0; j < 4; ++j) {
      const double hj = 1e-7 * std::max(1e-3, std::abs(z(j)));
      Vec4 a = z, b = z;
      a(j) += hj;
      b(j) -= hj;
      J(3, j) -= (phi(a) * (xi(a) - br * S) - phi(b) * (xi(b) - br * S)) / (2 * hj);
    }
    return J;
  }
  Vec4 grad_xi(const Vec4& z) const {
    Vec4 g;
    for (int j = 0; j < 4; ++j) {
      const double hj = 1e-7 * std::max(1e-3, std::abs(z(j)));
      Vec4 a = z, b = z;
      a(j) += hj;
      b(j) -= hj;
      g(j) = (xi(a) - xi(b)) / (2 * hj);
    }
    return g;
  }
  // dz(ξ) − dz_b(ξ): the kink relative to the branch of ξ_ref (dz = ξ − sat ξ)
  double kink(double x, double xref) const {
    const double dz = x - std::clamp(x, -S, S);
    const double dzb = xref > S ? x - S : (xref < -S ? x + S : 0.0);
    return dz - dzb;
  }
};

double lognorm(const Mat4& J, const Mat4& N, const Mat4& Linv) {
  const Mat4 A = Linv * (J.transpose() * N + N * J) * Linv.transpose() * 0.5;
  return symmetric_eigenvalues(Mat4(0.5 * (A + A.transpose()))).maxCoeff();
}
double nrm(const Vec4& v, const Mat4& N) { return std::sqrt(v.dot(N * v)); }

// `sampled` ≥ 3: FlCertifier::branch_jacobian of the branch `sampled` − 4 over the box;
// `sampled` < 2: the radius the variation of the Jacobian of the reference's branch g
// (jac_branch, branch `sampled`) at the box's 16 corners takes (what a tight enclosure of
// g's Jacobian would reach) instead of flow_model's interval Jacobian (2: with the corner's
// hull sat′ ∈ [0, 1] where the box straddles it).
double hull_lognorm(const Corner& C, const Vec4& z, const Vec4& s, double eps, const Mat4& N,
                    const Mat4& Linv, int sampled, Mat4* dev = nullptr) {
  const Mat4 Ninv = N.inverse();
  Interval b[4], J[16];
  for (int i = 0; i < 4; ++i) {
    const double w = std::abs(s(i)) + eps * std::sqrt(Ninv(i, i));
    b[i] = Interval(z(i) - w, z(i) + w);
  }
  const std::span<const Interval> box(b, 4);
  if (sampled >= 3 ? !C.fc.branch_jacobian(box, sampled - 4, J) : !C.fm.jac_box(box, J)) return NAN;
  Mat4 Jm, Jr;
  for (int i = 0; i < 16; ++i) Jm(i / 4, i % 4) = J[i].mid(), Jr(i / 4, i % 4) = J[i].rad();
  if (sampled < 2) {  // the branch `sampled` of the reference
    Jm = C.jac_branch(z, sampled);
    Jr.setZero();
    for (int k = 0; k < 16; ++k) {
      Vec4 zc = z;
      for (int i = 0; i < 4; ++i) zc(i) += (k >> i & 1) ? b[i].hi - z(i) : b[i].lo - z(i);
      Jr = Jr.cwiseMax((C.jac_branch(zc, sampled) - Jm).cwiseAbs());
    }
  }
  const Mat4 Na = N.cwiseAbs();
  if (dev) *dev = Jr + (Jm - C.jac_branch(z, sampled >= 3 ? sampled - 4 : 0)).cwiseAbs();  // |J(hull) − J(z̃)|
  return lognorm(Jm, N, Linv) +
         (Linv.cwiseAbs() * (Jr.transpose() * Na + Na * Jr) * Linv.cwiseAbs().transpose()).norm();
}

void rk4_pair(const Corner& C, Vec4& z, Vec4& s, double h) {
  auto F = [&](const Vec4& a, const Vec4& b, Vec4& fa, Vec4& fb) {
    fa = C.f(a);
    fb = C.jac(a) * b;
  };
  Vec4 k1, l1, k2, l2, k3, l3, k4, l4;
  F(z, s, k1, l1);
  F(z + 0.5 * h * k1, s + 0.5 * h * l1, k2, l2);
  F(z + 0.5 * h * k2, s + 0.5 * h * l2, k3, l3);
  F(z + h * k3, s + h * l3, k4, l4);
  z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  s += h / 6 * (l1 + 2 * l2 + 2 * l3 + l4);
}

void rk4_zeta(const Corner& C, Vec4& z, double h) {
  const Vec4 k1 = C.f(z), k2 = C.f(z + 0.5 * h * k1), k3 = C.f(z + 0.5 * h * k2), k4 = C.f(z + h * k3);
  z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

struct PieceResult {
  bool entered = false;
  const char* why = "horizon";
  double t = 0, eps_max = 0, eps_end = 0, s_end = 0, win_time = 0, mu_int = 0, kink_gain = 0;
  double eps_pre = 0, eps_post = 0, true_rem = 0;  // ε before / after the first window
  int windows = 0;
};

// The affine model of the piece [m − ρ, m + ρ] until inside E_c of (P, c): the error norm N.
// `mu_mode`: the ε multiplier from J(z̃) alone (0); the largest log-norm of g's Jacobian (the
// reference's branch) at z̃ + us over the sampled u (1); flow_model's interval Jacobian over
// the box hull of z̃ ± s ± ε, its mid's log-norm plus the radius term of validated_flow's
// lognorm_bound (2); that radius term with the variation of g's Jacobian at the hull's
// corners (3); the interval Jacobian of g (FlCertifier::branch_jacobian, the gains cancelled)
// over that hull (4); and (5) with R₂ bounded by its mean-value form |(J(hull) − J(z̃)) s|.
PieceResult run_piece(const Corner& C, double m, double rho, const Mat4& P, double c, const Mat4& N,
                      double h, double t_max, int mu_mode) {
  PieceResult res;
  const Mat4 Linv = Mat4(Eigen::LLT<Mat4>(N).matrixL()).inverse(), Ninv = N.inverse();
  const Mat4 PL = Linv * P * Linv.transpose();
  const double kappa = std::sqrt(symmetric_eigenvalues(PL).maxCoeff());
  const double e4 = std::sqrt(N(3, 3)), sc = std::sqrt(c);
  double a[4];
  C.plant.a_derivs(m, a);
  Vec4 z = C.fc.initial_zeta(m), s(rho, 0, rho * (1 - a[1] / C.plant.a1), 0);
  double eps = std::abs(a[2] / C.plant.a1) * std::sqrt(N(2, 2)) * rho * rho / 2;
  Vec4 zp = C.fc.initial_zeta(m + rho), zm = C.fc.initial_zeta(m - rho);  // the true ends
  bool in_win = false, first_done = false;
  for (double t = 0; t < t_max; t += h) {
    const double xr = C.xi(z);
    if (std::isnan(xr)) return res.why = "left the coordinates' domain", res;
    if (std::max(nrm(z + s, P), nrm(z - s, P)) + kappa * eps <= sc) {
      res.entered = true, res.why = "entered", res.t = t;
      break;
    }
    const Mat4 J = C.jac(z);
    if (!J.allFinite()) return res.why = "jacobian not finite", res;
    double mu = lognorm(J, N, Linv);
    const int br = xr > C.S ? 1 : (xr < -C.S ? -1 : 0);
    if (mu_mode == 1)
      for (double u : {-1.0, -0.5, 0.5, 1.0}) mu = std::max(mu, lognorm(C.jac_branch(z + u * s, br), N, Linv));
    Mat4 dev = Mat4::Zero();
    if (mu_mode >= 2)
      mu = hull_lognorm(C, z, s, eps, N, Linv, mu_mode == 3 ? br : (mu_mode >= 4 ? br + 4 : 2), &dev);
    if (!std::isfinite(mu)) return res.why = "tube not admissible", res;
    const Vec4 fz = C.f(z), g = C.grad_xi(z);
    double r2 = 0, xi2 = 0;
    const double xs = 0.5 * (C.xi(z + s) - C.xi(z - s));
    for (double u : {-1.0, -0.5, 0.5, 1.0}) {
      const Vec4 zu = z + u * s;
      const double xu = C.xi(zu);
      Vec4 rs = C.f(zu) - fz - u * (J * s);
      rs(3) += C.phi(zu) * C.kink(xu, xr);  // remove the kink: the branch's smooth g
      r2 = std::max(r2, nrm(rs, N));
      xi2 = std::max(xi2, std::abs(xu - xr - u * xs));
    }
    // mode 5: R₂ by the mean-value form |(J(hull) − J(z̃)) s| instead of sampled
    if (mu_mode == 5) r2 = std::max(r2, nrm(dev * s.cwiseAbs(), N.cwiseAbs()));
    const double gd = std::sqrt(g.dot(Ninv * g)), del = std::abs(xs) + xi2 + gd * eps;
    // the band [ξ̃ − Δ, ξ̃ + Δ] over the step meets a corner: the time it needs to pass it
    Vec4 zn = z, sn = s;
    rk4_pair(C, zn, sn, h);
    const double xn = C.xi(zn), lo = std::min(xr, xn) - del, hi = std::max(xr, xn) + del;
    const bool act = (lo <= C.S && C.S <= hi) || (lo <= -C.S && -C.S <= hi);
    double tau = 0;
    if (act) tau = std::min(h, 2 * del / std::max(std::abs(xn - xr) / h, 1e-300));
    const double ph = C.phi(z), G = act ? e4 * ph * gd : 0.0;
    const double forcing = r2 * h + (act ? e4 * ph * (std::abs(xs) + xi2) * tau : 0.0);
    const double growth = std::exp(mu * h + G * tau);
    if (act && !in_win) {
      ++res.windows;
      if (!first_done) res.eps_pre = eps;
    }
    if (!act && in_win && !first_done) first_done = true, res.eps_post = eps;
    in_win = act;
    res.win_time += tau;
    res.mu_int += mu * h;
    res.kink_gain += G * tau;
    eps = eps * growth + forcing * std::max(1.0, growth);
    z = zn, s = sn;
    rk4_zeta(C, zp, h), rk4_zeta(C, zm, h);
    res.true_rem = std::max({res.true_rem, nrm(zp - z - s, N), nrm(zm - z + s, N)});
    res.eps_max = std::max(res.eps_max, eps);
    res.t = t + h;
    if (!std::isfinite(eps) || eps > 1e3 * sc) return res.why = "remainder exploded", res.eps_end = eps, res;
  }
  res.eps_end = eps;
  res.s_end = nrm(s, N);
  return res;
}

}  // namespace

// For each side: pieces of width w = 2ρ starting at `factors` times the larger
// certificate's bound (saturated loop's ellipsoid allowed), into that side's ellipsoid, in
// the norms W (Lyapunov matrix of M) and P.
void corner_mode(const pm::PmClosedLoop& L, const std::vector<double>& factors) {
  const Corner C(L);
  const auto r = C.fc.certify_detail();
  if (!r.low || !r.high) return (void)std::printf("no certificate\n");
  const Mat4 Mm = C.fc.closed_loop().mid();
  const Mat4 W = lyapunov(Mm, Mat::Identity(4, 4));
  const double rate = std::max({eigenvalues(Mm).cwiseAbs().maxCoeff(), C.plant.sigma, C.plant.p.alpha_per_s});
  const double h = 0.02 / rate;
  for (int side : {+1, -1}) {
    const auto& pr = side > 0 ? *r.high : *r.low;
    const double bound = side > 0 ? pr.high : pr.low;
    std::printf("side %+d: design %d, bound %.4f mm, sqrt(c) %.3g, h %.3g s\n", side, pr.design, bound * 1e3,
                std::sqrt(pr.level), h);
    for (double f : factors)
      for (int mm = 0; mm < 6; ++mm)
      for (double w : {1e-7, 1e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3})
        for (int ni = 0; ni < 2; ++ni) {
          const Mat4 N = ni == 0 ? W : Mat4(pr.cert.P);
          const double m = side * (f * bound + 0.5 * w);
          const PieceResult p = run_piece(C, m, 0.5 * w, pr.cert.P, pr.level, N, h, 1.0, mm);
          std::printf("  x0 %.2fx mu%d w %6.0e m %s: %-28s t %.4f s, windows %d (%.2e s), int mu %.1f, kink gain %.3g,"
                      " eps pre/post 1st window %.2e/%.2e, eps max %.2e, true rem %.2e\n",
                      f, mm, w, ni ? "P" : "W", p.why, p.t, p.windows, p.win_time, p.mu_int, p.kink_gain, p.eps_pre,
                      p.eps_post, p.eps_max, p.true_rem);
        }
  }
}

// The interval Jacobian of flow_model over boxes of half-width δ around a state: the width
// of its last row and the log-norm bound that its radius allows (as lognorm_bound does).
void corner_jacobian(const pm::PmClosedLoop& L, double x0, const Mat4& N) {
  const Corner C(L);
  const Vec4 z = C.fc.initial_zeta(x0);
  const Mat4 Linv = Mat4(Eigen::LLT<Mat4>(N).matrixL()).inverse();
  std::printf("x0 %.3f mm: xi = %.3f alpha S, pointwise mu_N %.3g 1/s\n", x0 * 1e3, C.xi(z) / C.S,
              lognorm(C.jac(z), N, Linv));
  for (double d : {0.0, 1e-9, 1e-7, 1e-6, 1e-5, 1e-4}) {
    Interval b[4], J[16];
    for (int i = 0; i < 4; ++i) b[i] = Interval(z(i) - d, z(i) + d);
    if (!C.fm.jac_box(std::span<const Interval>(b, 4), J)) {
      std::printf("  delta %.0e: not admissible\n", d);
      continue;
    }
    Mat4 Jm, Jr;
    for (int i = 0; i < 16; ++i) Jm(i / 4, i % 4) = J[i].mid(), Jr(i / 4, i % 4) = J[i].rad();
    const Mat4 Na = N.cwiseAbs();
    const double rad = (Linv.cwiseAbs() * (Jr.transpose() * Na + Na * Jr) * Linv.cwiseAbs().transpose()).norm();
    const Mat4 J0 = C.jac(z);
    Mat4 dmax = Mat4::Zero();
    for (int k = 0; k < 16; ++k) {  // the box's corners: the Jacobian's true variation
      Vec4 zc = z;
      for (int i = 0; i < 4; ++i) zc(i) += (k >> i & 1) ? d : -d;
      dmax = dmax.cwiseMax((C.jac(zc) - J0).cwiseAbs());
    }
    std::printf("  delta %.0e: row 4 variation at the corners %.3g %.3g %.3g %.3g\n", d, dmax(3, 0), dmax(3, 1),
                dmax(3, 2), dmax(3, 3));
    Interval Jb[16];
    const int br = C.xi(z) > C.S ? 1 : (C.xi(z) < -C.S ? -1 : 0);
    if (C.fc.branch_jacobian(std::span<const Interval>(b, 4), br, Jb))
      std::printf("  delta %.0e: branch_jacobian row 4 mid %.6g %.6g %.6g %.6g (point: %.6g %.6g %.6g %.6g), "
                  "radii %.3g %.3g %.3g %.3g\n", d, Jb[12].mid(), Jb[13].mid(), Jb[14].mid(), Jb[15].mid(),
                  J0(3, 0), J0(3, 1), J0(3, 2), J0(3, 3), Jb[12].rad(), Jb[13].rad(), Jb[14].rad(), Jb[15].rad());
    {  // the terms of branch_jacobian's c_E coefficient (scratch: where its width comes from)
      const Interval a1(C.plant.a1), E = a1 * (b[0] - b[2]), D = b[1] - b[3];
      const auto q = C.fc.q_of(E);
      if (!q) continue;
      Interval ad[4];
      C.fc.a_derivs(*q, ad, 3);
      const Interval inv = Interval(1.0) / ad[1], as = Interval(C.plant.p.alpha_per_s) - Interval(C.plant.sigma);
      const Interval rho = ad[1] / a1, drho = ad[2] * inv / a1;
      const Interval dw = (ad[3] * ad[1] - Interval(2.0) * sqr(ad[2])) * sqr(sqr(inv));
      std::printf("  delta %.0e: q rad %.3g; a' a'' a''' rad %.3g %.3g %.3g (mid %.3g %.3g %.3g); terms x a1: "
                  "rho %.3g, drho(E + as z2) %.3g, a1 dw D^2 %.3g, drho S %.3g\n", d, q->rad(), ad[1].rad(),
                  ad[2].rad(), ad[3].rad(), ad[1].mid(), ad[2].mid(), ad[3].mid(), (rho * a1).rad(),
                  (drho * (E + as * b[1]) * a1).rad(), (a1 * dw * sqr(D) * a1).rad(),
                  (drho * Interval(C.S) * a1).rad());
    }
    std::printf("  delta %.0e: row 4 radii %.3g %.3g %.3g %.3g, mu(mid) %.3g + radius term %.3g 1/s\n", d, Jr(3, 0),
                Jr(3, 1), Jr(3, 2), Jr(3, 3), lognorm(Jm, N, Linv), rad);
  }
}
