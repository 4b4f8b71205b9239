// The damped Newton step of the log-barrier solvers (engine/ellipsoid_design.cpp,
// engine/saturated_lmi.cpp): backtracking along a descent direction until the barrier value
// decreases by the Armijo fraction 1/4 of the Newton decrement.
#pragma once

namespace roasweep::barrier {

// x ← x + s·dx for the first s in 1, 1/2, 1/4, … (60 halvings) with
// value(x + s·dx) ≤ f − s·dec/4, and f ← that value. False (x, f unchanged) when no such s
// exists at this precision.
template <class Vec, class Value>
bool backtrack(Vec& x, double& f, const Vec& dx, double dec, const Value& value) {
  double step = 1.0;
  for (int ls = 0; ls < 60; ++ls, step *= 0.5) {
    const Vec xn = x + step * dx;
    const double fn = value(xn);
    if (fn <= f - 0.25 * step * dec) {
      x = xn;
      f = fn;
      return true;
    }
  }
  return false;
}

}  // namespace roasweep::barrier
