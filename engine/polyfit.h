// Least-squares polynomial fits on a scaled abscissa, with analytic derivatives.
//
// The fit is done in s = (w − center)/half_width ∈ [−1, 1] by Householder QR of the
// Vandermonde matrix in s: the raw Vandermonde matrix in w (metres, powers up to 5) has a
// condition number near 1e20 and would lose every digit.
#pragma once
#include <span>
#include <vector>

#include "engine/interval.h"

namespace roasweep {

class ScaledPolynomial {
 public:
  ScaledPolynomial() = default;
  // Fits p of degree `order` to (w_i, y_i) in the least-squares sense. Requires at least
  // order+1 distinct abscissae.
  static ScaledPolynomial fit(std::span<const double> w, std::span<const double> y, int order);

  int order() const { return static_cast<int>(c_.size()) - 1; }
  double center() const { return center_; }
  double half_width() const { return half_; }
  const std::vector<double>& coefficients_scaled() const { return c_; }  // in s, ascending
  // Condition number (2-norm) of the scaled Vandermonde matrix used in the fit.
  double vandermonde_condition() const { return cond_; }

  double operator()(double w) const { return eval(w, 0); }
  // k-th derivative with respect to w at w (k = 0..order).
  double eval(double w, int k) const;
  // p, p′, …, p^(count−1) at w in one Horner pass (1 ≤ count ≤ 8: eval_derivs_fixed<count>;
  // std::invalid_argument otherwise).
  void eval_derivs(double w, double* out, int count) const;
  // Interval enclosures of p, p′, …, p^(count−1) over every w in `w` (count ≤ 8): Horner on
  // the Taylor coefficients in outward-rounded interval arithmetic, for the real polynomial
  // with the stored (double) coefficients, centre and half-width (engine/interval.h).
  void eval_derivs(const Interval& w, Interval* out, int count) const;
  // The same with the count known at compile time (unrolled), for right-hand sides that call
  // it millions of times. Horner on the Taylor coefficients: after the first loop
  // d[k] = (d^k p/ds^k)/k!, then the chain rule (1/half)^k and k!.
  template <int Count>
  void eval_derivs_fixed(double w, double* out) const {
    static_assert(Count >= 1 && Count <= 8);
    const double s = (w - center_) / half_;
    double d[Count] = {};
    for (int j = order(); j >= 0; --j) {
      for (int k = Count - 1; k >= 1; --k) d[k] = d[k] * s + d[k - 1];
      d[0] = d[0] * s + c_[j];
    }
    const double h = 1.0 / half_;
    double fact = 1.0, hk = 1.0;
    for (int k = 0; k < Count; ++k) {
      if (k > 0) {
        fact *= k;
        hk *= h;
      }
      out[k] = d[k] * fact * hk;
    }
  }

 private:
  std::vector<double> c_;  // ascending powers of s
  double center_ = 0.0, half_ = 1.0;
  double cond_ = 0.0;
};

}  // namespace roasweep
