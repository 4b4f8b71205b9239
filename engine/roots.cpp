#include "engine/roots.h"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace roasweep {

double brent_root(const std::function<double(double)>& f, double a, double b, double xtol) {
  double fa = f(a), fb = f(b);
  if (fa == 0) return a;
  if (fb == 0) return b;
  if (fa * fb > 0) throw std::invalid_argument("brent_root: root not bracketed");
  double c = a, fc = fa, d = b - a, e = d;
  for (int it = 0; it < 200; ++it) {
    if (fb * fc > 0) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b; b = c; c = a;
      fa = fb; fb = fc; fc = fa;
    }
    const double tol = 2.0 * 1e-16 * std::abs(b) + 0.5 * xtol;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0) return b;
    if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {
        q = fa / fc;
        r = fb / fc;
        p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0) q = -q; else p = -p;
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m;
        e = d;
      }
    } else {
      d = m;
      e = d;
    }
    a = b;
    fa = fb;
    b += (std::abs(d) > tol) ? d : (m > 0 ? tol : -tol);
    fb = f(b);
  }
  return b;
}

std::optional<double> first_root_in(const std::function<double(double)>& f, double lo, double hi,
                                    int n, double xtol) {
  double x0 = lo, f0 = f(lo);
  for (int i = 1; i <= n; ++i) {
    const double x1 = lo + (hi - lo) * i / n;
    const double f1 = f(x1);
    if (std::isfinite(f0) && std::isfinite(f1) && f0 * f1 <= 0) {
      return brent_root(f, x0, x1, xtol);
    }
    x0 = x1;
    f0 = f1;
  }
  return std::nullopt;
}

double largest_holding(const std::function<bool(double)>& holds, double lo, double hi, int iterations) {
  double l = std::log(lo), h = std::log(hi);
  if (holds(std::exp(h))) return std::exp(h);
  if (!holds(std::exp(l))) return -1.0;
  for (int k = 0; k < iterations; ++k) {
    const double mid = 0.5 * (l + h);
    (holds(std::exp(mid)) ? l : h) = mid;
  }
  return std::exp(l);
}

double first_holding_halving(const std::function<bool(double)>& holds, double start, int halvings) {
  for (int k = 0; k < halvings && start > 0; ++k) {
    const double c = std::ldexp(start, -k);
    if (holds(c)) return c;
  }
  return -1.0;
}

}  // namespace roasweep
