// engine/scheduler.h: every job runs exactly once and is reported serially; stop() prevents
// new jobs; an exception from a job stops the run and is rethrown after the threads join.
// Expected values are exact counts (no numerics involved).
#include "engine/scheduler.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace roasweep {
namespace {

TEST(Scheduler, EveryJobRunsOnceAndDoneIsSerial) {
  const std::size_t n = 200;
  std::vector<int> seen(n, 0);
  std::atomic<int> inside{0};
  int max_inside = 0;
  run_jobs(
      n, 2, [](std::size_t i, Integrator&) { return static_cast<long>(i * i); },
      [&](std::size_t i, long r) {
        max_inside = std::max(max_inside, ++inside);
        EXPECT_EQ(r, static_cast<long>(i * i));
        ++seen[i];
        --inside;
      },
      [] { return false; });
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(seen[i], 1) << i;
  EXPECT_EQ(max_inside, 1);
}

TEST(Scheduler, StopPreventsFurtherJobs) {
  std::size_t done = 0;
  run_jobs(
      1000, 1, [](std::size_t i, Integrator&) { return i; },
      [&](std::size_t, std::size_t) { ++done; }, [&] { return done >= 10; });
  EXPECT_EQ(done, 10u);  // one thread: the 11th job sees stop() before it starts
}

TEST(Scheduler, AJobExceptionIsRethrownAfterTheRun) {
  std::atomic<int> ran{0};
  EXPECT_THROW(run_jobs(
                   50, 1,
                   [&](std::size_t i, Integrator&) {
                     ++ran;
                     if (i == 3) throw std::runtime_error("job 3 failed");
                     return i;
                   },
                   [](std::size_t, std::size_t) {}, [] { return false; }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 4);  // one thread: jobs 0-3 ran, the failure stopped the rest
}

// A slow done() (a journal's fdatasync) does not hold up the other worker: while done() of
// the first finished job waits for 5 more jobs to finish (for at most 10 s), the other
// thread keeps taking jobs. With done() in a critical section the other thread would block
// after one job and the wait would time out.
TEST(Scheduler, ASlowDoneDoesNotStallTheOtherWorker) {
  std::atomic<int> finished{0};
  bool first = true, saw_progress = false;
  std::vector<std::size_t> order_seen;
  run_jobs(
      60, 2,
      [&](std::size_t i, Integrator&) {
        ++finished;
        return i;
      },
      [&](std::size_t i, std::size_t) {
        order_seen.push_back(i);
        if (!first) return;
        first = false;
        const int at_start = finished.load();
        for (int k = 0; k < 10000 && finished.load() < at_start + 5; ++k)
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        saw_progress = finished.load() >= at_start + 5;
      },
      [] { return false; });
  EXPECT_TRUE(saw_progress);
  EXPECT_EQ(order_seen.size(), 60u);  // every result still reaches done(), once
  std::vector<int> count(60, 0);
  for (std::size_t i : order_seen) ++count[i];
  for (int c : count) EXPECT_EQ(c, 1);
}

// Jobs start in the given order (one thread: done() sees them in it); cost_order puts the
// largest cost first, ties in index order.
TEST(Scheduler, JobsStartInTheGivenOrder) {
  const std::vector<double> cost = {1, 5, 3, 5, 0.5};
  const JobOrder order = cost_order(cost.size(), [&](std::size_t i) { return cost[i]; });
  EXPECT_EQ(order, (JobOrder{1, 3, 2, 0, 4}));
  std::vector<std::size_t> seen;
  run_jobs(
      cost.size(), 1, [](std::size_t i, Integrator&) { return i; },
      [&](std::size_t i, std::size_t r) {
        EXPECT_EQ(i, r);
        seen.push_back(i);
      },
      [] { return false; }, &order);
  EXPECT_EQ(seen, order);
  JobOrder bad = {0, 1};
  EXPECT_THROW(run_jobs(
                   cost.size(), 1, [](std::size_t i, Integrator&) { return i; },
                   [](std::size_t, std::size_t) {}, [] { return false; }, &bad),
               std::logic_error);
}

}  // namespace
}  // namespace roasweep
