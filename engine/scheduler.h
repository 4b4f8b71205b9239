// The job scheduler of sweeps (ARCHITECTURE.md: engine/ owns it): n independent jobs over
// OpenMP threads with a dynamic schedule (chunk 1: a corn-syrup point costs many times a
// vacuum point), one Integrator per thread, created once and reused for all of that
// thread's jobs.
//
// Contract:
//  * job(i, integ) runs on any worker thread; it must depend only on i (and on shared,
//    immutable inputs), which makes the results independent of the thread count and of the
//    completion order. Each thread's Integrator is reinitialised per simulation.
//  * done(i, result) is called serially (inside one OpenMP critical section), in completion
//    order, on the thread that ran the job — the place to journal or collect results.
//  * stop() is polled before each job starts; once it returns true no further job starts,
//    the jobs in flight finish and are passed to done().
//  * The first exception thrown by job or done stops the run (as stop() would) and is
//    rethrown from run_jobs after all threads have joined; exceptions never cross the
//    OpenMP region.
// Header-only: the including target must be built with OpenMP (roasweep_sweeps is).
#pragma once
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "engine/integrator.h"

namespace roasweep {

// The order in which jobs are started: a permutation of 0..n-1 (see cost_order).
using JobOrder = std::vector<std::size_t>;

// Longest first by `cost(i)` (any consistent unit; ties in index order): with a dynamic
// schedule the expensive jobs start first and the last jobs to finish are short ones, so
// no thread idles at the tail while another finishes a long job (Graham's LPT rule: the
// makespan is within 4/3 of the optimum). Deterministic; results do not depend on it.
template <class Cost>
JobOrder cost_order(std::size_t n, Cost&& cost) {
  std::vector<double> c(n);
  for (std::size_t i = 0; i < n; ++i) c[i] = cost(i);
  JobOrder order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return c[a] > c[b]; });
  return order;
}

// `order` (optional): jobs are started in this order instead of 0, 1, ..., n-1.
template <class Job, class Done, class Stop>
void run_jobs(std::size_t n, int threads, Job&& job, Done&& done, Stop&& stop,
              const JobOrder* order = nullptr) {
  if (order && order->size() != n) throw std::logic_error("run_jobs: order is not a permutation of the jobs");
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mu;
  auto record = [&](std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(error_mu);
    if (!error) error = e;
    failed = true;
  };
  const long m = static_cast<long>(n);
#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_max_threads())
  {
    Integrator integ;
#pragma omp for schedule(dynamic, 1)
    for (long k = 0; k < m; ++k) {
      if (failed.load() || stop()) continue;
      const std::size_t i = order ? (*order)[static_cast<std::size_t>(k)] : static_cast<std::size_t>(k);
      try {
        auto result = job(i, integ);
#pragma omp critical(roasweep_run_jobs_done)
        {
          if (!failed.load()) {
            try {
              done(i, std::move(result));
            } catch (...) {
              record(std::current_exception());
            }
          }
        }
      } catch (...) {
        record(std::current_exception());
      }
    }
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace roasweep
