// Basin-stability fractions (engine/region.h): the Philox generator's published known answers,
// the Wilson interval, analytic fractions of test systems, and independence of threads, shards
// and resume.
#include "test_region_support.h"

// ----------------------------------------------------------- basin stability --

// Random123's published known answers (tests/kat_vectors, "philox4x32 10" lines).
TEST(Basin, PhiloxKnownAnswers) {
  using W = std::array<std::uint32_t, 4>;
  EXPECT_EQ(philox4x32_10({0, 0, 0, 0}, {0, 0}), (W{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(philox4x32_10({0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, {0xffffffff, 0xffffffff}),
            (W{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
            (W{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

// Wilson score interval, checked against the closed form for 0 of 10 (upper z²/(n+z²)) and
// a symmetric case.
TEST(Basin, WilsonInterval) {
  const double z = 1.959963984540054;
  const WilsonInterval w0 = wilson_interval(0, 10);
  EXPECT_EQ(w0.low, 0.0);
  EXPECT_NEAR(w0.high, z * z / (10 + z * z), 1e-15);
  const WilsonInterval w5 = wilson_interval(50, 100);
  EXPECT_NEAR(0.5 * (w5.low + w5.high), 0.5, 1e-15);
  EXPECT_NEAR(w5.high - 0.5, z * std::sqrt(0.25 / 100 + z * z / 40000) / (1 + z * z / 100), 1e-15);
}

// ẋ = −x + x³ on [−2, 2]: the true fraction is 2/4 = 0.5 (analytic); inside the Wilson 95 %
// interval of 2000 samples.
TEST(Basin, Cubic1DHalfOfBox) {
  Cubic1D loop;
  BasinOptions o = basin_box({-2.0}, {2.0}, 2000);
  o.seed = 7;
  const BasinResult b = basin_fraction(loop, tight(), o, {2});
  EXPECT_EQ(b.samples(), 2000);
  EXPECT_LT(b.wilson_low(), 0.5);
  EXPECT_GT(b.wilson_high(), 0.5);
  EXPECT_LT(b.wilson_high() - b.wilson_low(), 0.05);
  // Each sample agrees with the analytic basin |x| < 1.
  for (long k = 0; k < b.samples(); k += 97) {
    double x;
    basin_sample(o, k, &x);
    EXPECT_EQ(b.outcome[static_cast<std::size_t>(k)] == Outcome::converged, std::abs(x) < 1.0) << x;
  }
}

// The unit disk in the box [−1, 1]²: true fraction π/4 (analytic).
TEST(Basin, UnitDiskPiOverFour) {
  RadialDisk loop;
  const BasinResult b = basin_fraction(loop, tight(), basin_box({-1.0, -1.0}, {1.0, 1.0}, 2000), {2});
  EXPECT_LT(b.wilson_low(), std::numbers::pi / 4);
  EXPECT_GT(b.wilson_high(), std::numbers::pi / 4);
  RegionSummary sum;
  summarize(b, sum);
  EXPECT_EQ(sum.basin_fraction, b.fraction());
  EXPECT_EQ(sum.basin_samples, 2000);
}

// Any thread count, any split into shards, any resume gives the same samples and counts.
TEST(Basin, IdenticalForThreadsShardsAndResume) {
  RadialDisk loop;
  BasinOptions o = basin_box({-1.2, -0.5}, {1.2, 1.5}, 700);
  o.seed = 12345678901ULL;
  const BasinResult whole = basin_fraction(loop, tight(), o, {1});
  const BasinResult a = basin_fraction(loop, tight(), o, {2}, 0, 333);
  const BasinResult b = basin_fraction(loop, tight(), o, {1}, 333, 500);
  const BasinResult c = basin_fraction(loop, tight(), o, {2}, 500, 700);
  const BasinResult m = merge_basin({c, a, b});
  EXPECT_EQ(m.begin, 0);
  EXPECT_EQ(m.end, 700);
  EXPECT_EQ(m.outcome, whole.outcome);
  EXPECT_EQ(m.counts.n, whole.counts.n);
  EXPECT_EQ(m.fraction(), whole.fraction());
  EXPECT_EQ(m.wilson_low(), whole.wilson_low());
  EXPECT_NE(input_error([&] { merge_basin({a, c}); }).find("[500, 700)"), std::string::npos);
  BasinOptions other = o;
  other.seed = 2;
  const BasinResult foreign = basin_fraction(loop, tight(), other, {1}, 333, 500);
  EXPECT_NE(input_error([&] { merge_basin({a, foreign, c}); }).find("seed 2"), std::string::npos);
  // A fixed component (low = high) is held at its value.
  BasinOptions f = o;
  f.low[1] = f.high[1] = 0.25;
  double x[2];
  basin_sample(f, 3, x);
  EXPECT_EQ(x[1], 0.25);
}
