#include "engine/roa_search.h"

#include <algorithm>
#include <cmath>

namespace roasweep {

namespace {

struct Prober {
  const ClosedLoop& loop;
  Integrator& integ;
  const IntegratorOptions& iopt;
  int direction;
  OutcomeCounts& counts;
  long sims = 0;
  Outcome last = Outcome::undecided;
  bool operator()(double d) {
    const RunResult r = integ.run_displacement(loop, direction * d, iopt);
    counts.add(r.outcome, r.message);
    ++sims;
    last = r.outcome;
    return r.outcome == Outcome::converged;
  }
};

}  // namespace

RoaSide find_roa_side(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                      const RoaOptions& ropt, int direction, double hint, OutcomeCounts& counts) {
  Prober converges{loop, integ, iopt, direction, counts};
  RoaSide side;
  bool scanned = false;       // plain scan ran: all scan points below `lo` converged
  double lo = 0.0;            // converges (the equilibrium itself)
  double hi = ropt.scan_max;  // not known to fail yet
  bool have_hi = false;
  Outcome outside = Outcome::undecided;

  if (hint > 0 && hint < ropt.scan_max) {
    // Fast path: expand a bracket geometrically around the hint.
    double step = std::max(4.0 * ropt.tol, 0.02 * hint);
    if (converges(hint)) {
      lo = hint;
      for (double x = hint + step;; step *= 2, x = lo + step) {
        if (x >= ropt.scan_max) break;
        if (converges(x)) {
          lo = x;
        } else {
          hi = x;
          have_hi = true;
          outside = converges.last;
          break;
        }
      }
    } else {
      hi = hint;
      have_hi = true;
      outside = converges.last;
      for (double x = hint - step;; step *= 2, x = hint - step) {
        if (x <= 0) break;
        if (converges(x)) {
          lo = x;
          break;
        }
        hi = x;
        outside = converges.last;
      }
    }
  } else {
    // Plain path: scan outward from the equilibrium (this visits every scan point inside the
    // boundary, so the inside half of the interval check below is already done).
    scanned = true;
    for (int k = 1;; ++k) {
      const double x = std::min(k * ropt.scan_step, ropt.scan_max);
      if (converges(x)) {
        lo = x;
        if (x >= ropt.scan_max) break;
      } else {
        hi = x;
        have_hi = true;
        outside = converges.last;
        break;
      }
    }
  }

  if (!have_hi) {
    side.boundary = lo;
    side.limited = true;
  } else {
    while (hi - lo > ropt.tol) {
      const double mid = 0.5 * (lo + hi);
      if (converges(mid)) {
        lo = mid;
      } else {
        hi = mid;
        outside = converges.last;
      }
    }
    side.boundary = lo;
    side.outside_outcome = outside;
  }

  if (ropt.check_interval) {
    bool interval = true;
    const int n_in = static_cast<int>(std::floor(side.boundary / ropt.scan_step));
    for (int k = 1; k <= n_in && interval && !scanned; ++k) {
      const double x = k * ropt.scan_step;
      if (x >= side.boundary) break;
      if (!converges(x)) {
        interval = false;
        side.first_gap = direction * x;
      }
    }
    if (interval && !side.limited) {
      const double end =
          std::min(ropt.scan_max, ropt.interval_check_factor * std::max(side.boundary, ropt.scan_step));
      for (double x = (std::floor(side.boundary / ropt.scan_step) + 1) * ropt.scan_step; x <= end;
           x += ropt.scan_step) {
        if (x <= hi) continue;  // known to fail from the bisection
        if (converges(x)) {
          interval = false;
          side.first_gap = direction * x;
          break;
        }
      }
    }
    side.interval = interval;
  }
  side.simulations = converges.sims;
  return side;
}

RoaResult find_roa(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                   const RoaOptions& ropt, const RoaHint* hint) {
  RoaResult r;
  r.low = find_roa_side(loop, integ, iopt, ropt, -1, hint ? hint->low : 0.0, r.counts);
  r.high = find_roa_side(loop, integ, iopt, ropt, +1, hint ? hint->high : 0.0, r.counts);
  return r;
}

}  // namespace roasweep
