// The job scheduler of sweeps (docs/architecture.md: engine/ owns it): n independent jobs
// over OpenMP threads with a dynamic schedule (chunk 1: a corn-syrup point costs many times a
// vacuum point), one Integrator per thread, created once and reused for all of that
// thread's jobs.
//
// Contract:
//  * job(i, integ) runs on any worker thread; it must depend only on i (and on shared,
//    immutable inputs), which makes the results independent of the thread count, of the
//    start order and of the completion order. Each thread's Integrator is reinitialised per
//    simulation.
//  * done(i, result) is called serially, in completion order, by one worker at a time —
//    the place to journal or collect results. A worker never waits for another worker's
//    done(): it queues its result and starts its next job; the worker that finds no done()
//    running hands the queue to done() (a journal's fdatasync per point, ~6 ms here, no
//    longer stalls the other thread: bench/README.md, "two threads").
//  * order (optional): jobs start in this order (a permutation of 0..n-1; cost_order puts
//    the expensive ones first, so the last to finish are short).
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
#include <deque>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <type_traits>
#include <utility>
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

template <class Job, class Done, class Stop>
void run_jobs(std::size_t n, int threads, Job&& job, Done&& done, Stop&& stop,
              const JobOrder* order = nullptr) {
  if (order && order->size() != n) throw std::logic_error("run_jobs: order is not a permutation of the jobs");
  using Result = std::decay_t<std::invoke_result_t<Job&, std::size_t, Integrator&>>;
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mu;
  auto record = [&](std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(error_mu);
    if (!error) error = e;
    failed = true;
  };
  std::mutex queue_mu;  // guards `queue`
  std::deque<std::pair<std::size_t, Result>> queue;
  std::mutex done_mu;   // held by the worker that is calling done()
  // Hands queued results to done(), unless another worker is doing so (then returns at
  // once: that worker also takes what was queued here).
  auto drain = [&] {
    while (done_mu.try_lock()) {
      for (;;) {
        std::unique_lock<std::mutex> lock(queue_mu);
        if (queue.empty()) break;
        auto item = std::move(queue.front());
        queue.pop_front();
        lock.unlock();
        if (failed.load()) continue;
        try {
          done(item.first, std::move(item.second));
        } catch (...) {
          record(std::current_exception());
        }
      }
      done_mu.unlock();
      // A result queued after the last look but before the unlock would wait for the next
      // drain: look again.
      std::lock_guard<std::mutex> lock(queue_mu);
      if (queue.empty()) break;
    }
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
        Result result = job(i, integ);
        {
          std::lock_guard<std::mutex> lock(queue_mu);
          queue.emplace_back(i, std::move(result));
        }
        drain();
      } catch (...) {
        record(std::current_exception());
      }
    }
    drain();  // what the other workers queued while this one finished
  }
  drain();  // (every worker drained after its last job; this is only a safety net)
  if (error) std::rethrow_exception(error);
}

}  // namespace roasweep
