// Validated numerics (engine/interval.h, engine/validated.h): outward-rounded interval
// arithmetic, the magnet fit's polynomial over intervals, and the slabs of a ball. Sources of the
// expected values: error-free transformations of IEEE arithmetic (TwoSum, FMA) for the outward
// rounding; the model's own floating-point code paths (the fit's Horner evaluation) for every
// enclosure; closed-form maxima of linear forms over a ball.
#include "models/ce152.h"
#include "models/ce152_certificate.h"
#include "models/em_lead.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <thread>
#include <unsupported/Eigen/MatrixFunctions>

#include "engine/care.h"
#include "engine/ellipsoid_design.h"
#include "engine/integrator.h"
#include "engine/interval.h"
#include "engine/roa_search.h"
#include "engine/roots.h"
#include "engine/validated.h"
#include "models/pm_certificate.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

namespace {

// x + err is the exact result of an operation rounded to x; true if it lies in I.
bool contains_exact(const Interval& I, double x, double err) {
  // I.lo ≤ x + err ⇔ (x − I.lo) ≥ −err; x − I.lo is exact for neighbouring doubles.
  return (x - I.lo) >= -err && (I.hi - x) >= err;
}

double random_double(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> m(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-30, 30);
  return std::ldexp(m(rng), e(rng));
}

}  // namespace

// Each basic operation on point intervals encloses the exact real result: TwoSum and the
// FMA-based TwoProduct/remainder give the rounding error of the double result exactly.
TEST(Interval, OutwardRoundingEnclosesExactResults) {
  std::mt19937_64 rng(12);
  for (int k = 0; k < 20000; ++k) {
    const double a = random_double(rng), b = random_double(rng);
    const Interval A(a), B(b);
    const double s = a + b, bb = s - a, es = (a - (s - bb)) + (b - bb);  // TwoSum
    ASSERT_TRUE(contains_exact(A + B, s, es)) << a << " + " << b;
    const double d = a - b, db = d - a, ed = (a - (d - db)) + (-b - db);
    ASSERT_TRUE(contains_exact(A - B, d, ed)) << a << " - " << b;
    const double p = a * b, ep = std::fma(a, b, -p);  // TwoProduct
    ASSERT_TRUE(contains_exact(A * B, p, ep)) << a << " * " << b;
    const double q = a / b, r = std::fma(-q, b, a);  // a = q b + r exactly
    // the exact quotient is q + r/b: its sign relative to q is that of r/b
    const double eq = r / b;
    ASSERT_TRUE(contains_exact(A / B, q, eq)) << a << " / " << b;
    // sqrt: lo² ≤ x ≤ hi² (the sign of a correctly rounded fma is the exact sign)
    const double x = std::abs(a);
    const Interval S = sqrt(Interval(x));
    ASSERT_LE(std::fma(S.lo, S.lo, -x), 0.0) << x;
    ASSERT_GE(std::fma(S.hi, S.hi, -x), 0.0) << x;
  }
}

// Products and quotients of intervals contain the products of their members (sign cases).
TEST(Interval, ProductOfIntervalsContainsMemberProducts) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 5000; ++k) {
    double a1 = random_double(rng), a2 = random_double(rng), b1 = random_double(rng),
           b2 = random_double(rng);
    const Interval A(std::min(a1, a2), std::max(a1, a2)), B(std::min(b1, b2), std::max(b1, b2));
    const double x = A.lo + u(rng) * (A.hi - A.lo), y = B.lo + u(rng) * (B.hi - B.lo);
    if (!A.contains(x) || !B.contains(y)) continue;
    const double p = x * y, ep = std::fma(x, y, -p);
    ASSERT_TRUE(contains_exact(A * B, p, ep));
    if (!B.contains_zero()) {
      const double q = x / y, r = std::fma(-q, y, x);
      ASSERT_TRUE(contains_exact(A / B, q, r / y));
    }
    const Interval X2 = sqr(A);
    ASSERT_GE(X2.lo, 0.0);
    ASSERT_TRUE(contains_exact(X2, x * x, std::fma(x, x, -x * x)));
  }
}

TEST(Interval, UndefinedOperationsGiveTheWholeLine) {
  const Interval z(-1.0, 2.0);
  EXPECT_FALSE((Interval(1.0) / z).is_finite());
  EXPECT_FALSE(sqrt(Interval(-1e-300, 1.0)).is_finite());
  EXPECT_FALSE((Interval(0.0) * Interval::entire()).is_finite());
  // 1/3 is not a double: its enclosure has positive width and contains it.
  const Interval third = Interval::quotient(1.0, 3.0);
  EXPECT_LT(third.lo, third.hi);
  EXPECT_TRUE(contains_exact(third, 1.0 / 3.0, std::fma(-1.0 / 3.0, 3.0, 1.0) / 3.0));
}

// Interval Horner of the fitted 1/B² polynomial encloses the double Horner values and the
// first four derivatives at random points of random intervals (15–50 mm and beyond).
TEST(PolyfitInterval, EnclosesPointValuesOfFitAndDerivatives) {
  const pm::Plant plant = pm_plant();
  const ScaledPolynomial& p = plant.magnet->inv_b2();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> c(0.010, 0.060), lw(-9.0, -2.5), u(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const double mid = c(rng), half = std::pow(10.0, lw(rng));
    const Interval W(mid - half, mid + half);
    Interval enc[5];
    p.eval_derivs(W, enc, 5);
    for (int j = 0; j < 5; ++j) {
      const double w = W.lo + (0.001 + 0.998 * u(rng)) * (W.hi - W.lo);
      double v[5];
      p.eval_derivs(w, v, 5);
      for (int d = 0; d < 5; ++d) {
        const double tol = 1e-12 * std::abs(v[d]);  // rounding of the double evaluation
        ASSERT_GE(v[d], enc[d].lo - tol) << "derivative " << d << " at w = " << w;
        ASSERT_LE(v[d], enc[d].hi + tol) << "derivative " << d << " at w = " << w;
      }
    }
  }
  // A point interval is tight: relative width below 1e-13.
  Interval pt[1];
  p.eval_derivs(Interval(0.035), pt, 1);
  EXPECT_LT(pt[0].width(), 1e-13 * std::abs(pt[0].mid()));
}

// Exact maximum of a linear form over ball ∩ slab: random points of the set stay below the
// bound, and the bound is attained (to rounding) at the returned maximiser.
TEST(BallSlabs, MaximumOfLinearFormIsAnUpperBoundAndAttained) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    std::array<Interval, 4> w, e;
    for (int i = 0; i < 4; ++i) w[i] = Interval(nd(rng)), e[i] = Interval(nd(rng));
    const double rho = 0.1 + u(rng);
    double en = 0;
    for (auto& x : e) en += x.lo * x.lo;
    en = std::sqrt(en);
    const double a = (2 * u(rng) - 1) * rho * en, b = a + u(rng) * rho * en;
    const validated::BallSlabs bs(e, rho);
    const auto sl = bs.slab(Interval(a, b));
    const double m = bs.max(sl, w);
    const Vec am = bs.argmax(sl, w);
    double wam = 0, eam = 0;
    for (int i = 0; i < 4; ++i) wam += w[i].lo * am(i), eam += e[i].lo * am(i);
    EXPECT_LE(am.norm(), rho * (1 + 1e-12));
    EXPECT_GE(eam, a - 1e-9);
    EXPECT_LE(eam, b + 1e-9);
    EXPECT_NEAR(wam, m, 1e-9 * (1 + std::abs(m))) << "bound attained";
    for (int j = 0; j < 200; ++j) {
      Vec4 x;
      for (int i = 0; i < 4; ++i) x(i) = nd(rng);
      x *= rho * std::pow(u(rng), 0.25) / x.norm();
      double ex = 0, wx = 0;
      for (int i = 0; i < 4; ++i) ex += e[i].lo * x(i), wx += w[i].lo * x(i);
      if (ex < a || ex > b) continue;
      ASSERT_LE(wx, m);
    }
  }
}

// ------------------------------------------------------------- rigour of the bounds --

// A linear form whose |w|² underflows (components 1e-170): the slab maximum must still be
// an upper bound of wᵀη, attained at η = rho w/|w| (a point of the whole-ball slab), i.e.
// at least rho |w| = rho 1e-170 (source: Cauchy–Schwarz; the value at that point).
TEST(BallSlabs, UnderflowingFormKeepsTheBallBound) {
  const double rho = 0.5, tiny = 1e-170;
  const std::array<Interval, 4> e = {Interval(0.0), Interval(1.0), Interval(0.0), Interval(0.0)};
  const std::array<Interval, 4> w = {Interval(tiny), Interval(0.0), Interval(0.0), Interval(0.0)};
  const validated::BallSlabs bs(e, rho);
  for (const Interval range : {Interval(-1.0, 1.0), Interval(-0.1, 0.1), Interval(0.0, 0.2)}) {
    const auto sl = bs.slab(range);
    ASSERT_FALSE(sl.empty);
    // η = (rho, 0, 0, 0) has eᵀη = 0, inside each range: wᵀη = rho·1e-170 there
    EXPECT_GE(bs.max(sl, w), rho * tiny) << "[" << range.lo << ", " << range.hi << "]";
  }
}

// Certified lengths are shown rounded toward zero (never above the proven double): the
// exact decimal of the double is the source (0.0005 m and 0.000499999... m; 1.2345678e-3 m
// → 1.234 mm where %.3f prints 1.235).
TEST(Interval, LowerBoundsAreShownRoundedInward) {
  EXPECT_EQ(fixed_toward_zero(1.2345678, 3), "1.234");
  EXPECT_EQ(fixed_toward_zero(0.9999999, 3), "0.999");
  EXPECT_EQ(fixed_toward_zero(2.0, 3), "2.000");
  EXPECT_EQ(fixed_toward_zero(0.0, 3), "0.000");
  // 0.1 (double) is 0.1000000000000000055...: its product with 1000 is inexact, rounds
  // to 100 exactly in floating point, the exact product is above it → kept; 0.7 (double)
  // is 0.6999999999999999555...: 0.7·1000 rounds to 700 but the exact product is below 700
  // → mul_down gives 699.999... and the text 699.999, not 700.000.
  EXPECT_EQ(mul_down(0.1, 1000.0), 100.0);
  EXPECT_LT(mul_down(0.7, 1000.0), 700.0);
  EXPECT_EQ(fixed_toward_zero(mul_down(0.7, 1000.0), 3), "699.999");
  EXPECT_EQ(mul_down(0.5, 1000.0), 500.0);  // exact products are not moved
  // every rounding in a random sample stays below the exact value (FMA residual ≥ 0)
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.05);
  for (int k = 0; k < 10000; ++k) {
    const double x = u(rng), y = mul_down(x, 1000.0);
    ASSERT_GE(std::fma(x, 1000.0, -y), 0.0) << x;
  }
}

// Taylor shifts in interval arithmetic enclose the exact shift: p(s) = (s − 1)³ shifted by
// s0 = 1 is t³ exactly (coefficients 0, 0, 0, 1), so Descartes' rule must refuse it (the
// constant is 0, not > 0); shifted by 1 + 2⁻¹⁰ it is positive on t ≥ 0 and is proven so
// (the constant 2⁻³⁰ is far above the rounding of the shift, ~2⁻⁵⁰).
// A coefficient interval that straddles 0 is refused even if its midpoint is positive.
// The one enclosure of V(ζ(x)) = ζᵀPζ along a curve (validated::curve_quadratic, used by the
// pm and ce152 line bounds). Source: the analytic V(x) = 2x² − 1.8x³ + x⁴ of ζ(x) = (x, x²),
// P = [[2, −0.9], [−0.9, 1]], in long double. It contains V on every piece, and on a narrow
// piece the mean-value form makes it tight to O(width²): within 1.5 × the true variation,
// where the direct enclosure alone (the terms' variations added: 1.05 against 0.62 per unit
// width at x = 0.2) is wider.
TEST(Interval, CurveQuadraticEnclosesAndIsTightOnNarrowPieces) {
  Mat P(2, 2);
  P << 2.0, -0.9, -0.9, 1.0;
  const validated::IMat IP(P);
  auto V = [](long double x) { return 2 * x * x - 1.8L * x * x * x + x * x * x * x; };
  auto enclose = [&](double a, double b) {
    const Interval X(a, b);
    const double m = X.mid();
    const std::array<Interval, 2> z = {X, sqr(X)}, zm = {Interval(m), sqr(Interval(m))},
                                  dz = {Interval(1.0), Interval(2.0) * X};
    return validated::curve_quadratic(IP, z, zm, dz, X, m);
  };
  for (const auto& [a, b] : std::vector<std::pair<double, double>>{{-0.5, 0.5}, {0.1, 0.3}, {0.2, 0.2001}, {-1.0, -0.9}}) {
    const Interval r = enclose(a, b);
    for (int k = 0; k <= 100; ++k) {
      const long double x = a + (static_cast<long double>(b) - a) * k / 100;
      EXPECT_LE(static_cast<long double>(r.lo), V(x)) << a << " " << b;
      EXPECT_GE(static_cast<long double>(r.hi), V(x)) << a << " " << b;
    }
  }
  const double a = 0.2, b = 0.2001;
  const Interval narrow = enclose(a, b);
  const double variation = static_cast<double>(V(b) - V(a));
  EXPECT_LE(narrow.hi - narrow.lo, 1.5 * variation);
  // the direct enclosure alone is wider (X·X and X² evaluated independently)
  const Interval X(a, b);
  const std::array<Interval, 2> z = {X, sqr(X)};
  const Interval direct = validated::quad_form(IP, z, z);
  EXPECT_GT(direct.hi - direct.lo, narrow.hi - narrow.lo);
}

TEST(Interval, TaylorShiftEnclosesAndDescartesIsProven) {
  const std::vector<Interval> p = {Interval(-1.0), Interval(3.0), Interval(-3.0), Interval(1.0)};
  const auto q = validated::taylor_shift(p, Interval(1.0));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(q[i].contains(0.0)) << i;
  EXPECT_TRUE(q[3].contains(1.0));
  EXPECT_FALSE(validated::positive_on_half_line(q));
  const double s0 = 1.0 + std::ldexp(1.0, -10);
  const auto r = validated::taylor_shift(p, Interval(s0));
  const double d = std::ldexp(1.0, -10);  // exact: (d + t)³ = d³ + 3d²t + 3dt² + t³
  EXPECT_TRUE(r[0].contains(d * d * d));
  EXPECT_TRUE(r[1].contains(3 * d * d));
  EXPECT_TRUE(r[2].contains(3 * d));
  EXPECT_TRUE(validated::positive_on_half_line(r));
  const std::vector<Interval> straddle = {Interval(1.0), Interval(-1e-300, 1.0)};
  EXPECT_FALSE(validated::positive_on_half_line(straddle));
  EXPECT_FALSE(validated::positive_on_half_line(std::vector<Interval>{Interval::entire()}));
}
