// The process's simulation counter and cancel request. Every simulation (Integrator::run)
// counts itself and checks the request, so any long computation — a line search, a tuning,
// a basin fraction over 10^6 samples — can be stopped from outside without each algorithm
// knowing: the front end sets the request (Python's Ctrl-C, the CLI's SIGINT), the next
// simulation of every worker throws Interrupted, and the exception unwinds through the
// scheduler (engine/scheduler.h: rethrown once all threads have joined). The counter feeds
// progress lines (simulations done).
#pragma once
#include <atomic>
#include <stdexcept>

namespace roasweep {

class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

namespace work {

inline std::atomic<long long> g_simulations{0};
inline std::atomic<int> g_cancel{0};

// Simulations started in this process so far.
inline long long simulations() { return g_simulations.load(std::memory_order_relaxed); }
// Asks every running computation to stop at its next simulation (or within a few hundred
// solver steps); reset() clears it before the next computation.
inline void request_cancel() { g_cancel.store(1, std::memory_order_relaxed); }
inline void reset_cancel() { g_cancel.store(0, std::memory_order_relaxed); }
inline bool cancel_requested() { return g_cancel.load(std::memory_order_relaxed) != 0; }
// Throws Interrupted when a cancel was requested.
inline void check_cancel() {
  if (cancel_requested()) throw Interrupted();
}
// Called at the start of each simulation.
inline void simulation_started() {
  g_simulations.fetch_add(1, std::memory_order_relaxed);
  check_cancel();
}

}  // namespace work
}  // namespace roasweep
