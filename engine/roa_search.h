// ROA' along a line: for each side of the equilibrium, bracket the first displacement
// whose simulation does not converge, then bisect to a tolerance (seed 000 §III-C).
//
// Plain path: scan outward from 0 in steps of scan_step until the first non-converging
// point (or scan_max), then bisect the last step. Fast path: given a hint (the boundary
// found for a neighbouring tuning or sweep point), probe the hint and expand a bracket
// geometrically around it, then bisect; tests check both paths agree to the tolerance.
//
// Interval check (optional, plain scan grid): all scan points inside the boundary must
// converge and none of the scan points beyond it, up to interval_check_factor × boundary,
// may converge; otherwise the converging set along the line is reported as not an interval.
#pragma once
#include <optional>

#include "engine/closed_loop.h"
#include "engine/integrator.h"
#include "engine/outcome.h"

namespace roasweep {

struct RoaOptions {
  double tol = 1e-5;         // bisection tolerance, SI units of the line (m): 0.01 mm
  double scan_step = 2.5e-4; // scan resolution (m): 0.25 mm
  double scan_max = 0.05;    // largest displacement tried on each side (m)
  bool check_interval = true;
  double interval_check_factor = 2.0;
};

struct RoaSide {
  double boundary = 0.0;       // converging up to here (≥ 0, to within tol)
  bool limited = false;        // every point up to scan_max converged: boundary = scan_max
  std::optional<bool> interval;  // set when the interval check ran
  double first_gap = 0.0;      // when not an interval: a converging point beyond the boundary
                               // (or a failing point inside it), signed
  Outcome outside_outcome = Outcome::undecided;  // how the first point outside ended
  long simulations = 0;
};

struct RoaResult {
  RoaSide low;   // negative displacements: x_L = low.boundary
  RoaSide high;  // positive displacements: x_H = high.boundary
  OutcomeCounts counts;
  long simulations() const { return counts.total(); }
  double payoff() const { return std::min(low.boundary, high.boundary); }  // P = min(x_L, x_H)
};

struct RoaHint {
  double low = 0.0, high = 0.0;  // previous boundaries; 0 = none
};

RoaResult find_roa(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                   const RoaOptions& ropt, const RoaHint* hint = nullptr);

// One side only; `direction` is −1 or +1.
RoaSide find_roa_side(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                      const RoaOptions& ropt, int direction, double hint, OutcomeCounts& counts);

}  // namespace roasweep
