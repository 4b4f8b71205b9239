// What one run records, whichever stepper integrates it (CVODE in engine/integrator.cpp,
// DOPRI5 in engine/dopri5.cpp): the events that fire at a located root (a stop with its
// Outcome, a mark of the valid range, a restart at a kink of f, a reset at an impact), the
// stop criteria after a step (a non-finite state, early stop on convergence, the horizon),
// a solver failure under its CVODE flag name, the SampleObserver's samples and the end of
// the run. The steppers decide when to ask (their own step and root logic); the meaning of
// every event and criterion is here, once.
//
// Allocation: nothing beyond the RunResult's own string and vector assignments (their
// storage is reused across runs, engine/integrator.h "Allocation contract").
#pragma once
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/integrator.h"

namespace roasweep::detail {

class RunRecorder {
 public:
  RunRecorder(const ClosedLoop& loop, const IntegratorOptions& opt, const SampleObserver* observer,
              RunResult& r)
      : loop_(loop), opt_(opt), events_(loop.events()), observer_(observer), r_(r),
        next_sample_(observer ? observer->dt : 0.0) {}

  // What the events that fired at one root ask for.
  struct Root {
    const EventSpec* stop = nullptr;  // the first stop event that fired (ends the run)
    bool restart = false;             // a kink of f (EventSpec::Action::restart)
    bool reset = false;               // an impact (EventSpec::Action::reset), applied to y
  };

  // The checks at the initial state x0, before any integration (g: scratch for the event
  // functions): a start outside the valid range is marked; a start beyond a stop surface
  // (EventSpec::inside) ends the run at once with that stop's Outcome, and with early stop
  // a start that already converged ends it as converged. True when the run ended.
  bool ends_at_start(const double* x0, std::vector<double>& g) {
    const EventSpec* start_event = nullptr;
    if (!events_.empty()) {
      g.resize(events_.size());
      loop_.event_functions(x0, g.data());
      for (std::size_t i = 0; i < events_.size() && !start_event; ++i)
        if (events_[i].action == EventSpec::Action::stop && events_[i].inside != 0 && g[i] * events_[i].inside <= 0)
          start_event = &events_[i];
      for (std::size_t i = 0; i < events_.size() && !r_.left_valid_range; ++i)
        if (events_[i].action == EventSpec::Action::mark && events_[i].inside != 0 && g[i] * events_[i].inside <= 0) {
          r_.left_valid_range = true;
          r_.valid_range_event = events_[i].name;  // assign + append: no temporary, no allocation
          r_.valid_range_event += " (at the initial state)";
        }
    }
    if (start_event) {
      r_.outcome = start_event->outcome;
      r_.event = start_event->name;
      r_.threshold = start_event->threshold;
      r_.event += " (at the initial state)";
      return true;
    }
    return converged_early(x0);
  }

  // Event i fired at the root with state y: a mark is recorded at once (the first names the
  // valid-range event), a reset applied to y, a stop or restart noted in `root`. True for a
  // stop event.
  bool fire(std::size_t i, Root& root, double* y) {
    const EventSpec& ev = events_[i];
    switch (ev.action) {
      case EventSpec::Action::stop:
        if (!root.stop) root.stop = &ev;
        return true;
      case EventSpec::Action::mark:
        if (!r_.left_valid_range) {
          r_.left_valid_range = true;
          r_.valid_range_event = ev.name;
        }
        return false;
      case EventSpec::Action::reset:
        loop_.reset_state(static_cast<int>(i), y);
        root.reset = true;
        return false;
      default:
        root.restart = true;
        return false;
    }
  }

  // Ends the run at the root's stop event (its Outcome, name and threshold flag); true when
  // one fired.
  bool stop(const Root& root) {
    if (!root.stop) return false;
    r_.outcome = root.stop->outcome;
    r_.event = root.stop->name;
    r_.threshold = root.stop->threshold;
    return true;
  }

  // A non-finite state ends the run as diverged; true when it did.
  bool diverged(const double* y, int n) {
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(y[i])) {
        r_.outcome = Outcome::diverged;
        r_.event = "non-finite state";
        return true;
      }
    return false;
  }

  // Early stop: the run ends as converged as soon as the loop's convergence test holds.
  bool converged_early(const double* y) {
    if (!(opt_.early_stop && loop_.converged(y))) return false;
    r_.outcome = Outcome::converged;
    return true;
  }

  // After an accepted step: diverged, or converged with early stop; true when the run ended.
  bool step_ends(const double* y, int n) { return diverged(y, n) || converged_early(y); }

  // The horizon reached at state y: converged or undecided.
  void horizon(const double* y) {
    r_.outcome = loop_.converged(y) ? Outcome::converged : Outcome::undecided;
  }

  // A solver failure, "FLAG: detail" (CVODE's flag names for both steppers).
  void fail(const char* flag, const std::string& detail) {
    r_.outcome = Outcome::solver_failure;
    r_.message = flag;
    r_.message += ": ";
    r_.message += detail;
  }

  // Whether a sample is due at or before t.
  bool sample_due(double t) const { return observer_ && next_sample_ <= t; }
  // The samples due up to t: state_at(ts) returns the state at ts (nullptr: none there).
  template <class StateAt>
  void samples(double t, StateAt&& state_at) {
    if (!observer_) return;
    for (; next_sample_ <= t; next_sample_ += observer_->dt)
      if (const double* x = state_at(next_sample_)) observer_->on_sample(next_sample_, x);
  }

  // The run's end time and state.
  void end(double t, const double* y, int n) {
    r_.t_end = t;
    r_.x_end.assign(y, y + n);
  }

  const EventSpec& event(std::size_t i) const { return events_[i]; }
  std::size_t events() const { return events_.size(); }
  RunResult& result() { return r_; }

 private:
  const ClosedLoop& loop_;
  const IntegratorOptions& opt_;
  const std::span<const EventSpec> events_;
  const SampleObserver* observer_;
  RunResult& r_;
  double next_sample_;
};

}  // namespace roasweep::detail
