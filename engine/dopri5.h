// The explicit Dormand–Prince 5(4) path of the Integrator (Method::dopri5), for non-stiff
// loops: the pair of Dormand & Prince (1980) with Hairer's step-size control (PI, safety
// 0.9, step ratio in [0.2, 10]), his initial-step guess and his order-4 continuous
// extension (Hairer, Nørsett & Wanner, Solving ODEs I, 2nd ed., §II.4–II.6 and the code
// DOPRI5), on plain arrays with the state length a compile-time constant for the common
// sizes. Same contract as the CVODE path (docs/architecture.md, "the integrator"):
//  * error norm: RMS over the components of e_i / (atol_i + rtol·max(|y_i|, |y1_i|)),
//    atol_i = atol × the loop's abs_tol_scale;
//  * stop events: each root function is watched for a sign change in its direction at the
//    end of every accepted step; a crossing is located on the continuous extension (Illinois
//    regula falsi, to CVODE's root tolerance 100·u·(|t| + |h|)) and the earliest one ends
//    the run there, with the interpolated state;
//  * restart events (kinks of f): the step is retaken to end exactly on the located kink,
//    so no step straddles the corner (the one-step analogue of CVODE's restart), counted in
//    RunResult::restarts; ignored when use_restart_events is off;
//  * early stop on convergence after every accepted step; the horizon is hit exactly;
//  * SampleObserver: samples from the continuous extension;
//  * failures (step budget, step size below round-off, bad tolerances) are one
//    Outcome::solver_failure with a message under the CVODE flag name of the same
//    condition (CV_TOO_MUCH_WORK, CV_ERR_FAILURE, CV_ILL_INPUT, CV_TOO_MUCH_ACC).
// CVODE stays the reference path; tests/test_dopri5.cpp checks this one against it.
#pragma once
#include <vector>

#include "engine/closed_loop.h"
#include "engine/integrator.h"

namespace roasweep::detail {

class Dopri5 {
 public:
  // Integrates from x0 at t = 0 (the checks at the initial state are the caller's);
  // writes outcome, t_end, x_end, steps, rhs_evals, restarts, event and message of `r`
  // (the rest is the caller's). Allocates nothing once it has run a loop with as many
  // events, and `r` has held a result of the loop.
  void run(const ClosedLoop& loop, const double* x0, const IntegratorOptions& opt,
           const SampleObserver* observer, RunResult& r);
  // Sizes the event buffers for `loop`.
  void reserve(const ClosedLoop& loop);

 private:
  template <int N>
  class Stepper;  // the arithmetic of one run (engine/dopri5_stepper.h)
  template <int N>
  void run_n(const ClosedLoop& loop, const double* x0, const IntegratorOptions& opt,
             const SampleObserver* observer, RunResult& r);

  static constexpr int kMax = Integrator::kMaxDim;
  // y, y1 (candidate), yt (stage argument, interpolant), k1..k7, atol, 5 dense-output rows.
  alignas(64) double buf_[16 * kMax];
  std::vector<double> g0_, g1_, gt_;  // event functions at t, t + h, a trial point
  std::vector<signed char> sgn_;      // side of each surface at t (−1, +1; 0 unknown)
  std::vector<double> theta_;         // located root per event (θ in (0, 1]), or > 1
};

}  // namespace roasweep::detail
