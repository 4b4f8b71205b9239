#include "engine/dopri5.h"

#include "engine/dopri5_stepper.h"
#include "engine/run_recorder.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>

namespace roasweep::detail {

void Dopri5::reserve(const ClosedLoop& loop) {
  const std::size_t ne = loop.events().size();
  g0_.resize(ne);
  g1_.resize(ne);
  gt_.resize(ne);
  sgn_.resize(ne);
  theta_.resize(ne);
}

void Dopri5::run(const ClosedLoop& loop, const double* x0, const IntegratorOptions& opt,
                 const SampleObserver* observer, RunResult& r) {
  switch (loop.dim()) {
    case 2: return run_n<2>(loop, x0, opt, observer, r);
    case 3: return run_n<3>(loop, x0, opt, observer, r);
    case 4: return run_n<4>(loop, x0, opt, observer, r);
    case 6: return run_n<6>(loop, x0, opt, observer, r);
    default: return run_n<0>(loop, x0, opt, observer, r);
  }
}


namespace {

// Step-size proposal after an accepted step h with log error log_err (PI control,
// Hairer's DOPRI5; log_facold: the previous accepted step's), never above hmax nor, after a
// rejection, above h.
// The step after a rejected step h with error norm err (> 1, or not finite).
double shrunk_step(double h, double err) {
  const double fac11 = std::isfinite(err) ? std::exp(kExpo1 * std::log(err)) : 1.0 / kFacMin;
  return h / std::min(1.0 / kFacMin, fac11 / kSafe);
}

double next_step(double h, double log_err, double log_facold, bool rejected, double hmax) {
  double fac = std::exp(kExpo1 * log_err - kBeta * log_facold);
  fac = std::max(1.0 / kFacMax, std::min(1.0 / kFacMin, fac / kSafe));
  const double h_new = std::min(h / fac, hmax);
  return rejected ? std::min(h_new, h) : h_new;
}

}  // namespace

template <int N>
void Dopri5::run_n(const ClosedLoop& loop, const double* x0, const IntegratorOptions& opt,
                   const SampleObserver* observer, RunResult& r) {
  RunRecorder rec(loop, opt, observer, r);
  Stepper<N> s(*this, loop, opt, rec);
  if (!s.valid_setup(opt)) return;
  reserve(loop);
  const double horizon = opt.horizon_s;
  const double hmax = opt.max_step_s > 0 ? std::min(opt.max_step_s, horizon) : horizon;
  s.start(x0);
  double h = s.initial_step(hmax);
  double t = 0.0;
  long attempts = 0;
  // Logarithm of the previous accepted step's error (Hairer's facold, bounded below by
  // 1e-4): err^expo1 / facold^beta is evaluated as one exp of logarithms, one log per step
  // instead of two pow calls (7.6 % of the equal-work instructions were pow).
  const double kLogFacoldMin = std::log(1e-4);
  double log_facold = kLogFacoldMin;
  bool rejected = false;
  bool at_root = false;  // ended on a located stop surface (t_end, x_end set there)
  for (;;) {
    if (++attempts > opt.max_steps) {
      s.fail("CV_TOO_MUCH_WORK", "step budget of " + std::to_string(opt.max_steps) + " steps used up at t = " +
             std::to_string(t) + " s");
      break;
    }
    const bool last = t + 1.01 * h >= horizon;
    if (last) h = horizon - t;
    if (s.below_round_off(t, h, horizon)) break;
    const double err = s.attempt(h);
    if (!(err <= 1.0)) {  // rejected (or a non-finite error estimate)
      h = shrunk_step(h, err);
      rejected = true;
      continue;
    }
    ++s.steps;
    const double log_err = std::log(std::max(err, 1e-300));
    const double h_new = next_step(h, log_err, log_facold, rejected, hmax);

    const auto cut = s.roots(t, h);  // events: sign changes located on the extension
    if (cut.root.stop) {
      s.end_at_root(t, h, cut);
      at_root = true;
      break;
    }
    const bool kink = cut.root.restart && cut.theta > cut.theta_tol;
    const double h_step = kink ? cut.theta * h : h;  // a kink: the step retaken to end on it
    if (kink) {
      // Retake the step to end on the kink: no step straddles the corner of f.
      if (!(s.attempt(h_step) <= 1.0)) {  // not expected (a shorter, smooth step): shrink and retry
        h = 0.5 * h_step;
        rejected = true;
        continue;
      }
      ++s.steps;
      ++r.restarts;
    }
    if (rec.sample_due(t + h_step)) {
      s.make_dense(h_step);
      s.samples(t, h_step, t + h_step);
    }
    t = kink ? t + h_step : last ? horizon : t + h;
    if (kink) s.advance_to_kink(cut);
    else s.advance();
    if (rec.step_ends(s.y, s.n)) break;
    if (last && !kink) {
      rec.horizon(s.y);
      break;
    }
    log_facold = std::max(log_err, kLogFacoldMin);
    rejected = false;
    h = h_new;
  }
  if (!at_root) rec.end(t, s.y, s.n);
  r.steps = s.steps;
  r.rhs_evals = s.nfe;
  r.jac_evals = 0;
}

}  // namespace roasweep::detail
