// The line-search kernel (engine/line_search.h) on predicates whose converging set is known
// exactly, so every bracket, probe sequence and gap is an analytic result: an interval
// [0, c), or [0, c) ∪ [a, b) for the interval check, on doubles and on integer levels.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/line_search.h"

namespace roasweep {
namespace {

namespace ls = line_search;

// Converges below c (and in [a, b) when a < b); records every probe.
struct Set {
  double c = 0.0, a = 0.0, b = 0.0;
  std::vector<double> probes;
  bool operator()(double x) {
    probes.push_back(x);
    return x < c || (x >= a && x < b);
  }
};

TEST(LineSearch, ScanThenBisectBracketsTheBoundaryToTheTolerance) {
  Set s{0.3217};
  int fails = 0;
  auto on_fail = [&] { ++fails; };
  long k_fail = -1;
  ls::Bracket<double> b = ls::scan(s, [](long k) { return 0.1 * static_cast<double>(k); }, 1, 0.0, 1.0, on_fail, &k_fail);
  ASSERT_TRUE(b.found);
  EXPECT_EQ(k_fail, 4);  // 0.1, 0.2, 0.3 converge, 0.4 does not
  EXPECT_DOUBLE_EQ(b.lo, 0.1 * 3);
  EXPECT_DOUBLE_EQ(b.hi, 0.1 * 4);
  EXPECT_EQ(s.probes.size(), 4u);
  ls::bisect(s, b, 1e-6, on_fail);
  EXPECT_LT(b.lo, 0.3217);
  EXPECT_GE(b.hi, 0.3217);
  EXPECT_LE(b.hi - b.lo, 1e-6);
  // Bisecting a 0.1 bracket to 1e-6 halves it ceil(log2(1e5)) = 17 times.
  EXPECT_EQ(s.probes.size(), 4u + 17u);
  // on_fail after each probe that became hi: the scan's one and the bisection's.
  int failing = 0;
  for (double x : s.probes) failing += !(x < 0.3217);
  EXPECT_EQ(fails, failing);
}

TEST(LineSearch, ScanToTheCapIsNotFound) {
  Set s{10.0};
  ls::Bracket<double> b = ls::scan(s, [](long k) { return 0.3 * static_cast<double>(k); }, 1, 0.0, 1.0, [] {});
  EXPECT_FALSE(b.found);
  EXPECT_EQ(b.lo, 1.0);  // the last scan point is capped at 1.0 and converged
  EXPECT_EQ(s.probes, (std::vector<double>{0.3, 0.6, 0.3 * 3, 1.0}));
}

TEST(LineSearch, ExpansionsProbeTheDocumentedSequences) {
  // Upward from 0.1 with step 0.05: 0.15, 0.25, 0.45 (fails).
  Set up{0.4};
  ls::Bracket<double> b = ls::expand_up(up, 0.1, 0.05, 1.0, false, [] {});
  EXPECT_TRUE(b.found);
  EXPECT_EQ(up.probes.size(), 3u);
  EXPECT_DOUBLE_EQ(up.probes[2], 0.45);
  EXPECT_DOUBLE_EQ(b.lo, 0.25);
  // Downward from a failing 1.0, step 0.1: from the newest end 0.9, 0.7, 0.3 (converges) ...
  Set down{0.35};
  b = ls::expand_down(down, 1.0, 0.1, ls::Down::from_newest, [] {});
  ASSERT_EQ(down.probes.size(), 3u);
  EXPECT_DOUBLE_EQ(down.probes[1], 0.9 - 0.2);
  EXPECT_DOUBLE_EQ(b.lo, 0.9 - 0.2 - 0.4);
  EXPECT_DOUBLE_EQ(b.hi, 0.9 - 0.2);
  // ... from the start 0.9, 0.8, 0.6, 0.2 (converges).
  Set down2{0.35};
  b = ls::expand_down(down2, 1.0, 0.1, ls::Down::from_start, [] {});
  ASSERT_EQ(down2.probes.size(), 4u);
  EXPECT_DOUBLE_EQ(down2.probes[3], 1.0 - 0.8);
  EXPECT_DOUBLE_EQ(b.hi, 1.0 - 0.4);
  // Reaching 0: the equilibrium is the converging end.
  Set none{0.0};
  b = ls::expand_down(none, 1.0, 0.3, ls::Down::from_newest, [] {});
  EXPECT_EQ(b.lo, 0.0);
  EXPECT_TRUE(b.found);
}

TEST(LineSearch, IntegerLevelsEndAtWidthOne) {
  // Levels k converge for k ≤ 37: the largest converging level from any guess and step.
  for (int k0 : {1, 5, 37, 38, 90, 100}) {
    std::vector<int> probes;
    auto conv = [&](int k) {
      probes.push_back(k);
      return k <= 37;
    };
    ls::Bracket<int> b = ls::bracket_around(conv, k0, 2, 100, true, ls::Down::from_newest, [] {});
    ASSERT_TRUE(b.found) << k0;
    ls::bisect(conv, b, 1, [] {});
    EXPECT_EQ(b.lo, 37) << k0;
    EXPECT_EQ(b.hi, 38) << k0;
  }
  // Every level up to the cap converges: probe_cap ends at the cap, not found.
  auto all = [](int) { return true; };
  const ls::Bracket<int> b = ls::bracket_around(all, 3, 2, 20, true, ls::Down::from_newest, [] {});
  EXPECT_FALSE(b.found);
  EXPECT_EQ(b.lo, 20);
}

TEST(LineSearch, IntervalCheckFindsTheSecondCrossingAndAFailingPointInside) {
  // Converges on [0, 0.32) and again on [0.5, 0.6): the outside half finds 0.55 (of the
  // scan points 0.35, 0.45, 0.55, 0.35 is skipped as the bracket's known failing end and
  // 0.45 fails).
  Set s{0.32, 0.5, 0.6};
  const auto gap = ls::first_converging_beyond(s, 0.35, [](double x) { return x + 0.1; }, 0.8, 0.35);
  ASSERT_TRUE(gap.has_value());
  EXPECT_DOUBLE_EQ(*gap, 0.35 + 0.1 + 0.1);
  EXPECT_EQ(s.probes.size(), 2u);  // 0.45, 0.55
  // Nothing converges beyond the end: no gap.
  Set t{0.32, 0.95, 1.0};
  EXPECT_FALSE(ls::first_converging_beyond(t, 0.35, [](double x) { return x + 0.1; }, 0.8, 0.0).has_value());
  // Inside half: fails on [0.1, 0.15) below a boundary at 0.3 (conv = not in that band).
  std::vector<double> probes;
  auto conv = [&](double x) {
    probes.push_back(x);
    return !(x >= 0.1 && x < 0.15);
  };
  const auto in = ls::first_failing_inside(conv, [](long k) { return 0.05 * static_cast<double>(k); }, 10, 0.3);
  ASSERT_TRUE(in.has_value());
  EXPECT_DOUBLE_EQ(*in, 0.05 * 2);
}

}  // namespace
}  // namespace roasweep
