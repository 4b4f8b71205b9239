// Inside DOPRI5 (engine/dopri5.h): the Dormand–Prince tableau with its continuous
// extension and step-size constants, and the arithmetic of one run (Dopri5::Stepper: the
// step, the dense output, the error norm, the initial step, the location of event roots).
// Included by dopri5.cpp alone, which drives a run with it (the loop, its events through
// the run recorder, the step-size control).
#pragma once
#include <algorithm>
#include <cfloat>
#include <cmath>

#include "engine/dopri5.h"
#include "engine/run_recorder.h"

namespace roasweep::detail {

namespace {

// Dormand & Prince (1980), the coefficients of Hairer's DOPRI5.
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                 a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                 a76 = 11.0 / 84;
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;
// Continuous extension of order 4 (Hairer's dense output of DOPRI5).
constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                 d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                 d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
// Step-size control (Hairer's defaults): safety, bounds of the step ratio, PI exponent.
constexpr double kSafe = 0.9, kFacMin = 0.2, kFacMax = 10.0, kBeta = 0.04;
constexpr double kExpo1 = 0.2 - kBeta * 0.75;
constexpr double kUround = DBL_EPSILON;

signed char sign_of(double g) { return g > 0 ? 1 : (g < 0 ? -1 : 0); }

// Whether the move of g from side `s0` to the value g1 is a crossing that `ev` watches;
// *rising tells the direction.
bool crossing(signed char s0, double g1, const EventSpec& ev, bool* rising) {
  if (s0 == 0) return false;
  const bool up = s0 < 0 && g1 >= 0, down = s0 > 0 && g1 <= 0;
  if (!up && !down) return false;
  if (ev.direction > 0 && !up) return false;
  if (ev.direction < 0 && !down) return false;
  *rising = up;
  return true;
}

}  // namespace

// The arithmetic of one run on n components (N > 0: n is a compile-time constant): the
// Dormand–Prince step, its continuous extension, the error norm, the initial step and the
// location of event roots on the extension. The state lives in the Dopri5's buffers.
template <int N>
class Dopri5::Stepper {
 public:
  Stepper(Dopri5& d, const ClosedLoop& loop, const IntegratorOptions& opt, RunRecorder& rec)
      : d_(d), loop_(loop), rec_(rec), n(N > 0 ? N : loop.dim()), rtol(opt.rtol),
        restarts_on_(opt.use_restart_events) {}

  Dopri5& d_;
  const ClosedLoop& loop_;
  RunRecorder& rec_;
  const int n;
  const double rtol;
  const bool restarts_on_;
  double* const y = d_.buf_;
  double* const y1 = d_.buf_ + kMax;  // the step's candidate
  double* const yt = d_.buf_ + 2 * kMax;  // stage argument, interpolated state
  double* const k1 = d_.buf_ + 3 * kMax;
  double* const k2 = d_.buf_ + 4 * kMax;
  double* const k3 = d_.buf_ + 5 * kMax;
  double* const k4 = d_.buf_ + 6 * kMax;
  double* const k5 = d_.buf_ + 7 * kMax;
  double* const k6 = d_.buf_ + 8 * kMax;
  double* const k7 = d_.buf_ + 9 * kMax;
  double* const atol = d_.buf_ + 10 * kMax;
  double* const rc = d_.buf_ + 11 * kMax;  // 5 rows of the continuous extension
  long nfe = 0;
  long steps = 0;
  bool dense = false;  // rc holds the extension of the step just attempted

  // Set-up checks (the CVODE path's CVodeSVtolerances / CVodeSetMaxStep refusals); false
  // with the failure recorded.
  bool valid_setup(const IntegratorOptions& opt) {
    loop_.abs_tol_scale(atol);
    bool atol_ok = opt.atol >= 0, some_atol = false;
    for (int i = 0; i < n; ++i) {
      atol[i] *= opt.atol;
      atol_ok = atol_ok && atol[i] >= 0;
      some_atol = some_atol || atol[i] > 0;
    }
    if (!(rtol >= 0) || !atol_ok || (rtol == 0 && !some_atol)) {
      fail("CV_ILL_INPUT", "illegal tolerances (rtol = " + std::to_string(rtol) + ", atol = " +
           std::to_string(opt.atol) + "): rtol and every atol must be >= 0, not all 0");
      return false;
    }
    if (rtol > 0 && rtol < 10 * kUround) {
      fail("CV_TOO_MUCH_ACC", "too much accuracy requested: rtol = " + std::to_string(rtol) +
           " is below 10 unit round-offs");
      return false;
    }
    if (!(opt.max_step_s >= 0) || !(opt.horizon_s > 0)) {
      fail("CV_ILL_INPUT", "illegal step bound or horizon (max_step_s = " + std::to_string(opt.max_step_s) +
           ", horizon_s = " + std::to_string(opt.horizon_s) + ")");
      return false;
    }
    return true;
  }

  // Failures are reported under the CVODE flag name of the same condition (one vocabulary
  // for solver_message whichever path ran), then "DOPRI5:" and the detail.
  void fail(const char* flag, const std::string& what) { rec_.fail(flag, "DOPRI5: " + what); }

  void f(const double* x, double* dx) {
    loop_.rhs(x, dx);
    ++nfe;
  }
  // Weighted RMS norm with the weights of the error test at ref.
  double wnorm(const double* v, const double* ref) const {
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const double q = v[i] / (atol[i] + rtol * std::abs(ref[i]));
      s += q * q;
    }
    return std::sqrt(s / n);
  }

  // y = x0, k1 = f(y), the event functions and their sides at t = 0.
  void start(const double* x0) {
    for (int i = 0; i < n; ++i) y[i] = x0[i];
    f(y, k1);
    if (rec_.events()) {
      loop_.event_functions(y, d_.g0_.data());
      for (std::size_t i = 0; i < rec_.events(); ++i) d_.sgn_[i] = sign_of(d_.g0_[i]);
    }
  }

  // Initial step (Hairer's HINIT): h0 from the sizes of y and f, one explicit Euler step
  // to estimate the second derivative, h = min(100 h0, (0.01 / max(|f|, |f'|))^(1/5)).
  double initial_step(double hmax) {
    const double dn0 = wnorm(y, y), dn1 = wnorm(k1, y);
    double h0 = (dn0 <= 1e-10 || dn1 <= 1e-10) ? 1e-6 : 0.01 * (dn0 / dn1);
    h0 = std::min(h0, hmax);
    for (int i = 0; i < n; ++i) y1[i] = y[i] + h0 * k1[i];
    f(y1, k2);
    for (int i = 0; i < n; ++i) yt[i] = k2[i] - k1[i];
    const double dn2 = wnorm(yt, y) / h0;
    const double der = std::max(std::abs(dn2), dn1);
    const double h1 = der <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / der, 0.2);
    return std::min({100 * h0, h1, hmax});
  }

  // One Dormand–Prince step of size h from (y, k1): y1, k2..k7; returns the error norm.
  double attempt(double h) {
    dense = false;
    for (int i = 0; i < n; ++i) yt[i] = y[i] + h * a21 * k1[i];
    f(yt, k2);
    for (int i = 0; i < n; ++i) yt[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
    f(yt, k3);
    for (int i = 0; i < n; ++i) yt[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    f(yt, k4);
    for (int i = 0; i < n; ++i)
      yt[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    f(yt, k5);
    for (int i = 0; i < n; ++i)
      yt[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    f(yt, k6);
    for (int i = 0; i < n; ++i)
      y1[i] = y[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
    f(y1, k7);
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const double e = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
      const double q = e / (atol[i] + rtol * std::max(std::abs(y[i]), std::abs(y1[i])));
      s += q * q;
    }
    return std::sqrt(s / n);
  }

  // Continuous extension of the last attempted step (from y with size h), once per step.
  void make_dense(double h) {
    if (dense) return;
    dense = true;
    double* r1 = rc;
    double* r2 = rc + kMax;
    double* r3 = rc + 2 * kMax;
    double* r4 = rc + 3 * kMax;
    double* r5 = rc + 4 * kMax;
    for (int i = 0; i < n; ++i) {
      const double ydiff = y1[i] - y[i];
      const double bspl = h * k1[i] - ydiff;
      r1[i] = y[i];
      r2[i] = ydiff;
      r3[i] = bspl;
      r4[i] = ydiff - h * k7[i] - bspl;
      r5[i] = h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
    }
  }
  void interp(double th, double* out) const {
    const double th1 = 1.0 - th;
    for (int i = 0; i < n; ++i)
      out[i] = rc[i] + th * (rc[kMax + i] +
                             th1 * (rc[2 * kMax + i] + th * (rc[3 * kMax + i] + th1 * rc[4 * kMax + i])));
  }
  // Samples in (t, t_end] of the step (from t, size h) whose extension is in rc.
  void samples(double t, double h, double t_end) {
    rec_.samples(t_end, [&](double ts) {
      interp((ts - t) / h, yt);
      return yt;
    });
  }

  // Root of event i on the step's continuous extension, θ in (0, 1] (Illinois variant of
  // regula falsi; returns the end of the final bracket on the far side of the surface, as
  // CVODE does).
  double locate(std::size_t i, double ga, double gb, double theta_tol) {
    double a = 0.0, b = 1.0;
    if (gb == 0.0) return 1.0;
    // No sign change over the step from its start (the surface was on the step's start,
    // e.g. right after a restart there): the root is at the start.
    if (ga == 0.0 || (ga > 0) == (gb > 0)) return theta_tol;
    int side = 0;
    for (int it = 0; it < 100 && b - a > theta_tol; ++it) {
      double c = b - gb * (b - a) / (gb - ga);
      const double guard = 0.1 * theta_tol;
      if (!(c > a + guard && c < b - guard)) c = 0.5 * (a + b);
      interp(c, yt);
      loop_.event_functions(yt, d_.gt_.data());
      const double gc = d_.gt_[i];
      if (gc == 0.0) return c;
      if ((gc > 0) == (gb > 0)) {
        b = c;
        gb = gc;
        if (side == -1) ga *= 0.5;
        side = -1;
      } else {
        a = c;
        ga = gc;
        if (side == +1) gb *= 0.5;
        side = +1;
      }
    }
    return b;
  }

  // The earliest roots in the step just attempted (from t, size h; the event functions at
  // its end in g1_): stop and mark surfaces always, restart surfaces (kinks) when restarts
  // are on (reset events are refused by Integrator::run). Marks up to the cut are recorded.
  struct Cut {
    RunRecorder::Root root;
    double theta = 2.0;      // the first stop or restart root, θ of the step (> 1: none)
    double theta_tol = 0.0;  // CVODE's root tolerance, in θ
  };
  Cut roots(double t, double h) {
    Cut cut;
    const std::size_t ne = rec_.events();
    if (!ne) return cut;
    loop_.event_functions(y1, d_.g1_.data());
    bool any = false;
    for (std::size_t i = 0; i < ne; ++i) {
      const EventSpec& ev = rec_.event(i);
      const bool watched = ev.action == EventSpec::Action::stop || ev.action == EventSpec::Action::mark || restarts_on_;
      bool rising = false;
      d_.theta_[i] = 2.0;
      if (watched && crossing(d_.sgn_[i], d_.g1_[i], ev, &rising)) {
        make_dense(h);
        d_.theta_[i] = -1.0;  // located below
        any = true;
      }
    }
    if (!any) return cut;
    cut.theta_tol = 100 * kUround * (std::abs(t) + std::abs(h)) / h;
    // The step is cut at the first stop or restart root; a mark (the run left the model's
    // valid range) is only recorded, at any root up to that cut.
    for (std::size_t i = 0; i < ne; ++i)
      if (d_.theta_[i] < 0) {
        d_.theta_[i] = locate(i, d_.g0_[i], d_.g1_[i], cut.theta_tol);
        if (rec_.event(i).action != EventSpec::Action::mark) cut.theta = std::min(cut.theta, d_.theta_[i]);
      }
    for (std::size_t i = 0; i < ne; ++i)
      if (d_.theta_[i] <= std::min(cut.theta, 1.0) + cut.theta_tol) rec_.fire(i, cut.root, y1);
    return cut;
  }

  // The run ends at the cut's stop surface, with the interpolated state there.
  void end_at_root(double t, double h, const Cut& cut) {
    const double t_root = t + cut.theta * h;
    samples(t, h, t_root);
    interp(cut.theta, yt);
    rec_.stop(cut.root);
    rec_.end(t_root, yt, n);
  }

  // Whether step h at t is too small to resolve (the error test failed repeatedly); the
  // failure is recorded.
  bool below_round_off(double t, double h, double horizon) {
    if (h > 10 * kUround * std::max(std::abs(t), 1e-3 * horizon)) return false;
    fail("CV_ERR_FAILURE", "step size " + std::to_string(h) + " s below round-off at t = " + std::to_string(t) +
         " s (error test failed repeatedly)");
    return true;
  }

  // Moves to the end of the step (t + h, state y1) and updates the sides of the surfaces:
  // crossed at a kink (θ ≤ cut) to the far side, the others from g at the new state.
  void advance_to_kink(const Cut& cut) {
    for (int i = 0; i < n; ++i) {
      y[i] = y1[i];
      k1[i] = k7[i];
    }
    loop_.event_functions(y, d_.g0_.data());
    for (std::size_t i = 0; i < rec_.events(); ++i) {
      if (d_.theta_[i] <= cut.theta + cut.theta_tol) {
        d_.sgn_[i] = sign_of(d_.g1_[i]) != 0 ? sign_of(d_.g1_[i]) : static_cast<signed char>(-d_.sgn_[i]);
      } else if (const signed char s = sign_of(d_.g0_[i]); s != 0) {
        d_.sgn_[i] = s;
      }
    }
  }
  // Accepts the full step: y = y1, the event functions at its end become those at the start.
  void advance() {
    for (int i = 0; i < n; ++i) {
      y[i] = y1[i];
      k1[i] = k7[i];
    }
    for (std::size_t i = 0; i < rec_.events(); ++i) {
      d_.g0_[i] = d_.g1_[i];
      if (const signed char s = sign_of(d_.g1_[i]); s != 0) d_.sgn_[i] = s;
    }
  }
};

}  // namespace roasweep::detail
