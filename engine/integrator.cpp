#include "engine/integrator.h"
#include "engine/work.h"

#include "engine/dopri5.h"
#include "engine/run_recorder.h"
#include "engine/sundials_small.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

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

const char* method_name(Method m) {
  switch (m) {
    case Method::automatic: return "auto";
    case Method::bdf: return "bdf";
    case Method::adams: return "adams";
    case Method::dopri5: return "dopri5";
  }
  return "?";
}

Method method_from_name(const std::string& name) {
  for (Method m : {Method::automatic, Method::bdf, Method::adams, Method::dopri5})
    if (name == method_name(m)) return m;
  throw std::invalid_argument("unknown integration method '" + name + "'");
}

namespace {

// CVodeGetReturnFlagName returns a malloc'd string that the caller must free.
std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name ? name : "?";
  std::free(name);
  return s;
}

// A failing CVODE call: caught in Integrator::run and reported as the run's
// solver_failure (never escapes the Integrator).
class CvodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void check_flag(int flag, const char* fn) {
  if (flag < 0) {
    throw CvodeError(std::string("CVODE: ") + fn + " failed with flag " +
                     std::to_string(flag) + " (" + flag_name(flag) + ")");
  }
}

template <class T>
T* check_ptr(T* p, const char* fn) {
  if (!p) throw CvodeError(std::string("CVODE: ") + fn + " failed (returned null)");
  return p;
}

}  // namespace

struct Integrator::Impl {
  // Declared in destruction order reversed: cvode_mem goes first, the context last.
  ContextPtr ctx;
  // Current CVODE instance (recreated only when dimension, method or fast paths change).
  NVectorPtr y;
  NVectorPtr atol;
  NVectorPtr dky;  // dense output for a SampleObserver
  MatrixPtr A;
  LinSolPtr LS;
  NonlinSolPtr NLS;  // fixed-point iteration (Adams fast path) or null
  CvodePtr mem;
  int dim = -1;
  Method method = Method::bdf;
  bool fixed_point = false;
  bool fused = false;
  bool small = false;
  bool small_lu_on = false;
  bool has_jac = false;

  // Per-run data seen by the trampolines; sized once per loop, reused across runs.
  const ClosedLoop* loop = nullptr;
  std::exception_ptr pending;
  std::string last_error;
  std::vector<double> g_scratch;
  std::vector<int> root_info;
  std::vector<int> root_dirs;

  detail::Dopri5 dp5;  // the explicit path (Method::dopri5)

  Impl() {
    SUNContext c = nullptr;
    if (SUNContext_Create(nullptr, &c) != 0) throw std::runtime_error("SUNContext_Create failed");
    ctx.reset(c);
  }
  void free_solver() {
    mem.reset();
    NLS.reset();
    LS.reset();
    A.reset();
    dky.reset();
    atol.reset();
    y.reset();
    dim = -1;
  }

  static int rhs_cb(sunrealtype, N_Vector y, N_Vector ydot, void* ud) {
    auto* self = static_cast<Impl*>(ud);
    try {
      self->loop->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static int jac_cb(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* ud, N_Vector,
                    N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(ud);
    try {
      // SUNDenseMatrix stores columns contiguously: column-major, leading dimension = rows.
      self->loop->jacobian(N_VGetArrayPointer(y), SM_DATA_D(J));
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static int root_cb(sunrealtype, N_Vector y, sunrealtype* g, void* ud) {
    auto* self = static_cast<Impl*>(ud);
    try {
      self->loop->event_functions(N_VGetArrayPointer(y), g);
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static void err_cb(int error_code, const char* module, const char* function, char* msg,
                     void* ud) {
    // Only on an error path (a run that is about to fail): allocating here is fine.
    auto* self = static_cast<Impl*>(ud);
    self->last_error = std::string(module ? module : "CVODE") + "::" +
                       (function ? function : "?") + " (" + std::to_string(error_code) +
                       "): " + (msg ? msg : "");
  }

  // Creates the CVODE instance for dimension n and method m (all set-up calls checked).
  void create(int n, Method m, const IntegratorOptions& opt, bool fp, bool lu) {
    free_solver();
    y.reset(check_ptr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
    atol.reset(check_ptr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
    dky.reset(check_ptr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
    // Before CVodeInit: CVODE clones y for all its work vectors, which inherit the ops.
    check_flag(N_VEnableFusedOps_Serial(y.get(), opt.fused_vector_ops ? SUNTRUE : SUNFALSE),
               "N_VEnableFusedOps_Serial");
    if (opt.small_vector_ops) small_ops::install(y.get(), opt.fused_vector_ops);
    N_VConst(0.0, y.get());
    mem.reset(check_ptr(CVodeCreate(m == Method::adams ? CV_ADAMS : CV_BDF, ctx.get()),
                        "CVodeCreate"));
    check_flag(CVodeSetErrHandlerFn(mem.get(), err_cb, this), "CVodeSetErrHandlerFn");
    check_flag(CVodeInit(mem.get(), rhs_cb, 0.0, y.get()), "CVodeInit");
    if (fp) {
      NLS.reset(check_ptr(SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get()), "SUNNonlinSol_FixedPoint"));
      check_flag(CVodeSetNonlinearSolver(mem.get(), NLS.get()), "CVodeSetNonlinearSolver");
    } else {
      A.reset(check_ptr(SUNDenseMatrix(n, n, ctx.get()), "SUNDenseMatrix"));
      LS.reset(check_ptr(lu ? small_lu::create(ctx.get()) : SUNLinSol_Dense(y.get(), A.get(), ctx.get()),
                         lu ? "small_lu::create" : "SUNLinSol_Dense"));
      check_flag(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver");
    }
    check_flag(CVodeSetUserData(mem.get(), this), "CVodeSetUserData");
    dim = n;
    method = m;
    fixed_point = fp;
    fused = opt.fused_vector_ops;
    small = opt.small_vector_ops;
    small_lu_on = lu;
    has_jac = false;
  }

  // Create or re-initialise CVODE for `loop` starting at x0; returns 1 when it was created.
  // Throws CvodeError when a CVODE call fails.
  long prepare(const ClosedLoop& l, const double* x0, Method m, const IntegratorOptions& opt) {
    long created = 0;
    const int n = l.dim();
    const bool fp = m == Method::adams && opt.adams_fixed_point;
    const bool jac = !fp && l.has_jacobian();
    const bool lu = opt.small_dense_lu && n <= small_lu::kMaxDim;
    loop = &l;
    pending = nullptr;
    if (!mem || n != dim || m != method || fp != fixed_point || opt.fused_vector_ops != fused ||
        opt.small_vector_ops != small || lu != small_lu_on) {
      create(n, m, opt, fp, lu);
      created = 1;
    }
    std::copy(x0, x0 + n, N_VGetArrayPointer(y.get()));
    check_flag(CVodeReInit(mem.get(), 0.0, y.get()), "CVodeReInit");
    if (!fp && (jac != has_jac || created)) {
      check_flag(CVodeSetJacFn(mem.get(), jac ? jac_cb : nullptr), "CVodeSetJacFn");
      has_jac = jac;
    }
    void* cv = mem.get();
    const int default_order = m == Method::adams ? 12 : 5;
    check_flag(CVodeSetMaxOrd(cv, opt.max_order > 0 ? std::min(opt.max_order, default_order)
                                                    : default_order),
               "CVodeSetMaxOrd");
    l.abs_tol_scale(N_VGetArrayPointer(atol.get()));
    N_VScale(opt.atol, atol.get(), atol.get());
    check_flag(CVodeSVtolerances(cv, opt.rtol, atol.get()), "CVodeSVtolerances");
    check_flag(CVodeSetMaxNumSteps(cv, opt.max_steps), "CVodeSetMaxNumSteps");
    check_flag(CVodeSetMaxStep(cv, opt.max_step_s), "CVodeSetMaxStep");
    check_flag(CVodeSetStopTime(cv, opt.horizon_s), "CVodeSetStopTime");
    check_flag(CVodeSetMaxHnilWarns(cv, -1), "CVodeSetMaxHnilWarns");
    const auto events = l.events();
    const int nev = static_cast<int>(events.size());
    check_flag(CVodeRootInit(cv, nev, nev > 0 ? root_cb : nullptr), "CVodeRootInit");
    if (nev > 0) {
      root_dirs.resize(events.size());
      for (int i = 0; i < nev; ++i) root_dirs[i] = events[i].direction;
      check_flag(CVodeSetRootDirection(cv, root_dirs.data()), "CVodeSetRootDirection");
    }
    root_info.assign(events.size(), 0);
    g_scratch.resize(events.size());
    last_error.clear();
    return created;
  }

  // The integration loop on CVODE (after the checks at the initial state).
  void cvode_run(const ClosedLoop& l, const IntegratorOptions& opt, const SampleObserver* observer,
                 RunResult& r);
  // The events at a root CVODE returned (CV_ROOT_RETURN) at time t; true when a stop event
  // ended the run.
  bool root_return(const ClosedLoop& l, const IntegratorOptions& opt, RunRecorder& rec, double t,
                   RunResult& r);
};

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
