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

}  // namespace roasweep
