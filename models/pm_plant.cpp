// Seed 000's plant (models/pm_plant.h): the fitted magnet, the plant and its equilibrium,
// the linearisation and LQR gains, and the proven force bound of the escape criteria.
#include "models/pm_plant.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>
#include <vector>

#include "engine/autodiff.h"
#include "engine/care.h"
#include "engine/error.h"
#include "engine/interval.h"
#include "engine/roots.h"
#include "engine/text.h"
#include "engine/validated.h"

namespace roasweep::pm {

namespace {

// Lifts p^(k)(w) to the scalar type of w: for an AutoDiff, the derivative is p^(k+1)(w)·dw.
inline double lift(double, double pk, double) { return pk; }
template <int N>
AutoDiff<N> lift(const AutoDiff<N>& w, double pk, double pk1) {
  return AutoDiff<N>(pk, (pk1 * w.derivatives()).eval());
}

}  // namespace

std::string mm(double m) { return fmt_num(m * 1e3, "%g"); }

// ---------------------------------------------------------------------------- magnet --

MagnetModel::MagnetModel(const std::vector<double>& distance_m,
                         const std::vector<double>& field_t, const Params& p) {
  std::vector<double> inv_b2(field_t.size());
  for (std::size_t i = 0; i < field_t.size(); ++i) inv_b2[i] = 1.0 / (field_t[i] * field_t[i]);
  poly_ = ScaledPolynomial::fit(distance_m, inv_b2, p.fit_order);
  coef_ = coefficient_for(p);
  wmin_ = distance_m.front();
  wmax_ = distance_m.back();
}

double MagnetModel::coefficient_for(const Params& p) {
  const double chi = p.susceptibility;
  return p.magnet_scale * chi / (1.0 + chi / 3.0) / (2.0 * p.density_kg_per_m3 * p.mu0);
}

std::shared_ptr<const MagnetModel> MagnetModel::rescaled(const Params& p) const {
  auto m = std::make_shared<MagnetModel>(*this);
  m->coef_ = coefficient_for(p);
  return m;
}

template <class T>
void MagnetModel::accel_t(const T& w, T out[3]) const {
  // F/m = kC p′/p²;  with q = 1/p:  (p′/p²)′ = p″/p² − 2p′²/p³,
  // (p′/p²)″ = p‴/p² − 6p′p″/p³ + 6p′³/p⁴.
  // p … p‴ at w; an AutoDiff w also needs p⁗ for the derivative of p‴.
  double pv[5] = {0, 0, 0, 0, 0};
  if constexpr (std::is_same_v<T, double>)
    poly_.eval_derivs_fixed<4>(w, pv);
  else
    poly_.eval_derivs_fixed<5>(value(w), pv);
  const T p0 = lift(w, pv[0], pv[1]);
  const T p1 = lift(w, pv[1], pv[2]);
  const T p2 = lift(w, pv[2], pv[3]);
  const T p3 = lift(w, pv[3], pv[4]);
  const T q = 1.0 / p0;
  const T q2 = q * q;
  out[0] = coef_ * (p1 * q2);
  out[1] = coef_ * (p2 * q2 - 2.0 * p1 * p1 * q2 * q);
  out[2] = coef_ * (p3 * q2 - 6.0 * p1 * p2 * q2 * q + 6.0 * p1 * p1 * p1 * q2 * q2);
}

// The closed loop's right-hand side (models/pm_closed_loop.cpp) evaluates it in doubles and
// with forward derivatives for its Jacobian.
template void MagnetModel::accel_t<double>(const double&, double[3]) const;
template void MagnetModel::accel_t<AutoDiff<4>>(const AutoDiff<4>&, AutoDiff<4>[3]) const;

void MagnetModel::accel(double w, double out[4]) const {
  const AutoDiff<1> wd = ad_variable<1>(w, 0);
  AutoDiff<1> f[3];
  accel_t(wd, f);
  out[0] = f[0].value();
  out[1] = f[1].value();
  out[2] = f[2].value();
  out[3] = f[2].derivatives()(0);
}

double MagnetModel::accel(double w) const {
  double f[3];
  accel_t(w, f);
  return f[0];
}

double MagnetModel::field(double w) const { return 1.0 / std::sqrt(poly_(w)); }

// ----------------------------------------------------------------------------- plant --

void Plant::a_derivs(double z, double out[4]) const {
  double f[4];
  magnet->accel(z + d, f);
  out[0] = p.g_m_per_s2 - f[0];
  out[1] = -f[1];
  out[2] = -f[2];
  out[3] = -f[3];
}

Plant make_plant(const Params& p, std::shared_ptr<const MagnetModel> magnet) {
  Plant pl;
  pl.p = p;
  pl.magnet = std::move(magnet);
  const MagnetModel& m = *pl.magnet;
  auto excess = [&](double w) { return m.accel(w) - p.g_m_per_s2; };
  const auto root = first_root_in(excess, m.w_min(), m.w_max(), 400, 1e-12);
  if (!root) {
    std::ostringstream os;
    os << "magnet_scale k = " << p.magnet_scale << ": no equilibrium F_m(d)/m = g = "
       << p.g_m_per_s2 << " m/s^2 for d in the field data range [" << mm(m.w_min()) << ", "
       << mm(m.w_max()) << "] mm (F_m/m there runs from " << m.accel(m.w_min()) << " to "
       << m.accel(m.w_max()) << " m/s^2)";
    throw InputError(os.str());
  }
  pl.d = *root;
  double a[4];
  pl.a_derivs(0.0, a);
  pl.a1 = a[1];
  if (!(pl.a1 > 0))
    throw InputError("the fitted magnet force does not decrease with distance at d = " +
                     mm(pl.d) + " mm (a'(0) = " + std::to_string(pl.a1) +
                     "): no levitation equilibrium to stabilise");
  pl.sigma = 4.5 * p.viscosity_pa_s / (p.density_kg_per_m3 * p.radius_m * p.radius_m);
  return pl;
}

Linearization linearize(const Plant& plant) {
  const Params& p = plant.p;
  const double wn = p.omega_n_per_s, z = p.zeta;
  Linearization L;
  L.A << 0, 1, 0, 0,                           // (6a)
      plant.a1, -plant.sigma, -plant.a1, 0,    // (6b)
      0, 0, 0, 1,                              // (6c)
      0, 0, -wn * wn, -2 * z * wn;             // (6d)
  L.B << 0, 0, 0, wn * wn;
  return L;
}

LqrResult lqr_gains(double a1, double sigma, const Params& p, double beta, const LqrWeights& q) {
  const double wn = p.omega_n_per_s, z = p.zeta, al = p.alpha_per_s;
  Mat A(4, 4), B(4, 1), Q(4, 4), R(1, 1), N(4, 1);
  A << 0, 1, 0, 0, a1, -sigma, -a1, 0, 0, 0, 0, 1, 0, 0, -wn * wn, -2 * z * wn;
  B << 0, 0, 0, wn * wn;
  // Cost (8): x² + β ξ², ξ = c·s + ω_n² u, c = (0, 0, −ω_n², −(2ζω_n − α)); plus the
  // diagonal weights of v_x, ỹ, ṽ_y.
  Vec c(4);
  c << 0, 0, -wn * wn, -(2 * z * wn - al);
  Q = Mat::Zero(4, 4);
  Q(0, 0) = 1.0;
  Q += beta * c * c.transpose();
  const double extra[3] = {q.v, q.y, q.w};
  for (int i = 0; i < 3; ++i)
    if (extra[i] > 0) Q(i + 1, i + 1) += extra[i];
  R(0, 0) = beta * wn * wn * wn * wn;
  N = beta * wn * wn * c;
  return lqr(A, B, Q, R, N);
}

// ------------------------------------------------------------- escape certificates --


double certified_force_below(const MagnetModel& magnet, double c, double w_from) {
  const double inf = std::numeric_limits<double>::infinity();
  if (!(c > 0)) return inf;
  const ScaledPolynomial& P = magnet.inv_b2();
  const std::vector<double>& a = P.coefficients_scaled();
  const int n = static_cast<int>(a.size()) - 1;
  const double h = P.half_width(), ctr = P.center(), kC = magnet.coefficient();
  // F_m/m = kC p_w / p² with p_w = dp/dw = (dp/ds)/h, so F_m/m < c  ⇔  c p² − (kC/h) dp/ds > 0
  // wherever p > 0.
  // In outward-rounded interval arithmetic: the coefficients of c p² − (kC/h) p′ and the
  // Taylor shifts are enclosed, so Descartes' rule of signs is proven, not rounded.
  std::vector<Interval> pa(a.begin(), a.end()), q(2 * n + 1, Interval(0.0));
  const Interval ic(c), kch = Interval(kC) / Interval(h);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) q[i + j] += ic * pa[i] * pa[j];
  for (int i = 1; i <= n; ++i) q[i - 1] -= kch * Interval(static_cast<double>(i)) * pa[i];
  auto certified = [&](double w) {
    // p > 0 and the difference > 0 for every s ≥ s0.lo ≤ (w − ctr)/h, hence for every w′ ≥ w
    const Interval s0((Interval(w) - Interval(ctr)) / Interval(h));
    return validated::positive_on_half_line(validated::taylor_shift(pa, Interval(s0.lo))) &&
           validated::positive_on_half_line(validated::taylor_shift(q, Interval(s0.lo)));
  };
  const double w_end = 1.0;
  // Start at the crossing F_m/m = c beyond w_from (the certificate cannot hold before it).
  double w0 = w_from;
  if (magnet.accel(w_from) >= c) {
    const auto root = first_root_in([&](double w) { return magnet.accel(w) - c; }, w_from, w_end,
                                    2000, 1e-12);
    if (!root) return inf;
    w0 = *root;
  }
  // Certification is monotone in w (shifting a polynomial with non-negative coefficients
  // by t > 0 keeps them non-negative): grow a step geometrically, then bisect to 0.01 mm.
  if (certified(w0)) return w0;
  double bad = w0, step = 1e-5, good = inf;
  for (double w = w0 + step; w <= w_end; step *= 2, w = w0 + step) {
    if (certified(w)) {
      good = w;
      break;
    }
    bad = w;
  }
  if (!std::isfinite(good)) return inf;
  while (good - bad > 1e-5) {
    const double mid = 0.5 * (good + bad);
    (certified(mid) ? good : bad) = mid;
  }
  return good;
}

}  // namespace roasweep::pm
