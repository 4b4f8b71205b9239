// What the region analyses (engine/region.h) share, inside the engine: how an analysis
// runs its jobs (serially on a given Integrator or over the scheduler's threads), one
// simulation from equilibrium + offset, and the wording of their input checks.
#pragma once
#include <cmath>
#include <sstream>
#include <string>

#include "engine/error.h"
#include "engine/region.h"
#include "engine/scheduler.h"

namespace roasweep::region_detail {

inline std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

inline bool positive(double v) { return std::isfinite(v) && v > 0; }

// The jobs 0..n−1 of one analysis: serially on exec.integrator, or over the scheduler's
// threads. job(i, integ) writes its own result slot i (distinct slots: no data race).
template <class Job>
void for_each_job(std::size_t n, const RegionExec& exec, Job&& job) {
  if (exec.integrator) {
    for (std::size_t i = 0; i < n; ++i) job(i, *exec.integrator);
    return;
  }
  run_jobs(
      n, exec.threads,
      [&](std::size_t i, Integrator& integ) {
        job(i, integ);
        return 0;
      },
      [](std::size_t, int) {}, [] { return false; });
}

// One simulation from equilibrium + offset.
inline Outcome simulate_offset(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                               const double* offset, double* x0, OutcomeCounts& counts) {
  loop.offset_state(offset, x0);
  const RunResult r = integ.run(loop, x0, iopt);
  counts.add(r.outcome, r.message);
  return r.outcome;
}

}  // namespace roasweep::region_detail
