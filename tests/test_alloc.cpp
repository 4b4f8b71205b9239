// The Integrator's allocation contract (engine/integrator.h): once an Integrator has run a
// loop and the caller's RunResult has held a result of it, further runs allocate nothing.
// This executable replaces the global operator new (and, outside the sanitizer build, the C
// allocator that SUNDIALS uses) with counting versions; each test runs the same list of
// simulations twice and expects the second pass to allocate 0 times. The lists cover every
// way a run ends: early stop on convergence, the full horizon, stop events (captured,
// escaped), restart events at the servo's saturation corners, a start beyond a stop
// surface, and runs with a SampleObserver. Expected values: exact counts (0).
#include "engine/integrator.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "counting_new.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

namespace {
std::atomic<long> g_mallocs{0};
}  // namespace

// The C allocator, for SUNDIALS's own malloc calls (N_VNew_Serial, CVodeCreate, ...):
// glibc lets an executable interpose malloc; the sanitizers interpose it themselves.
#if !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  ++g_mallocs;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  ++g_mallocs;
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  ++g_mallocs;
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
constexpr bool kCountsMalloc = true;
#else
constexpr bool kCountsMalloc = false;
#endif

namespace roasweep {
namespace {

using roasweep::testing::full_horizon;
using roasweep::testing::pm_loop;

struct Counts {
  long news = 0, mallocs = 0;
};
Counts counts_now() { return {g_news.load(), g_mallocs.load()}; }

// One simulation per displacement (m), each with its own options.
struct Case {
  double x0;
  IntegratorOptions opt;
  bool observe = false;
};

// Runs the list once, returns the allocations it made; checks what the runs exercised.
Counts run_pass(Integrator& integ, const ClosedLoop& loop, const std::vector<Case>& cases,
                RunResult& r, const SampleObserver& obs, long* restarts, long* stops) {
  const Counts before = counts_now();
  for (const Case& c : cases) {
    integ.run_displacement(loop, c.x0, c.opt, r, c.observe ? &obs : nullptr);
    *restarts += r.restarts;
    *stops += !r.event.empty();
  }
  const Counts after = counts_now();
  return {after.news - before.news, after.mallocs - before.mallocs};
}

void expect_second_pass_allocates_nothing(const ClosedLoop& loop, const std::vector<Case>& cases,
                                          long min_restarts, long min_stops, bool cvode = true) {
  Integrator integ;
  RunResult r;
  long samples = 0;
  SampleObserver obs;
  obs.dt = 1e-3;
  obs.on_sample = [&samples](double, const double*) { ++samples; };  // fits std::function's buffer
  long restarts = 0, stops = 0;
  const Counts first = run_pass(integ, loop, cases, r, obs, &restarts, &stops);
  EXPECT_GT(first.news + first.mallocs, 0);  // the counters work: the first pass allocates
  EXPECT_GE(restarts, min_restarts);
  EXPECT_GE(stops, min_stops);
  const long samples_first = samples;
  samples = 0;
  const Counts second = run_pass(integ, loop, cases, r, obs, &restarts, &stops);
  EXPECT_EQ(second.news, 0) << "operator new calls in the second pass";
  if (kCountsMalloc) {
    EXPECT_EQ(second.mallocs, 0) << "malloc/calloc/realloc calls in the second pass";
  }
  EXPECT_EQ(samples, samples_first);  // the observer saw the same runs
  EXPECT_EQ(integ.creations(), cvode ? 1 : 0);
}

// Seed 000 in vacuum at beta = 1e-6 (ROA' = [-1.336, 1.508] mm, tests/test_fast_paths.cpp):
// -3 mm is captured, +3 mm escapes, 1.2 mm saturates the servo (restart events), -30 mm
// starts inside the magnet's capture distance.
std::vector<Case> vacuum_cases(Method m) {
  IntegratorOptions o;
  o.method = m;
  std::vector<Case> c = {{0.5e-3, o}, {1.2e-3, o}, {-3e-3, o}, {3e-3, o}, {-30e-3, o},
                         {1.2e-3, full_horizon(o)}, {1.0e-3, o, true}, {1.2e-3, full_horizon(o), true},
                         {-3e-3, o, true}};
  return c;
}

TEST(Alloc, Dopri5RunsAllocateNothingAfterTheFirstPass) {
  const auto loop = pm_loop("vacuum", 1e-6);
  ASSERT_EQ(Integrator::choose_method(*loop, IntegratorOptions{}), Method::dopri5);
  expect_second_pass_allocates_nothing(*loop, vacuum_cases(Method::dopri5), 1, 3, false);
}

TEST(Alloc, AdamsRunsAllocateNothingAfterTheFirstPass) {
  const auto loop = pm_loop("vacuum", 1e-6);
  expect_second_pass_allocates_nothing(*loop, vacuum_cases(Method::adams), 1, 3);
}

TEST(Alloc, BdfRunsAllocateNothingAfterTheFirstPass) {
  const auto loop = pm_loop("vacuum", 1e-6);
  expect_second_pass_allocates_nothing(*loop, vacuum_cases(Method::bdf), 1, 3);
}

// Corn syrup is stiff (automatic method: BDF with the model's Jacobian).
TEST(Alloc, StiffLoopRunsAllocateNothingAfterTheFirstPass) {
  const auto loop = pm_loop("corn_syrup", 1e-9);
  ASSERT_EQ(Integrator::choose_method(*loop, IntegratorOptions{}), Method::bdf);
  IntegratorOptions o;
  expect_second_pass_allocates_nothing(
      *loop, {{1e-3, o}, {3e-3, o}, {-30e-3, o}, {2e-3, full_horizon(o), true}}, 0, 1);
}

// warm_up() creates the solver memory: the first run then allocates nothing either.
TEST(Alloc, WarmUpMovesTheFirstRunsAllocationsOut) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator integ;
  IntegratorOptions o;
  o.method = Method::adams;
  RunResult r;
  r.x_end.reserve(4);
  r.event.reserve(64);
  integ.warm_up(*loop, o);
  const Counts before = counts_now();
  integ.run_displacement(*loop, 1.2e-3, o, r);
  const Counts after = counts_now();
  EXPECT_EQ(r.outcome, Outcome::converged);
  EXPECT_EQ(after.news - before.news, 0);
  if (kCountsMalloc) {
    EXPECT_EQ(after.mallocs - before.mallocs, 0);
  }
  EXPECT_EQ(integ.creations(), 1);
  // The same for the DOPRI5 path (its event buffers).
  Integrator d;
  IntegratorOptions od;
  od.method = Method::dopri5;
  d.warm_up(*loop, od);
  const Counts b2 = counts_now();
  d.run_displacement(*loop, 1.2e-3, od, r);
  const Counts a2 = counts_now();
  EXPECT_EQ(r.outcome, Outcome::converged);
  EXPECT_EQ(a2.news - b2.news, 0);
  if (kCountsMalloc) {
    EXPECT_EQ(a2.mallocs - b2.mallocs, 0);
  }
}

}  // namespace
}  // namespace roasweep
