// SUNDIALS CVODE behind one RAII class (docs/architecture.md, "the integrator"; modelled on
// Cantera's CVodesIntegrator and SUNDIALS' cv_kpr). One Integrator per thread; it owns the
// SUNContext, the state and work vectors, the dense matrix, the linear solver and
// cvode_mem (each in a unique_ptr with its SUNDIALS destructor), and re-initialises them
// with CVodeReInit for every run of the same size and method — ROA bisection runs
// thousands of short simulations.
//
// Allocation contract: run(loop, x0, opt, RunResult& out, observer) allocates nothing once
// the Integrator has run (or warm_up()) the same loop size and method and `out` has held
// a result of that loop before (tests/test_alloc.cpp counts operator new and malloc). The
// by-value overloads are the same run plus the returned RunResult's own storage (x_end,
// and the event name when it is longer than the small-string buffer).
//
// Failures: a CVODE error flag during the run, and any failing CVODE set-up call
// (CVodeCreate, CVodeInit, CVodeReInit, CVodeSVtolerances, ...), end the run as one
// Outcome::solver_failure whose message names the call, the flag and CVODE's own text; the
// Integrator recreates its CVODE memory on the next run. Callbacks are extern "C"-style
// trampolines that never let an exception cross into C: an exception from the model is
// stored and rethrown after CVode returns (a model bug is not a solver failure).
#pragma once
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/options.h"
#include "engine/outcome.h"

namespace roasweep {

enum class Method {
  automatic,  // BDF when the loop is stiff, else IntegratorOptions::nonstiff_method
  bdf,        // CVODE: variable-order BDF (1..5), Newton iteration, dense LU, model Jacobian
  adams,      // CVODE: variable-order Adams–Moulton (1..12), Newton iteration, dense LU
  dopri5,     // explicit Dormand–Prince 5(4), Hairer's control and dense output (engine/dopri5.h)
};
const char* method_name(Method m);

struct IntegratorOptions {
  double rtol = 1e-6;          // relative tolerance
  double atol = 1e-9;          // absolute tolerance (SI units), times the loop's abs_tol_scale
  double horizon_s = 10.0;     // undecided when reached without converging
  long max_steps = 500000;     // internal steps per run before solver_failure
  double max_step_s = 0.0;     // 0: no limit
  Method method = Method::automatic;
  // automatic: BDF when stiffness_hint() (the loop's fastest rate, 1/s) exceeds this ...
  double stiff_threshold_per_s = 400.0;
  // ... else this (dopri5 or adams). dopri5: for a 4-state loop CVODE's per-step overhead
  // is most of the cost, and the explicit pair with plain arrays needs ~4x the rhs
  // evaluations at a fraction of the cost (bench/README.md, "per-step overhead"); adams is
  // the reference path it is checked against (tests/test_dopri5.cpp).
  Method nonstiff_method = Method::dopri5;
  bool early_stop = true;      // end as converged as soon as converged(x) holds
  bool use_restart_events = true;  // honour EventSpec::Action::restart (kinks)
  // Fast paths (each checked against the plain path in tests/test_fast_paths.cpp):
  // Adams with fixed-point (functional) iteration instead of Newton + dense LU: no
  // Jacobian, no factorisation. Off: on seed 000 in vacuum it needs 5.7x the rhs
  // evaluations of Newton (1439 vs 251 per 5 s trajectory) and 2.1x the instructions.
  bool adams_fixed_point = false;
  // SUNDIALS fused vector operations (one call per multi-vector update instead of one
  // N_VLinearSum per vector): for a 4-state loop the per-call overhead dominates.
  bool fused_vector_ops = true;
  // The N_Vector operations CVODE calls most (linear sum, scale, WRMS norm, and the fused
  // linear combination / scale-add-multi) replaced by plain loops without SUNDIALS's
  // special-case dispatch, which for 4-element vectors costs more than the arithmetic.
  bool small_vector_ops = true;
  // Newton's linear solves by a dense LU written for small systems (dimension ≤ 16): the
  // same pivoting and operations as SUNLinSol_Dense, unrolled for the common sizes.
  bool small_dense_lu = true;
  // Largest method order, capped at CVODE's maximum (Adams 12, BDF 5); 0: that maximum.
  // 5: CVODE's Nordsieck predictor costs O(q²) vector operations per step, which for a
  // 4-state loop outweighs the few steps a higher Adams order saves (seed 000, vacuum:
  // 5.7% fewer instructions for the same ROA', 1% more rhs evaluations).
  int max_order = 5;

  // The numeric members with their valid ranges (engine/options.h), and the first
  // violated constraint (nothing when valid).
  static const std::vector<OptionField<IntegratorOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
};

inline const std::vector<OptionField<IntegratorOptions>>& IntegratorOptions::fields() {
  using O = IntegratorOptions;
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const std::vector<OptionField<O>> f = {
      {"rtol", &O::rtol, {1e-14, 1e-1}},
      {"atol", &O::atol, {1e-20, 1.0}},
      {"horizon_s", &O::horizon_s, {1e-6, 1e6}, "s"},
      {"max_steps", &O::max_steps, {1, 1e9}},
      {"max_step_s", &O::max_step_s, {0, inf}, "s"},
      {"stiff_threshold_per_s", &O::stiff_threshold_per_s, {0, inf, true}, "1/s"},
      {"max_order", &O::max_order, {0, 12}},
  };
  return f;
}

inline std::optional<OptionViolation> IntegratorOptions::IsValid() const {
  return check_fields(*this, fields(), "IntegratorOptions");
}

struct RunResult {
  Outcome outcome = Outcome::undecided;
  double t_end = 0.0;
  std::vector<double> x_end;
  long steps = 0;
  long rhs_evals = 0;
  long jac_evals = 0;
  long restarts = 0;          // restarts at kinks and resets
  std::string event;          // name of the stop event, if one ended the run
  bool threshold = false;     // that stop event is a threshold (EventSpec::threshold)
  // A mark event fired (EventSpec::Action::mark): the trajectory left the model's valid
  // range at some time (or started outside it); the name of the first such event.
  bool left_valid_range = false;
  std::string valid_range_event;
  std::string message;        // CVODE flag and message on solver_failure
  Method method = Method::bdf;
};

// Called at uniformly spaced sample times t = 0, dt, 2dt, … ≤ t_end (dense output from
// CVODE's interpolant), and once more at t_end.
struct SampleObserver {
  double dt = 1e-3;
  std::function<void(double t, const double* x)> on_sample;
};

class Integrator {
 public:
  Integrator();
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  // One simulation from the initial state x0 (dim() values), into `out` (every field is
  // overwritten; its vector and string storage is reused: no allocation, see above).
  void run(const ClosedLoop& loop, const double* x0, const IntegratorOptions& opt,
           RunResult& out, const SampleObserver* observer = nullptr);
  // One simulation from loop.initial_state(displacement), into `out`.
  void run_displacement(const ClosedLoop& loop, double displacement,
                        const IntegratorOptions& opt, RunResult& out,
                        const SampleObserver* observer = nullptr);
  // The same, returning a new RunResult (which allocates its x_end).
  RunResult run(const ClosedLoop& loop, const double* x0, const IntegratorOptions& opt,
                const SampleObserver* observer = nullptr);
  RunResult run_displacement(const ClosedLoop& loop, double displacement,
                             const IntegratorOptions& opt,
                             const SampleObserver* observer = nullptr);

  // Creates (or keeps) the solver memory that a run of `loop` with `opt` needs, without
  // integrating, so that the first timed run allocates nothing (first-run costs out of a
  // measurement such as `simulate`'s wall_s). A failing CVODE set-up call is reported by
  // the next run as its solver_failure, not thrown here.
  void warm_up(const ClosedLoop& loop, const IntegratorOptions& opt);

  static Method choose_method(const ClosedLoop& loop, const IntegratorOptions& opt);

  // Relative cost of one simulation of `loop` with `opt`, known without simulating (for a
  // cost-ordered schedule, engine/scheduler.h cost_order): 1 on the DOPRI5 path, 6 on
  // CVODE's (fig5, measured: 0.8 ms per corn-syrup BDF simulation against 0.10–0.13 ms per
  // DOPRI5 simulation in the non-stiff media).
  static double cost_hint(const ClosedLoop& loop, const IntegratorOptions& opt);

  // Largest state dimension a loop may have.
  static constexpr int kMaxDim = 64;

  // Number of times CVODE memory was (re)created, for tests of the reuse contract.
  long creations() const { return creations_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long creations_ = 0;
};

}  // namespace roasweep
