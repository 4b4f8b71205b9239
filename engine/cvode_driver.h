// Inside the Integrator (engine/integrator.h): the CVODE session it owns (Integrator::Impl):
// the SUNDIALS objects, created once per dimension, method and fast path and re-initialised
// per run, the right-hand side and root trampolines, the integration loop on CVODE and what
// it does at a root; the explicit path (DOPRI5) beside it. Included by integrator.cpp (the
// public entry points: method choice, warm-up, the checks at the initial state, dispatch)
// and cvode_driver.cpp (the loop and the roots) alone.
#pragma once
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/dopri5.h"
#include "engine/integrator.h"
#include "engine/run_recorder.h"
#include "engine/sundials_small.h"

namespace roasweep {

namespace cvode_detail {

// CVODE's name of a return flag ("CV_TOO_MUCH_WORK").
std::string flag_name(int flag);

// A failing CVODE call: caught in Integrator::run and reported as the run's
// solver_failure (never escapes the Integrator).
class CvodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline void check_flag(int flag, const char* fn) {
  if (flag < 0) {
    throw CvodeError(std::string("CVODE: ") + fn + " failed with flag " +
                     std::to_string(flag) + " (" + flag_name(flag) + ")");
  }
}

template <class T>
inline T* check_ptr(T* p, const char* fn) {
  if (!p) throw CvodeError(std::string("CVODE: ") + fn + " failed (returned null)");
  return p;
}

}  // namespace cvode_detail

struct Integrator::Impl {
  // Declared in destruction order reversed: cvode_mem goes first, the context last.
  sundials_small::ContextPtr ctx;
  // Current CVODE instance (recreated only when dimension, method or fast paths change).
  sundials_small::NVectorPtr y;
  sundials_small::NVectorPtr atol;
  sundials_small::NVectorPtr dky;  // dense output for a SampleObserver
  sundials_small::MatrixPtr A;
  sundials_small::LinSolPtr LS;
  sundials_small::NonlinSolPtr NLS;  // fixed-point iteration (Adams fast path) or null
  sundials_small::CvodePtr mem;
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
    y.reset(cvode_detail::check_ptr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
    atol.reset(cvode_detail::check_ptr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
    dky.reset(cvode_detail::check_ptr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
    // Before CVodeInit: CVODE clones y for all its work vectors, which inherit the ops.
    cvode_detail::check_flag(N_VEnableFusedOps_Serial(y.get(), opt.fused_vector_ops ? SUNTRUE : SUNFALSE),
               "N_VEnableFusedOps_Serial");
    if (opt.small_vector_ops) sundials_small::small_ops::install(y.get(), opt.fused_vector_ops);
    N_VConst(0.0, y.get());
    mem.reset(cvode_detail::check_ptr(CVodeCreate(m == Method::adams ? CV_ADAMS : CV_BDF, ctx.get()),
                        "CVodeCreate"));
    cvode_detail::check_flag(CVodeSetErrHandlerFn(mem.get(), err_cb, this), "CVodeSetErrHandlerFn");
    cvode_detail::check_flag(CVodeInit(mem.get(), rhs_cb, 0.0, y.get()), "CVodeInit");
    if (fp) {
      NLS.reset(cvode_detail::check_ptr(SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get()), "SUNNonlinSol_FixedPoint"));
      cvode_detail::check_flag(CVodeSetNonlinearSolver(mem.get(), NLS.get()), "CVodeSetNonlinearSolver");
    } else {
      A.reset(cvode_detail::check_ptr(SUNDenseMatrix(n, n, ctx.get()), "SUNDenseMatrix"));
      LS.reset(cvode_detail::check_ptr(lu ? sundials_small::small_lu::create(ctx.get()) : SUNLinSol_Dense(y.get(), A.get(), ctx.get()),
                         lu ? "sundials_small::small_lu::create" : "SUNLinSol_Dense"));
      cvode_detail::check_flag(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver");
    }
    cvode_detail::check_flag(CVodeSetUserData(mem.get(), this), "CVodeSetUserData");
    dim = n;
    method = m;
    fixed_point = fp;
    fused = opt.fused_vector_ops;
    small = opt.small_vector_ops;
    small_lu_on = lu;
    has_jac = false;
  }

  // Create or re-initialise CVODE for `loop` starting at x0; returns 1 when it was created.
  // Throws cvode_detail::CvodeError when a CVODE call fails.
  long prepare(const ClosedLoop& l, const double* x0, Method m, const IntegratorOptions& opt) {
    long created = 0;
    const int n = l.dim();
    const bool fp = m == Method::adams && opt.adams_fixed_point;
    const bool jac = !fp && l.has_jacobian();
    const bool lu = opt.small_dense_lu && n <= sundials_small::small_lu::kMaxDim;
    loop = &l;
    pending = nullptr;
    if (!mem || n != dim || m != method || fp != fixed_point || opt.fused_vector_ops != fused ||
        opt.small_vector_ops != small || lu != small_lu_on) {
      create(n, m, opt, fp, lu);
      created = 1;
    }
    std::copy(x0, x0 + n, N_VGetArrayPointer(y.get()));
    cvode_detail::check_flag(CVodeReInit(mem.get(), 0.0, y.get()), "CVodeReInit");
    if (!fp && (jac != has_jac || created)) {
      cvode_detail::check_flag(CVodeSetJacFn(mem.get(), jac ? jac_cb : nullptr), "CVodeSetJacFn");
      has_jac = jac;
    }
    void* cv = mem.get();
    const int default_order = m == Method::adams ? 12 : 5;
    cvode_detail::check_flag(CVodeSetMaxOrd(cv, opt.max_order > 0 ? std::min(opt.max_order, default_order)
                                                    : default_order),
               "CVodeSetMaxOrd");
    l.abs_tol_scale(N_VGetArrayPointer(atol.get()));
    N_VScale(opt.atol, atol.get(), atol.get());
    cvode_detail::check_flag(CVodeSVtolerances(cv, opt.rtol, atol.get()), "CVodeSVtolerances");
    cvode_detail::check_flag(CVodeSetMaxNumSteps(cv, opt.max_steps), "CVodeSetMaxNumSteps");
    cvode_detail::check_flag(CVodeSetMaxStep(cv, opt.max_step_s), "CVodeSetMaxStep");
    cvode_detail::check_flag(CVodeSetStopTime(cv, opt.horizon_s), "CVodeSetStopTime");
    cvode_detail::check_flag(CVodeSetMaxHnilWarns(cv, -1), "CVodeSetMaxHnilWarns");
    const auto events = l.events();
    const int nev = static_cast<int>(events.size());
    cvode_detail::check_flag(CVodeRootInit(cv, nev, nev > 0 ? root_cb : nullptr), "CVodeRootInit");
    if (nev > 0) {
      root_dirs.resize(events.size());
      for (int i = 0; i < nev; ++i) root_dirs[i] = events[i].direction;
      cvode_detail::check_flag(CVodeSetRootDirection(cv, root_dirs.data()), "CVodeSetRootDirection");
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
  bool root_return(const ClosedLoop& l, const IntegratorOptions& opt, detail::RunRecorder& rec, double t,
                   RunResult& r);
};

}  // namespace roasweep
