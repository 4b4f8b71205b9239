#include "models/ce152_ident.h"

#include <cmath>
#include <random>

#include "engine/autodiff.h"
#include "engine/error.h"

namespace roasweep::ce152 {

namespace {

// Residual g − (L0/m) f f′ i² of one steady state, on the scaled unknowns q = (L0 [mH],
// l_c [mm], r_c [mm]).
template <class T>
T residual(const SteadyState& s, const StaticModel& m, const T q[3]) {
  const double x = (s.y_v - m.b_v) / m.a_v_per_m;   // (29d)
  const double i = m.k_A_a_per_v * s.u_v;           // (29c)
  const T L0 = q[0] * 1e-3, lc = q[1] * 1e-3, rc = q[2] * 1e-3;
  // f(x) and f′(x) as functions of (l_c, r_c), (25)
  auto phi = [](const T& w, const T& r, T& v0, T& v1) {
    using std::sqrt;
    const T qq = w * w + r * r;
    const T sq = sqrt(qq);
    v0 = w / sq;
    v1 = r * r / (qq * sq);
  };
  T a0, a1, b0, b1;
  phi(T(x), rc, a0, a1);
  phi(T(x) - lc, rc, b0, b1);
  const T f = a0 - b0, fp = a1 - b1;
  return m.g_m_per_s2 - L0 / m.mass_kg * f * fp * (i * i);
}

}  // namespace

double mismatch_std(const std::vector<SteadyState>& data, const StaticModel& m, const CoilParams& p) {
  const double q[3] = {p.l0_h * 1e3, p.coil_length_m * 1e3, p.coil_radius_m * 1e3};
  double ss = 0;
  for (const SteadyState& s : data) {
    const double r = residual(s, m, q);
    ss += r * r;
  }
  return std::sqrt(ss / (static_cast<double>(data.size()) - 1.0));
}

namespace {

// The residuals of every steady state and their Jacobian at q = (L0 [mH], l_c [mm], r_c [mm]).
void residuals_and_jacobian(const std::vector<SteadyState>& data, const StaticModel& m, const Vec3& qq, Vec& r,
                            Mat& J) {
  const int n = static_cast<int>(data.size());
  r.resize(n);
  J.resize(n, 3);
  AutoDiff<3> qd[3];
  for (int k = 0; k < 3; ++k) qd[k] = ad_variable<3>(qq(k), k);
  for (int j = 0; j < n; ++j) {
    const AutoDiff<3> rj = residual(data[j], m, qd);
    r(j) = rj.value();
    for (int k = 0; k < 3; ++k) J(j, k) = rj.derivatives()(k);
  }
}

// The estimate's standard errors and correlations (Gauss–Newton covariance in SI units) from
// the Jacobian at the minimum and its sum of squared residuals.
void fill_covariance(IdentResult& res, const Mat& J, double cost, int n) {
  const double sigma2 = cost / std::max(1, n - 3);
  const Mat3 cov_scaled = sigma2 * (J.transpose() * J).inverse();
  const Mat3 cov = 1e-6 * cov_scaled;  // (mH, mm) → (H, m): factor 1e-3 per index
  res.std_error = cov.diagonal().cwiseSqrt();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) res.correlation(a, b) = cov(a, b) / (res.std_error(a) * res.std_error(b));
}

}  // namespace

IdentResult identify_static(const std::vector<SteadyState>& data, const StaticModel& m,
                            const CoilParams& start, int max_iterations) {
  const int n = static_cast<int>(data.size());
  if (n < 4) throw InputError("static identification needs at least 4 steady states, got " + std::to_string(n));
  if (!(start.coil_length_m > 0 && start.coil_radius_m > 0))
    throw InputError("static identification: start values of l_c and r_c must be > 0");
  Vec3 q(start.l0_h * 1e3, start.coil_length_m * 1e3, start.coil_radius_m * 1e3);
  // Residuals and Jacobian at q.
  auto eval = [&](const Vec3& qq, Vec& r, Mat& J) { residuals_and_jacobian(data, m, qq, r, J); };
  Vec r;
  Mat J;
  // L0 enters linearly: r = g − L0 w  →  L0 = Σ g w / Σ w² for the starting (l_c, r_c).
  {
    Vec3 q1 = q;
    q1(0) = 1.0;
    eval(q1, r, J);
    const Vec w = -J.col(0);  // ∂r/∂L0[mH] = −w
    if (w.squaredNorm() > 0) q(0) = m.g_m_per_s2 * w.sum() / w.squaredNorm();
  }
  eval(q, r, J);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  IdentResult res;
  int it = 0;
  for (; it < max_iterations; ++it) {
    const Mat3 JtJ = J.transpose() * J;
    const Vec3 g = J.transpose() * r;
    bool accepted = false;
    for (int tries = 0; tries < 40 && !accepted; ++tries) {
      Mat3 H = JtJ;
      for (int k = 0; k < 3; ++k) H(k, k) += lambda * std::max(JtJ(k, k), 1e-12);
      const Vec3 step = H.ldlt().solve(-g);
      Vec3 qn = q + step;
      if (!(qn(1) > 0 && qn(2) > 0)) {  // keep l_c, r_c positive
        lambda *= 10;
        continue;
      }
      Vec rn;
      Mat Jn;
      eval(qn, rn, Jn);
      const double cn = rn.squaredNorm();
      if (cn < cost) {
        const double rel = (cost - cn) / std::max(cost, 1e-300);
        const double step_rel = step.cwiseAbs().cwiseQuotient(q.cwiseAbs().cwiseMax(1e-12)).maxCoeff();
        q = qn;
        r = rn;
        J = Jn;
        cost = cn;
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
        if (rel < 1e-15 || step_rel < 1e-11) res.converged = true;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) {  // no descent direction left: at a minimum to working precision
      res.converged = true;
      break;
    }
    if (res.converged) break;
  }
  res.iterations = it;
  res.p = CoilParams{q(0) * 1e-3, q(1) * 1e-3, q(2) * 1e-3};
  res.std_m_per_s2 = std::sqrt(cost / (n - 1.0));
  fill_covariance(res, J, cost, n);
  return res;
}

std::vector<SteadyState> synthesize_steady_states(const StaticModel& m, const CoilParams& truth,
                                                  const SynthesisOptions& opt) {
  if (opt.positions < 2) throw InputError("synthesize_steady_states: need at least 2 positions");
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> nu(0.0, 1.0);
  std::vector<double> xs;
  for (int k = 0; k < opt.positions; ++k) {
    const double frac = opt.from_fraction + (opt.to_fraction - opt.from_fraction) * k / (opt.positions - 1);
    xs.push_back(opt.x_min_m * (1.0 - frac));  // 10 %: near the pad … 90 %: near the coil
  }
  std::vector<SteadyState> out;
  auto add = [&](double x) {
    double f[4];
    f_derivs(x, truth.coil_length_m, truth.coil_radius_m, f);
    const double i = std::sqrt(m.g_m_per_s2 * m.mass_kg / (truth.l0_h * f[0] * f[1]));  // (27a)
    SteadyState s;
    s.u_v = i / m.k_A_a_per_v + opt.noise_u_v * nu(rng);
    s.y_v = m.a_v_per_m * x + m.b_v + opt.noise_y_v * nu(rng);
    out.push_back(s);
  };
  for (double x : xs) add(x);                                         // closing in
  for (auto it = xs.rbegin(); it != xs.rend(); ++it) add(*it);        // backing off
  return out;
}

}  // namespace roasweep::ce152
