#include "engine/polyfit.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "engine/linalg.h"

namespace roasweep {

ScaledPolynomial ScaledPolynomial::fit(std::span<const double> w, std::span<const double> y,
                                       int order) {
  if (order < 0) throw std::invalid_argument("polynomial order must be ≥ 0");
  if (w.size() != y.size()) throw std::invalid_argument("fit: w and y sizes differ");
  if (static_cast<int>(w.size()) < order + 1)
    throw std::invalid_argument("fit: need at least order+1 samples");
  const auto [lo, hi] = std::minmax_element(w.begin(), w.end());
  ScaledPolynomial p;
  p.center_ = 0.5 * (*lo + *hi);
  p.half_ = 0.5 * (*hi - *lo);
  if (!(p.half_ > 0)) throw std::invalid_argument("fit: all abscissae are equal");
  const Eigen::Index m = static_cast<Eigen::Index>(w.size());
  Mat V(m, order + 1);
  Vec b(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double s = (w[i] - p.center_) / p.half_;
    double pw = 1.0;
    for (int k = 0; k <= order; ++k) {
      V(i, k) = pw;
      pw *= s;
    }
    b(i) = y[i];
  }
  const Vec c = V.colPivHouseholderQr().solve(b);
  const auto sv = V.jacobiSvd().singularValues();
  p.cond_ = sv(0) / sv(sv.size() - 1);
  p.c_.assign(c.data(), c.data() + c.size());
  return p;
}

double ScaledPolynomial::eval(double w, int k) const {
  const double s = (w - center_) / half_;
  const int n = order();
  if (k > n) return 0.0;
  // d^k/ds^k of Σ c_j s^j, then chain rule (1/half)^k.
  double acc = 0.0;
  for (int j = n; j >= k; --j) {
    double fall = 1.0;  // j (j-1) … (j-k+1)
    for (int q = 0; q < k; ++q) fall *= static_cast<double>(j - q);
    acc = acc * s + c_[j] * fall;
  }
  double scale = 1.0;
  for (int q = 0; q < k; ++q) scale /= half_;
  return acc * scale;
}

void ScaledPolynomial::eval_derivs(double w, double* out, int count) const {
  switch (count) {
    case 1: return eval_derivs_fixed<1>(w, out);
    case 2: return eval_derivs_fixed<2>(w, out);
    case 3: return eval_derivs_fixed<3>(w, out);
    case 4: return eval_derivs_fixed<4>(w, out);
    case 5: return eval_derivs_fixed<5>(w, out);
    case 6: return eval_derivs_fixed<6>(w, out);
    case 7: return eval_derivs_fixed<7>(w, out);
    case 8: return eval_derivs_fixed<8>(w, out);
    default: throw std::invalid_argument("ScaledPolynomial::eval_derivs: count " + std::to_string(count) +
                                         " outside [1, 8]");
  }
}

void ScaledPolynomial::eval_derivs(const Interval& w, Interval* out, int count) const {
  const Interval h = Interval::quotient(1.0, half_);
  const Interval s = (w - Interval(center_)) * h;
  Interval d[8];
  for (int k = 0; k < count; ++k) d[k] = Interval(0.0);
  for (int j = order(); j >= 0; --j) {
    for (int k = count - 1; k >= 1; --k) d[k] = d[k] * s + d[k - 1];
    d[0] = d[0] * s + Interval(c_[j]);
  }
  Interval fact(1.0), hk(1.0);
  for (int k = 0; k < count; ++k) {
    if (k > 0) {
      fact *= Interval(static_cast<double>(k));
      hk *= h;
    }
    out[k] = d[k] * fact * hk;
  }
}

}  // namespace roasweep
