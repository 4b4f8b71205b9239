// Interval arithmetic with outward rounding, for validated numerics (certified inner ROA'
// intervals, docs/architecture.md "Evidence travels with every result").
//
// An Interval [lo, hi] stands for every real number between lo and hi. Each operation
// computes its bounds in the default round-to-nearest mode and then moves the lower bound
// one unit in the last place down and the upper bound one up (next_down / next_up). IEEE 754
// +, −, ×, ÷ and sqrt are correctly rounded (error ≤ ½ ulp), so the exact real result of the
// operation on any members of the operands lies inside the computed interval. Sums and
// differences move a bound only when TwoSum shows the rounded sum is not exact. No rounding
// mode is switched, so the code is thread-safe, independent of the FPU state and
// deterministic (the same bits on every run and thread count). Transcendental functions
// are not provided: libm does not guarantee their rounding.
//
// Empty intervals are not represented; an operation whose result is undefined for some
// member (division by an interval containing 0, sqrt of a negative part) returns the
// whole real line [−inf, +inf], so any test of a bound on it fails: a proof that meets one
// is refused, never silently accepted.
#pragma once
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

namespace roasweep {

// Next double towards +inf / −inf (std::nextafter without the libm call).
inline double next_up(double x) {
  if (std::isnan(x) || x == std::numeric_limits<double>::infinity()) return x;
  if (x == 0.0) return std::numeric_limits<double>::denorm_min();
  const auto b = std::bit_cast<std::uint64_t>(x);
  return std::bit_cast<double>(x > 0 ? b + 1 : b - 1);
}
inline double next_down(double x) { return -next_up(-x); }

struct Interval {
  double lo = 0.0, hi = 0.0;

  constexpr Interval() = default;
  constexpr Interval(double v) : lo(v), hi(v) {}  // NOLINT: a point is an exact interval
  constexpr Interval(double l, double h) : lo(l), hi(h) {}

  static Interval entire() {
    const double inf = std::numeric_limits<double>::infinity();
    return {-inf, inf};
  }
  // The smallest interval of doubles containing the exact real value a/b (e.g. 1/3).
  static Interval quotient(double a, double b);

  double mid() const { return 0.5 * lo + 0.5 * hi; }  // not rounded outward: a point inside
  double rad() const { return next_up(0.5 * (hi - lo)); }  // ≥ half the width
  double width() const { return next_up(hi - lo); }
  double mag() const { return std::max(std::abs(lo), std::abs(hi)); }  // sup |x|
  double mig() const { return (lo <= 0 && hi >= 0) ? 0.0 : std::min(std::abs(lo), std::abs(hi)); }
  bool contains(double x) const { return lo <= x && x <= hi; }
  bool contains_zero() const { return lo <= 0.0 && 0.0 <= hi; }
  bool is_finite() const { return std::isfinite(lo) && std::isfinite(hi); }
};

inline Interval outward(double l, double h) { return {next_down(l), next_up(h)}; }

// x + y rounded down / up: the rounding error of the sum is known exactly (TwoSum, Knuth),
// so an exact sum (e.g. 0 + x) is not widened and a sum of non-negative terms stays
// non-negative.
inline double add_down(double x, double y) {
  const double s = x + y;
  if (!std::isfinite(s)) return std::isnan(s) ? -std::numeric_limits<double>::infinity() : s;
  const double bb = s - x, err = (x - (s - bb)) + (y - bb);
  return err < 0 ? next_down(s) : s;
}
inline double add_up(double x, double y) {
  const double s = x + y;
  if (!std::isfinite(s)) return std::isnan(s) ? std::numeric_limits<double>::infinity() : s;
  const double bb = s - x, err = (x - (s - bb)) + (y - bb);
  return err > 0 ? next_up(s) : s;
}

inline Interval operator+(const Interval& a, const Interval& b) {
  return {add_down(a.lo, b.lo), add_up(a.hi, b.hi)};
}
inline Interval operator-(const Interval& a, const Interval& b) {
  return {add_down(a.lo, -b.hi), add_up(a.hi, -b.lo)};
}
inline Interval operator-(const Interval& a) { return {-a.hi, -a.lo}; }  // exact

inline Interval operator*(const Interval& a, const Interval& b) {
  if (a.lo == a.hi && b.lo == b.hi) {
    const double p = a.lo * b.lo;
    return outward(p, p);
  }
  const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
  double l = std::min({p1, p2, p3, p4}), h = std::max({p1, p2, p3, p4});
  if (std::isnan(l) || std::isnan(h)) return Interval::entire();  // 0 × inf
  return outward(l, h);
}

inline Interval operator/(const Interval& a, const Interval& b) {
  if (b.contains_zero()) return Interval::entire();
  const double q1 = a.lo / b.lo, q2 = a.lo / b.hi, q3 = a.hi / b.lo, q4 = a.hi / b.hi;
  const double l = std::min({q1, q2, q3, q4}), h = std::max({q1, q2, q3, q4});
  if (std::isnan(l) || std::isnan(h)) return Interval::entire();
  return outward(l, h);
}

inline Interval Interval::quotient(double a, double b) { return Interval(a) / Interval(b); }

inline Interval& operator+=(Interval& a, const Interval& b) { return a = a + b; }
inline Interval& operator-=(Interval& a, const Interval& b) { return a = a - b; }
inline Interval& operator*=(Interval& a, const Interval& b) { return a = a * b; }
inline Interval& operator/=(Interval& a, const Interval& b) { return a = a / b; }

// x² (tighter than x·x when x contains 0: never negative).
inline Interval sqr(const Interval& x) {
  const double l = x.mig(), h = x.mag();
  return {l == 0.0 ? 0.0 : std::max(0.0, next_down(l * l)), next_up(h * h)};
}

inline Interval abs(const Interval& x) { return {x.mig(), x.mag()}; }

inline Interval sqrt(const Interval& x) {
  if (x.lo < 0.0) return Interval::entire();
  return {std::max(0.0, next_down(std::sqrt(x.lo))), next_up(std::sqrt(x.hi))};
}

inline Interval hull(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}
// Intersection; the caller must know that it is not empty (e.g. both enclose one value).
inline Interval intersect(const Interval& a, const Interval& b) {
  return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)};
}
inline bool disjoint(const Interval& a, const Interval& b) { return a.hi < b.lo || b.hi < a.lo; }

// x·f rounded down (the exact product's rounding error from an FMA: an exact product is not
// moved). For a proven lower bound shown in another unit (metres → millimetres).
inline double mul_down(double x, double f) {
  const double p = x * f;
  if (!std::isfinite(p)) return p;
  return std::fma(x, f, -p) < 0 ? next_down(p) : p;
}

// A proven non-negative lower bound v shown with `decimals` decimals (≤ 9), rounded toward
// zero: the printed number never exceeds v (printf's round-to-nearest could). Negative or
// non-finite v are printed as they are ("%.*f").
inline std::string fixed_toward_zero(double v, int decimals) {
  char buf[64];
  if (!(v >= 0) || !std::isfinite(v) || decimals < 0 || decimals > 9 || v > 1e15) {
    std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 17), v);
    return buf;
  }
  long long p10 = 1;
  for (int i = 0; i < decimals; ++i) p10 *= 10;
  // floor of a lower bound of v·10^d is at most the exact floor
  const auto k = static_cast<long long>(std::floor(mul_down(v, static_cast<double>(p10))));
  if (decimals == 0) std::snprintf(buf, sizeof buf, "%lld", k);
  else std::snprintf(buf, sizeof buf, "%lld.%0*lld", k / p10, decimals, k % p10);
  return buf;
}

}  // namespace roasweep
