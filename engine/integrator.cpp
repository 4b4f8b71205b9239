#include "engine/integrator.h"
#include "engine/work.h"

#include "engine/cvode_driver.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace roasweep {

using detail::RunRecorder;
using namespace sundials_small;
using namespace cvode_detail;

const char* method_name(Method m) {
  switch (m) {
    case Method::automatic: return "auto";
    case Method::bdf: return "bdf";
    case Method::adams: return "adams";
    case Method::dopri5: return "dopri5";
  }
  return "?";
}


Integrator::Integrator() : impl_(std::make_unique<Impl>()) {}
Integrator::~Integrator() = default;

static bool has_reset_events(const ClosedLoop& loop) {
  for (const EventSpec& e : loop.events())
    if (e.action == EventSpec::Action::reset) return true;
  return false;
}

Method Integrator::choose_method(const ClosedLoop& loop, const IntegratorOptions& opt) {
  if (opt.method != Method::automatic) return opt.method;
  if (loop.stiffness_hint() > opt.stiff_threshold_per_s) return Method::bdf;
  // Impacts (reset events) restart CVODE's history at the new state; the explicit path
  // does not implement them.
  if (has_reset_events(loop)) return Method::adams;
  return opt.nonstiff_method == Method::adams ? Method::adams : Method::dopri5;
}

double Integrator::cost_hint(const ClosedLoop& loop, const IntegratorOptions& opt) {
  return choose_method(loop, opt) == Method::dopri5 ? 1.0 : 6.0;
}

void Integrator::warm_up(const ClosedLoop& loop, const IntegratorOptions& opt) {
  if (loop.dim() < 1 || loop.dim() > kMaxDim) return;  // run() reports it
  double x0[kMaxDim];
  loop.initial_state(0.0, x0);
  Impl& s = *impl_;
  const Method m = choose_method(loop, opt);
  s.g_scratch.resize(loop.events().size());  // the checks at the initial state
  if (m == Method::dopri5) {
    s.dp5.reserve(loop);
    return;
  }
  try {
    creations_ += s.prepare(loop, x0, m, opt);
    // CVODE allocates the rest of its memory in the first CVode call after CVodeInit
    // (linear-solver and root-finding set-up): take one step from the equilibrium.
    double t = 0.0;
    CVode(s.mem.get(), opt.horizon_s, s.y.get(), &t, CV_ONE_STEP);
    s.pending = nullptr;
  } catch (const CvodeError&) {
    s.free_solver();  // the next run retries and reports the failure
  }
}

void Integrator::run_displacement(const ClosedLoop& loop, double displacement,
                                  const IntegratorOptions& opt, RunResult& out,
                                  const SampleObserver* observer) {
  double x0[kMaxDim];
  if (loop.dim() < 1 || loop.dim() > kMaxDim)
    throw std::logic_error("state dimension " + std::to_string(loop.dim()) + " outside [1, " +
                           std::to_string(kMaxDim) + "]");
  loop.initial_state(displacement, x0);
  run(loop, x0, opt, out, observer);
}

RunResult Integrator::run_displacement(const ClosedLoop& loop, double displacement,
                                       const IntegratorOptions& opt,
                                       const SampleObserver* observer) {
  RunResult r;
  run_displacement(loop, displacement, opt, r, observer);
  return r;
}

RunResult Integrator::run(const ClosedLoop& loop, const double* x0, const IntegratorOptions& opt,
                          const SampleObserver* observer) {
  RunResult r;
  run(loop, x0, opt, r, observer);
  return r;
}

void Integrator::run(const ClosedLoop& loop, const double* x0, const IntegratorOptions& opt,
                     RunResult& r, const SampleObserver* observer) {
  work::simulation_started();  // counts the run; throws Interrupted on a cancel request
  Impl& s = *impl_;
  const int n = loop.dim();
  if (n < 1 || n > kMaxDim)
    throw std::logic_error("state dimension " + std::to_string(n) + " outside [1, " +
                           std::to_string(kMaxDim) + "]");
  r.outcome = Outcome::undecided;
  r.t_end = 0.0;
  r.x_end.assign(x0, x0 + n);
  r.steps = r.rhs_evals = r.jac_evals = r.restarts = 0;
  r.event.clear();
  r.threshold = false;
  r.message.clear();
  r.left_valid_range = false;
  r.valid_range_event.clear();
  r.method = choose_method(loop, opt);
  if (observer) observer->on_sample(0.0, x0);

  RunRecorder rec(loop, opt, nullptr, r);
  if (rec.ends_at_start(x0, s.g_scratch)) {
    // Ended at t = 0: beyond a stop surface, or converged already (with early stop).
  } else if (r.method == Method::dopri5 && has_reset_events(loop)) {
    r.outcome = Outcome::solver_failure;
    r.message = "dopri5 does not integrate through reset events (impacts, e.g. servo end stops): "
                "use method adams or bdf (method auto does)";
  } else if (r.method == Method::dopri5) {
    s.dp5.run(loop, x0, opt, observer, r);
  } else {
    try {
      creations_ += s.prepare(loop, x0, r.method, opt);
      s.cvode_run(loop, opt, observer, r);
    } catch (const CvodeError& e) {
      // One failed simulation, not a failed sweep point; fresh CVODE memory next time.
      s.free_solver();
      r.outcome = Outcome::solver_failure;
      r.message = e.what();
      if (!s.last_error.empty()) r.message += ": " + s.last_error;
    }
  }
  if (observer) observer->on_sample(r.t_end, r.x_end.data());
}

}  // namespace roasweep
