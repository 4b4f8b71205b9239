// A plain fixed-step Dormand–Prince 5(4) loop on a ClosedLoop: the cost floor of one
// trajectory (no step-size control, no events, no Newton iterations, no dense output;
// 6 right-hand-side evaluations per step thanks to FSAL). Used by the benchmarks to set
// CVODE's cost beside the cheapest explicit integration of the same accuracy.
//
// Coefficients: Dormand & Prince, J. Comput. Appl. Math. 6 (1980) 19–26, Table 2
// (also Hairer, Nørsett & Wanner, Solving ODEs I, Table II.5.2). Only the 5th-order
// solution is propagated; the embedded 4th-order one is not needed at a fixed step.
#pragma once
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/closed_loop.h"

namespace roasweep::bench {

struct Dp5Result {
  long steps = 0;
  long rhs_evals = 0;
  double x_end[16] = {};
};

// Integrates dx/dt = f(x) from x0 over [0, horizon] with n = round(horizon / h) equal steps.
// `on_step(k, t, x)` is called after every step k = 1..n (pass a no-op lambda when not
// needed; it inlines away). No heap allocation.
template <class OnStep>
Dp5Result dp5_fixed(const ClosedLoop& loop, const double* x0, double h, double horizon,
                    OnStep&& on_step) {
  constexpr int kMax = 16;
  const int n = loop.dim();
  if (n > kMax) throw std::logic_error("dp5_fixed: state dimension above 16");
  const long steps = std::lround(horizon / h);
  h = horizon / static_cast<double>(steps);
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                   a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                   a64 = 49.0 / 176, a65 = -5103.0 / 18656;
  constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784,
                   b6 = 11.0 / 84;
  double x[kMax], y[kMax], k1[kMax], k2[kMax], k3[kMax], k4[kMax], k5[kMax], k6[kMax];
  std::copy(x0, x0 + n, x);
  Dp5Result r;
  loop.rhs(x, k1);
  ++r.rhs_evals;
  for (long s = 1; s <= steps; ++s) {
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * a21 * k1[i];
    loop.rhs(y, k2);
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * (a31 * k1[i] + a32 * k2[i]);
    loop.rhs(y, k3);
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    loop.rhs(y, k4);
    for (int i = 0; i < n; ++i)
      y[i] = x[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    loop.rhs(y, k5);
    for (int i = 0; i < n; ++i)
      y[i] = x[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    loop.rhs(y, k6);
    for (int i = 0; i < n; ++i)
      x[i] += h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
    loop.rhs(x, k1);  // FSAL: the 7th stage is the next step's 1st
    r.rhs_evals += 6;
    on_step(s, s * h, static_cast<const double*>(x));
  }
  r.steps = steps;
  std::copy(x, x + n, r.x_end);
  return r;
}

}  // namespace roasweep::bench
