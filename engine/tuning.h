// Controller tuning by simulation (seed 000 §III-C): maximise the payoff
// P = min(x_L, x_H) over a scalar tuning parameter θ > 0 (β for seed 000), searched in
// log θ, subject to a settling-time constraint T(θ) ≤ T_s.
//
// Settling time: simulate from the small displacement `x0` along the ROA' line; T is the
// last time the deviation ‖x(t) − x_e‖ is above `fraction` × its initial value (sampled
// every `sample_dt` from CVODE's dense output over `horizon`); +∞ if it is still above at
// the horizon or the run does not converge. One definition with two readings of "the state
// vector's magnitude" (seed 000 §III-C), the same for every model (SettlingNorm):
//   state_si  the Euclidean norm of the whole closed-loop state deviation in SI units
//             (ClosedLoop::equilibrium_state), the literal reading;
//   position  |x_k − x_e,k| of the line's component k (ClosedLoop::line_component).
//
// Optimiser (deterministic): a coarse grid of `grid_per_decade` points per decade over
// [lo, hi]; infeasible points (T > T_s) are skipped without an ROA' search; the best
// feasible grid point is refined by golden-section search on its neighbouring grid cells
// to `log10_tol`. ROA' searches are warm-started from the nearest evaluated θ. The final θ*
// is re-evaluated with the plain scan and interval check.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"

namespace roasweep {

enum class SettlingNorm { state_si, position };
const char* settling_norm_name(SettlingNorm n);
std::optional<SettlingNorm> settling_norm_from_name(std::string_view name);

struct SettlingOptions {
  SettlingNorm norm = SettlingNorm::state_si;
  double x0 = 1e-4;          // displacement for the settling run (SI): 0.1 mm
  double fraction = 0.02;    // 2 % of the initial norm
  double horizon_s = 5.0;
  double sample_dt_s = 1e-3;
};

double settling_time(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                     const SettlingOptions& sopt, OutcomeCounts* counts = nullptr);

struct TuningOptions {
  double lo = 1e-10;
  double hi = 1e-2;
  int grid_per_decade = 2;
  double log10_tol = 0.02;
  double settling_max_s = 1.0;  // T_s
  SettlingOptions settling;
};

struct TuningEvaluation {
  double theta = 0.0;
  double settling_s = 0.0;
  bool feasible = false;
  double x_L = 0.0, x_H = 0.0;  // only when feasible
};

struct TuningResult {
  bool feasible = false;     // some θ in [lo, hi] met the settling constraint
  double theta = 0.0;        // θ*
  double settling_s = 0.0;   // T(θ*)
  RoaResult roa;             // ROA' at θ*, plain scan with interval check
  OutcomeCounts counts;      // every simulation of the search, settling runs included
  std::vector<TuningEvaluation> evaluations;  // in the order evaluated
};

using LoopFactory = std::function<std::shared_ptr<const ClosedLoop>(double theta)>;

TuningResult optimize_tuning(const LoopFactory& make_loop, Integrator& integ,
                             const IntegratorOptions& iopt, const RoaOptions& ropt,
                             const TuningOptions& topt);

// ROA' and settling time at a fixed θ (no optimisation), plain path with interval check.
TuningResult evaluate_fixed(const LoopFactory& make_loop, double theta, Integrator& integ,
                            const IntegratorOptions& iopt, const RoaOptions& ropt,
                            const TuningOptions& topt);

}  // namespace roasweep
