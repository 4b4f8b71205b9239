// The line search for a boundary along a line, written once: the ROA' sides and their
// re-bisection under perturbed assumptions (engine/roa_search.h), the rays and directions
// of the region analyses (engine/region.h) and the payoff lattice of the fast tuning search
// (engine/tuning.h) are all "scan or expand to a bracket, bisect it, then check that
// the converging set is an interval".
//
// The coordinate is a distance from the equilibrium, T = double (SI or scaled units) or an
// integer lattice level (T = int: bisection ends at width 1, midpoints rounded down).
// `conv(x)` simulates (or looks up) the start at x and says whether it converged. A
// bracket [lo, hi] has lo converging (0: the equilibrium itself) and, when `found`, hi not
// converging; `on_fail()` is called right after every probe that became the new hi, so the
// caller can keep the evidence of the run at hi. Every function probes in a fixed order
// that depends only on the outcomes, so a search is deterministic.
#pragma once
#include <algorithm>
#include <optional>
#include <type_traits>

namespace roasweep::line_search {

template <class T>
struct Bracket {
  T lo{};              // converges
  T hi{};              // does not converge when found; else the cap
  bool found = false;  // false: no failing start up to the cap (lo is the last converging one)
};

template <class T>
T midpoint(T lo, T hi) {
  if constexpr (std::is_integral_v<T>) return lo + (hi - lo) / 2;
  else return 0.5 * (lo + hi);
}

// Outward scan over the points point(k0), point(k0 + 1), ... (capped at cap), from a known
// converging lo, to the first start that does not converge. *k_fail: the index of that
// point (unchanged when none failed).
template <class T, class Conv, class Point, class OnFail>
Bracket<T> scan(Conv&& conv, Point&& point, long k0, T lo, T cap, OnFail&& on_fail,
                long* k_fail = nullptr) {
  Bracket<T> b{lo, cap, false};
  for (long k = k0;; ++k) {
    const T x = std::min<T>(point(k), cap);
    if (conv(x)) {
      b.lo = x;
      if (x >= cap) break;
    } else {
      b.hi = x;
      b.found = true;
      on_fail();
      if (k_fail) *k_fail = k;
      break;
    }
  }
  return b;
}

// Upward expansion from a converging lo: probes lo + step, then from each new converging
// end a step twice as long, until a start fails or the next probe reaches cap. At cap:
// probe_cap probes cap itself, else the search stops there (found = false, lo < cap).
template <class T, class Conv, class OnFail>
Bracket<T> expand_up(Conv&& conv, T lo, T step, T cap, bool probe_cap, OnFail&& on_fail) {
  Bracket<T> b{lo, cap, false};
  for (;;) {
    const T x = b.lo + step;
    if (x >= cap) {
      if (probe_cap) {
        if (conv(cap)) {
          b.lo = cap;
        } else {
          b.found = true;
          on_fail();
        }
      }
      return b;
    }
    if (!conv(x)) {
      b.hi = x;
      b.found = true;
      on_fail();
      return b;
    }
    b.lo = x;
    step *= 2;
  }
}

// How a downward expansion places its probes below a failing hi: each step twice as long
// from the newest failing end (hi − s, hi − 3s, hi − 7s, ...), or at twice the distance
// from the start each time (hi − s, hi − 2s, hi − 4s, ...).
enum class Down { from_newest, from_start };

// Downward expansion from a failing hi to the first converging start (or 0: lo = 0, the
// equilibrium, when a probe would reach it).
template <class T, class Conv, class OnFail>
Bracket<T> expand_down(Conv&& conv, T hi, T step, Down mode, OnFail&& on_fail) {
  Bracket<T> b{T{}, hi, true};
  for (;;) {
    const T x = (mode == Down::from_start ? hi : b.hi) - step;
    if (x <= 0) {
      b.lo = T{};
      return b;
    }
    if (conv(x)) {
      b.lo = x;
      return b;
    }
    b.hi = x;
    on_fail();
    step *= 2;
  }
}

// A bracket around a guess x0 (0 < x0 ≤ cap): x0 is probed, then the bracket expanded
// upward (x0 converges) or downward (it does not) with first step `step`.
template <class T, class Conv, class OnFail>
Bracket<T> bracket_around(Conv&& conv, T x0, T step, T cap, bool probe_cap, Down down,
                          OnFail&& on_fail) {
  if (conv(x0)) return expand_up(conv, x0, step, cap, probe_cap, on_fail);
  on_fail();
  return expand_down(conv, x0, step, down, on_fail);
}

// Bisects a found bracket until hi − lo ≤ tol.
template <class T, class Conv, class OnFail>
void bisect(Conv&& conv, Bracket<T>& b, T tol, OnFail&& on_fail) {
  while (b.hi - b.lo > tol) {
    const T mid = midpoint(b.lo, b.hi);
    if (conv(mid)) {
      b.lo = mid;
    } else {
      b.hi = mid;
      on_fail();
    }
  }
}

// Interval check, inside half: the first of point(1), point(2), ..., point(n) below
// `boundary` that does not converge.
template <class T, class Conv, class Point>
std::optional<T> first_failing_inside(Conv&& conv, Point&& point, long n, T boundary) {
  for (long k = 1; k <= n; ++k) {
    const T x = point(k);
    if (x >= boundary) break;
    if (!conv(x)) return x;
  }
  return std::nullopt;
}

// Interval check, outside half: the first of x = first, next(x), next(next(x)), ... up to
// `end` that converges; points ≤ known_failing (the bracket's hi) are skipped unprobed.
template <class T, class Conv, class Next>
std::optional<T> first_converging_beyond(Conv&& conv, T first, Next&& next, T end, T known_failing) {
  for (T x = first; x <= end; x = next(x)) {
    if (x <= known_failing) continue;
    if (conv(x)) return x;
  }
  return std::nullopt;
}

}  // namespace roasweep::line_search
