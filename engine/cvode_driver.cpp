#include "engine/cvode_driver.h"

#include <cstdlib>

#include "engine/work.h"

namespace roasweep {

using detail::RunRecorder;
using namespace cvode_detail;

std::string cvode_detail::flag_name(int flag) {
  // CVodeGetReturnFlagName returns a malloc'd string that the caller must free.
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name ? name : "?";
  std::free(name);
  return s;
}

namespace {

// CVODE's counters (reset by CVodeReInit) added to the result.
void bank_counters(void* mem, bool has_ls, RunResult& r) {
  long v = 0;
  CVodeGetNumSteps(mem, &v);
  r.steps += v;
  v = 0;
  CVodeGetNumRhsEvals(mem, &v);
  r.rhs_evals += v;
  v = 0;
  if (has_ls) CVodeGetNumJacEvals(mem, &v);  // no linear solver on the fixed-point path
  r.jac_evals += v;
}

}  // namespace

void Integrator::Impl::cvode_run(const ClosedLoop& l, const IntegratorOptions& opt,
                                 const SampleObserver* observer, RunResult& r) {
  const int n = l.dim();
  RunRecorder rec(l, opt, observer, r);
  void* cv = mem.get();
  N_Vector yv_n = y.get();
  double* yv = N_VGetArrayPointer(yv_n);
  auto dense_at = [&](double ts) -> const double* {
    return CVodeGetDky(cv, ts, 0, dky.get()) == CV_SUCCESS ? N_VGetArrayPointer(dky.get()) : nullptr;
  };
  double t = 0.0;
  long calls = 0;
  for (;;) {
    if (++calls > opt.max_steps) {
      // In CV_ONE_STEP mode CVODE's own mxstep applies per call; the per-run budget is
      // enforced here, reported under CVODE's flag name for the same condition.
      rec.fail("CV_TOO_MUCH_WORK", "step budget of " + std::to_string(opt.max_steps) +
                                       " internal steps used up at t = " + std::to_string(t) + " s");
      break;
    }
    if ((calls & 255) == 0) work::check_cancel();  // a long run stops within 256 steps
    const int flag = CVode(cv, opt.horizon_s, yv_n, &t, CV_ONE_STEP);
    if (pending) std::rethrow_exception(pending);
    if (flag < 0) {
      rec.fail(flag_name(flag).c_str(), last_error);
      break;
    }
    if (rec.diverged(yv, n)) break;
    rec.samples(t, dense_at);
    if (flag == CV_ROOT_RETURN && root_return(l, opt, rec, t, r)) break;
    if (rec.converged_early(yv)) break;
    if (flag == CV_TSTOP_RETURN || t >= opt.horizon_s) {
      rec.horizon(yv);
      break;
    }
  }
  rec.end(t, yv, n);
  bank_counters(cv, LS != nullptr, r);
}

bool Integrator::Impl::root_return(const ClosedLoop& l, const IntegratorOptions& opt, RunRecorder& rec,
                                   double t, RunResult& r) {
  void* cv = mem.get();
  double* yv = N_VGetArrayPointer(y.get());
  check_flag(CVodeGetRootInfo(cv, root_info.data()), "CVodeGetRootInfo");
  RunRecorder::Root root;
  for (std::size_t i = 0; i < rec.events(); ++i) {
    if (root_info[i] == 0) continue;
    const EventSpec& ev = rec.event(i);
    if (ev.direction != 0 && ev.direction != root_info[i]) continue;
    if (rec.fire(i, root, yv)) break;  // the first stop ends the run
  }
  if (rec.stop(root)) return true;
  bool reset = root.reset;
  if (!reset && !root.restart) {
    // Only marks fired: the run continues without a restart, unless a root function
    // is exactly 0 at the root, which CVODE's next root check (cvRcheck2) would reject
    // as "root found at and very near t" when the state hardly moves over its small
    // look-ahead step; a restart re-initialises root finding there.
    l.event_functions(yv, g_scratch.data());
    for (std::size_t i = 0; i < rec.events() && !reset; ++i) reset = g_scratch[i] == 0.0;
  }
  if (reset || (root.restart && opt.use_restart_events)) {
    // The kink is located to CVODE's root tolerance; restart the multistep history so
    // no step straddles the corner of f. CVodeReInit resets CVODE's counters: bank them.
    bank_counters(cv, LS != nullptr, r);
    check_flag(CVodeReInit(cv, t, y.get()), "CVodeReInit");
    ++r.restarts;
  }
  return false;
}

}  // namespace roasweep
