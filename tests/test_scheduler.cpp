// engine/scheduler.h: every job runs exactly once and is reported serially; stop() prevents
// new jobs; an exception from a job stops the run and is rethrown after the threads join.
// Expected values are exact counts (no numerics involved).
#include "engine/scheduler.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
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

}  // namespace
}  // namespace roasweep
