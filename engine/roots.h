// Bracketed scalar root finding (Brent's method, Brent 1973, ch. 4).
#pragma once
#include <functional>
#include <optional>

namespace roasweep {

// Root of f in [a, b] given f(a)·f(b) ≤ 0, to absolute tolerance `xtol`.
double brent_root(const std::function<double(double)>& f, double a, double b, double xtol);

// Scans [lo, hi] in `n` equal steps for the first sign change of f (from lo upward) and
// refines it with brent_root. std::nullopt when f has no sign change on the grid.
std::optional<double> first_root_in(const std::function<double(double)>& f, double lo, double hi,
                                    int n, double xtol);

// The largest c in [lo, hi] (0 < lo < hi) for which `holds(c)` is true, for a predicate that
// is true below some threshold and false above it: hi if holds(hi); −1 if not even
// holds(lo); else bisection in log c for `iterations` steps, returning the last c where it
// held (at most a factor (hi/lo)^(2^−iterations) below the threshold). Used for the largest
// certified Lyapunov level of a closed loop.
double largest_holding(const std::function<bool(double)>& holds, double lo, double hi, int iterations);

// The first of start, start/2, start/4, ... (`halvings` values in all) for which `holds(c)`
// is true; −1 if none is, or if start ≤ 0. Used to take a floating-point estimate of a
// Lyapunov level down to one that an interval proof accepts.
double first_holding_halving(const std::function<bool(double)>& holds, double start, int halvings);

}  // namespace roasweep
