// Validated numerics (engine/interval.h, engine/validated.h) and the certified inner ROA'
// interval of seed 000 (models/pm_certificate.h). Sources of the expected values:
// error-free transformations of IEEE arithmetic (TwoSum, FMA) for the outward rounding;
// the model's own floating-point code paths (the fit's Horner evaluation, the dual-number
// derivatives of MagnetModel, fl_coordinates (9), saturation_argument via the control law
// (10)) for every enclosure; a Brent root of a(q) = a′(0)(x − ỹ) for Φ⁻¹; the matrix
// exponential of A − BK for the best linear bound of any invariant set; simulation (find_roa,
// the Integrator) for the certified interval lying inside ROA'.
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

namespace {

struct PmCase {
  pm::Plant plant;
  RowVec4 K;
  std::unique_ptr<pm::PmClosedLoop> loop;
  std::unique_ptr<pm::FlCertifier> cert;
};

PmCase pm_case(double viscosity, double beta) {
  pm::Params p;
  p.viscosity_pa_s = viscosity;
  PmCase c{pm_plant(p), RowVec4::Zero(), nullptr, nullptr};
  c.K = pm::lqr_gains(c.plant.a1, c.plant.sigma, c.plant.p, beta).K;
  c.loop = std::make_unique<pm::PmClosedLoop>(c.plant, c.K);
  c.cert = std::make_unique<pm::FlCertifier>(c.plant, c.K);
  return c;
}

// s = Φ⁻¹(ζ) by a Brent root of a(q) = a′(0)(ζ1 − ζ3) (independent of the certifier).
Vec4 inverse_by_brent(const pm::Plant& pl, const Vec4& z) {
  const double e = pl.a1 * (z(0) - z(2));
  const double q = brent_root(
      [&](double qq) {
        double a[4];
        pl.a_derivs(qq, a);
        return a[0] - e;
      },
      -0.02, 0.014, 1e-16);
  double a[4];
  pl.a_derivs(q, a);
  Vec4 s;
  s << z(0), z(1), z(0) - q, z(1) - pl.a1 * (z(1) - z(3)) / a[1];
  return s;
}

}  // namespace

// a(q), a′(q), a″(q), a‴(q) enclosures against MagnetModel's dual-number derivatives (a
// different formula: derivatives of p′/p² in closed form, not the 1/p Taylor recurrence).
TEST(PmCertificate, MagnetAccelerationEnclosesPointValues) {
  const PmCase c = pm_case(0.025, 1e-6);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mid(-0.015, 0.012), lw(-8.0, -3.0), u(0.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const double m = mid(rng), h = std::pow(10.0, lw(rng));
    const Interval Q(m - h, m + h);
    Interval enc[4];
    c.cert->a_derivs(Q, enc, 3);
    const double q = Q.lo + (0.001 + 0.998 * u(rng)) * (Q.hi - Q.lo);
    double a[4];
    c.plant.a_derivs(q, a);
    for (int d = 0; d < 4; ++d) {
      const double tol = 1e-11 * (std::abs(a[d]) + 1e-9);
      ASSERT_GE(a[d], enc[d].lo - tol) << "a^(" << d << ") at q = " << q;
      ASSERT_LE(a[d], enc[d].hi + tol) << "a^(" << d << ") at q = " << q;
    }
  }
}

// Φ⁻¹ and ξ over boxes of ζ contain the values at random points of the boxes: the preimage
// by a Brent root, mapped back by the model's fl_coordinates (9) to check the root, and ξ
// from the model's control law (10) (saturation_argument).
TEST(PmCertificate, InverseTransformAndXiEncloseRandomPoints) {
  for (double visc : {0.0, 1.3806}) {
    const PmCase c = pm_case(visc, 1e-6);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> px(-3e-3, 3e-3), pv(-30e-3, 30e-3), lw(-7.0, -4.0),
        u(-1.0, 1.0);
    int checked = 0;
    for (int k = 0; k < 300; ++k) {
      const double s0[4] = {px(rng), pv(rng), px(rng), pv(rng)};
      const Vec4 z0 = c.loop->fl_coordinates(s0);
      pm::FlCertifier::Box box;
      for (int i = 0; i < 4; ++i) {
        const double r = std::pow(10.0, lw(rng)) * (i % 2 ? 10.0 : 1.0);
        box[i] = Interval(z0(i) - r, z0(i) + r);
      }
      const auto inv = c.cert->inverse(box);
      ASSERT_TRUE(inv.has_value());
      const Interval xi = c.cert->xi(box);
      ASSERT_TRUE(xi.is_finite());
      for (int j = 0; j < 5; ++j) {
        Vec4 z;
        for (int i = 0; i < 4; ++i) z(i) = box[i].mid() + 0.999 * u(rng) * (box[i].hi - box[i].lo) / 2;
        const Vec4 s = inverse_by_brent(c.plant, z);
        const Vec4 back = c.loop->fl_coordinates(s.data());
        ASSERT_LT((back - z).cwiseAbs().maxCoeff(), 1e-12) << "Brent preimage";
        for (int i = 0; i < 4; ++i) {
          const double tol = 1e-14 + 1e-12 * std::abs(s(i));
          ASSERT_GE(s(i), (*inv)[i].lo - tol) << "s" << i;
          ASSERT_LE(s(i), (*inv)[i].hi + tol) << "s" << i;
        }
        const double x = c.loop->saturation_argument(s.data());
        const double tol = 1e-10 * (std::abs(x) + 1.0);
        ASSERT_GE(x, xi.lo - tol);
        ASSERT_LE(x, xi.hi + tol);
        ASSERT_NEAR(c.cert->xi_point(z), x, tol) << "xi in zeta form vs the control law (10)";
        ++checked;
      }
    }
    EXPECT_EQ(checked, 1500);
  }
}

// The Lyapunov proof accepts P of (A−BK)ᵀP + P(A−BK) = −I and refuses P = I, for which
// MᵀI + IM = M + Mᵀ has the eigenvalue signs of an unstable quadratic form.
TEST(PmCertificate, LyapunovProofAcceptsLyapunovMatrixAndRefusesIdentity) {
  const PmCase c = pm_case(0.0, 1e-6);
  const Mat M = c.loop->closed_loop_matrix();
  const Mat P = lyapunov(M, Mat::Identity(4, 4));
  EXPECT_TRUE(validated::prove_lyapunov(c.cert->closed_loop(), P).has_value());
  const Eigen::SelfAdjointEigenSolver<Mat> es(M + M.transpose());
  ASSERT_GT(es.eigenvalues().maxCoeff(), 0.0);
  EXPECT_FALSE(validated::prove_lyapunov(c.cert->closed_loop(), Mat::Identity(4, 4)).has_value());
}

// Every invariant set through e1 contains the trajectory e^{Mt} e1, so ℓ reaches at least
// sup_t |ℓ e^{Mt} e1| on it: x̂ = αS / sup_t |ℓ e^{Mt} e1| bounds every linear certificate.
// The designed ellipsoid comes within 3 % of that bound (P of MᵀP + PM = −I: 25 % short).
TEST(PmCertificate, DesignedEllipsoidNearsTheTrajectoryBound) {
  for (double visc : {0.0, 0.025}) {
    const PmCase c = pm_case(visc, 1e-6);
    const Mat M = c.loop->closed_loop_matrix();
    const Vec l = c.cert->ell();
    const double S = c.cert->sat_limit();
    double sup = 0.0;
    for (int i = 0; i <= 4000; ++i) {
      const Vec4 z = (M * (i * 1e-3)).exp().col(0);
      sup = std::max(sup, std::abs(l.dot(z)));
    }
    const double bound = S / sup;
    const validated::OutputLimit out[1] = {{l, S}};
    const Mat P = validated::design_invariant_ellipsoid(M, Vec4(1, 0, 0, 0), out);
    ASSERT_NEAR(P(0, 0), 1.0, 1e-9);
    EXPECT_TRUE(validated::prove_lyapunov(c.cert->closed_loop(), P).has_value());
    const double x_design = S / std::sqrt(l.dot(P.ldlt().solve(l)));
    const Mat PI = lyapunov(M, Mat::Identity(4, 4));
    const double x_lyap = S / std::sqrt(PI(0, 0) * l.dot(PI.ldlt().solve(l)));
    EXPECT_LE(x_design, bound * (1 + 1e-3)) << "no invariant ellipsoid can do better";
    EXPECT_GE(x_design, 0.97 * bound);
    EXPECT_GT(x_design, x_lyap);
  }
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

// A level whose ellipsoid reaches beyond saturation at a known point is refused: at
// ζ* = sqrt(c) P⁻¹ℓ/|ℓ|_{P⁻¹} (where ℓζ is largest on E_c) the model's control law gives
// |ξ| > αS. The proven level itself passes.
TEST(PmCertificate, LevelWithSaturationInsideIsRefused) {
  const PmCase c = pm_case(0.025, 1e-6);
  const auto res = c.cert->certify_detail();
  ASSERT_TRUE(res.high.has_value());
  const auto& pr = *res.high;
  ASSERT_GT(pr.level, 0.0);
  EXPECT_TRUE(c.cert->prove_level(pr.cert, pr.level));
  const Vec l = c.cert->ell();
  const Vec Pl = pr.cert.P.ldlt().solve(l);
  for (double factor : {1.5, 4.0}) {
    const double cbad = factor * pr.level;
    const Vec4 zs = std::sqrt(cbad) * Pl / std::sqrt(l.dot(Pl));
    ASSERT_LE(zs.dot(pr.cert.P * zs), cbad * (1 + 1e-12));
    const Vec4 s = inverse_by_brent(c.plant, zs);
    ASSERT_GT(std::abs(c.loop->saturation_argument(s.data())), c.cert->sat_limit())
        << "the constructed point must saturate";
    validated::CoverResult cr;
    EXPECT_FALSE(c.cert->prove_level(pr.cert, cbad, &cr)) << "factor " << factor;
  }
}

// Certified ⊂ ROA' by simulation (find_roa, model defaults) for vacuum and soybean oil at
// β = 1e-6 and the README's β* = 3.16e-6; every x0 of a fixed-seed sample inside converges.
TEST(PmCertificate, CertifiedIntervalLiesInsideSimulatedRoa) {
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;  // tol 0.01 mm, scan 0.25 mm (pm_levitation defaults)
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double visc : {0.0, 0.025})
    for (double beta : {1e-6, 3.16e-6}) {
      const PmCase c = pm_case(visc, beta);
      const auto ci = c.loop->certified_interval();
      ASSERT_TRUE(ci.has_value());
      EXPECT_GT(ci->low, 0.3e-3);
      EXPECT_GT(ci->high, 0.3e-3);
      const RoaResult r = find_roa(*c.loop, integ, io, ro);
      EXPECT_LE(ci->low, r.low.boundary + ro.tol) << "visc " << visc << " beta " << beta;
      EXPECT_LE(ci->high, r.high.boundary + ro.tol) << "visc " << visc << " beta " << beta;
      for (int k = 0; k < 12; ++k) {
        const double x0 = -ci->low + u(rng) * (ci->low + ci->high);
        EXPECT_EQ(integ.run_displacement(*c.loop, x0, io).outcome, Outcome::converged)
            << "x0 = " << x0;
      }
      for (double x0 : {-ci->low, ci->high})
        EXPECT_EQ(integ.run_displacement(*c.loop, x0, io).outcome, Outcome::converged);
    }
}

// The certified share of ROA′ on three Fig. 5 points at their optimised β (the measured
// table of docs/certificates.md, scripts/certified_shares.py). Source: the simulated
// boundary (find_roa, pm_levitation defaults, undecided runs extended); tolerance 0.02 of
// the share below the measured value, and never beyond ROA′ + tol. Light medium: over a
// third per side from the ellipsoid; olive oil at S = 200 mm/s: the validated-integration
// extension proves over half of x_L (0.313 → 0.530 measured); corn syrup: about 1 %.
TEST(PmCertificate, CertifiedShareOfSimulatedRoaAsMeasured) {
  struct Case {
    const char* medium;
    double slew, beta, min_low, min_high;
    long extend;  // validated steps per side (0: the ellipsoid alone)
  };
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;
  ro.extend_undecided = true;
  for (const Case& k : {Case{"vacuum", 81.62e-3, 3.16e-6, 0.37, 0.355, 0},
                        Case{"olive_oil", 200e-3, 1.55e-6, 0.51, 0.09, 400000},
                        Case{"corn_syrup", 81.62e-3, 1.05e-9, 0.005, 0.005, 0}}) {
    ParamValues v = roasweep::testing::pm_params();
    v.set_text("medium", k.medium);
    v.set_number("slew_rate", k.slew);
    const auto loop = roasweep::testing::pm_system(v)->close(k.beta);
    const auto ci = k.extend > 0 ? loop->certified_interval_extended(k.extend) : loop->certified_interval();
    ASSERT_TRUE(ci) << k.medium;
    const RoaResult r = find_roa(*loop, integ, io, ro);
    EXPECT_GE(ci->low / r.low.boundary, k.min_low) << k.medium << ": " << ci->low << " of " << r.low.boundary;
    EXPECT_GE(ci->high / r.high.boundary, k.min_high) << k.medium << ": " << ci->high << " of " << r.high.boundary;
    EXPECT_LE(ci->low, r.low.boundary + ro.tol) << k.medium;
    EXPECT_LE(ci->high, r.high.boundary + ro.tol) << k.medium;
  }
}

// Computed once (std::call_once), the same bits from any thread; none for the printed sign
// of (10), whose loop is not exactly linear.
TEST(PmCertificate, DeterministicCachedAndAbsentForPrintedSign) {
  const PmCase c = pm_case(0.0, 1e-6);
  std::optional<CertifiedInterval> a, b;
  std::thread t1([&] { a = c.loop->certified_interval(); });
  std::thread t2([&] { b = c.loop->certified_interval(); });
  t1.join();
  t2.join();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->low, b->low);
  EXPECT_EQ(a->high, b->high);
  const auto fresh = pm::FlCertifier(c.plant, c.K).certify();
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->low, a->low);
  EXPECT_EQ(fresh->high, a->high);
  EXPECT_FALSE(a->proof.empty());
  const pm::PmClosedLoop printed(c.plant, c.K, true);
  EXPECT_FALSE(printed.certified_interval().has_value());
}

// The level searches end a cover once a narrow failing slab has an end at which the bound
// exceeds αS at every depth: the same certified bits as the exhaustive covers (every
// proven level the same), with fewer slabs tested where covers fail deep (corn syrup; the
// media's viscosities of data/media.csv).
TEST(PmCertificate, EarlyRefutationKeepsEveryCertifiedBit) {
  long fast_tested = 0, full_tested = 0;
  for (const auto& [mu, beta] : {std::pair{0.0, 1e-6}, {0.025, 1e-6}, {0.056, 1e-5}, {1.3806, 1e-6},
                                 {1.3806, 1e-9}, {0.0035, 1e-7}}) {
    const PmCase c = pm_case(mu, beta);
    pm::FlCertifier full(c.plant, c.K);
    full.set_exhaustive(true);
    const auto a = c.cert->certify_detail(), b = full.certify_detail();
    ASSERT_TRUE(a.low && a.high && b.low && b.high) << mu;
    EXPECT_EQ(a.low->low, b.low->low) << mu << " " << beta;
    EXPECT_EQ(a.high->high, b.high->high) << mu << " " << beta;
    EXPECT_EQ(a.low->level, b.low->level) << mu << " " << beta;
    EXPECT_EQ(a.high->level, b.high->level) << mu << " " << beta;
    EXPECT_EQ(a.low->boxes, b.low->boxes) << mu << " " << beta;
    EXPECT_EQ(a.low->proofs, b.low->proofs) << mu << " " << beta;
    EXPECT_LE(a.low->tested, b.low->tested) << mu << " " << beta;
    if (mu == 1.3806 && beta == 1e-6) {
      fast_tested = a.low->tested;
      full_tested = b.low->tested;
    }
  }
  EXPECT_LT(2 * fast_tested, full_tested);  // measured: 2386 against 4920 slabs
}

// ------------------------------------------------------------------ other models --

namespace {

std::unique_ptr<System> model_system(const std::string& name, const std::map<std::string, double>& num,
                                     const std::map<std::string, std::string>& text = {}) {
  static FileDataSource data;
  const ModelSpec& spec = find_model(name);
  ParamValues v = default_params(spec);
  for (const auto& [k, x] : num) v.set_number(k, x * spec.find(k)->si_per_unit);
  for (const auto& [k, t] : text) v.set_text(k, t);
  return spec.build(v, data);
}

// Certified ⊂ ROA' (find_roa with the model's default search) and a fixed-seed sample of
// x0 inside converges, for any model loop.
void expect_certified_inside_roa(const ClosedLoop& loop, const ModelSpec& spec, double min_mm) {
  const auto ci = loop.certified_interval();
  ASSERT_TRUE(ci.has_value());
  EXPECT_GT(std::min(ci->low, ci->high), min_mm * 1e-3) << ci->proof;
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;
  ro.tol = spec.default_tol;
  ro.scan_step = spec.default_scan_step;
  ro.scan_max = spec.default_scan_max;
  const RoaResult r = find_roa(loop, integ, io, ro);
  EXPECT_LE(ci->low, r.low.boundary + ro.tol);
  EXPECT_LE(ci->high, r.high.boundary + ro.tol);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 10; ++k) {
    const double x0 = -ci->low + u(rng) * (ci->low + ci->high);
    EXPECT_EQ(integ.run_displacement(loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
  }
}

}  // namespace

// f of (25) and its derivatives over intervals contain f_derivs' point values.
TEST(Ce152Certificate, CoilFunctionEnclosesPointValues) {
  const ce152::Params p;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> mid(-6e-3, 0.0), lw(-8.0, -3.5), u(0.001, 0.999);
  for (int k = 0; k < 2000; ++k) {
    const double m = mid(rng), h = std::pow(10.0, lw(rng));
    const Interval X(m - h, m + h);
    Interval enc[3];
    ce152::f_interval(p, X, enc);
    const double x = X.lo + u(rng) * (X.hi - X.lo);
    double f[4];
    ce152::f_derivs(x, p.coil_length_m, p.coil_radius_m, f);
    for (int d = 0; d < 3; ++d) {
      const double tol = 1e-12 * (std::abs(f[d]) + 1e-12);
      ASSERT_GE(f[d], enc[d].lo - tol) << d;
      ASSERT_LE(f[d], enc[d].hi + tol) << d;
    }
  }
}

// The FL control over a ζ-box contains the loop's own control(s) (its control law) at random
// states whose FL coordinates (fl_coordinates) lie in the box.
TEST(Ce152Certificate, ControlEnclosesTheFlLawAtRandomStates) {
  const auto sys = model_system("ce152", {}, {{"controller", "fl"}});
  const auto loop = sys->close(3.16e-3);
  const auto& fl = dynamic_cast<const ce152::FlLqrLoop&>(*loop);
  const ce152::FlCertifier cert(fl.plant(), fl.gains(), fl.current_floor());
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> dx(-1.5e-3, 1.5e-3), dv(-0.05, 0.05), di(-0.1, 0.1),
      u(-1.0, 1.0);
  const double xe = fl.plant().p.set_point_m, ie = fl.plant().i_e;
  for (int k = 0; k < 500; ++k) {
    const double s[3] = {xe + dx(rng), dv(rng), ie + di(rng)};
    const ce152::Vec3 z = fl.fl_coordinates(s);
    ce152::FlCertifier::Box box;
    const double r[3] = {2e-6, 1e-4, 1e-6};
    for (int i = 0; i < 3; ++i) box[i] = Interval(z(i) - r[i], z(i) + r[i]);
    const Interval U = cert.control(box);
    const auto inv = cert.inverse(box);
    ASSERT_TRUE(U.is_finite() && inv.has_value());
    const double uu = fl.control(s);
    EXPECT_GE(uu, U.lo - 1e-12);
    EXPECT_LE(uu, U.hi + 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE((*inv)[i].contains(s[i])) << i;
  }
}

// ce152 with controller fl (exact FL): certified ⊂ ROA', with and without amplifier limits.
TEST(Ce152Certificate, CertifiedIntervalLiesInsideSimulatedRoa) {
  const ModelSpec& spec = find_model("ce152");
  for (double rho : {1e-6, 3.16e-3}) {
    const auto sys = model_system("ce152", {}, {{"controller", "fl"}});
    expect_certified_inside_roa(*sys->close(rho), spec, 0.3);
  }
  const auto lim = model_system("ce152", {{"u_min", 0.0}, {"u_max", 3.0}}, {{"controller", "fl"}});
  expect_certified_inside_roa(*lim->close(3.16e-3), spec, 0.3);
  // plain LQR on the nonlinear plant: the annulus certificate (models/ce152_lqr_certificate.cpp)
  expect_certified_inside_roa(*model_system("ce152", {})->close(1e-6), spec, 0.009);
}

// em1d / em2d (lead compensator on the nonlinear plant): the annulus certificate is small
// but real: inside ROA' and larger than the converged set alone.
TEST(EmCertificate, CertifiedIntervalLiesInsideSimulatedRoa) {
  for (const char* name : {"em1d", "em2d-vertical", "em2d-horizontal"}) {
    const auto sys = model_system(name, {});
    const auto loop = sys->close(0.0);
    expect_certified_inside_roa(*loop, find_model(name), 0.004);
  }
  const auto lim = model_system("em1d", {{"v_min", 0.0}, {"v_max", 12.0}});
  expect_certified_inside_roa(*lim->close(0.0), find_model("em1d"), 0.004);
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

// The escape thresholds w_S, w_g (certified_force_below) are proven: F_m/m < c at every w
// of a fine grid beyond them (the model's own force), and the threshold is refused for a
// level c above the largest force beyond w (nothing to certify there: +inf).
TEST(PmCertificate, EscapeThresholdIsProvenAndRefusedWhenImpossible) {
  const pm::Plant plant = pm_plant();
  const auto& mag = *plant.magnet;
  const double g = plant.p.g_m_per_s2;
  const double w = pm::certified_force_below(mag, g, plant.d);
  ASSERT_TRUE(std::isfinite(w));
  for (double x = w; x < mag.w_max(); x += 1e-5) ASSERT_LT(mag.accel(x), g) << x;
  // c ≤ 0: no force is below it (F_m > 0), never certified
  EXPECT_FALSE(std::isfinite(pm::certified_force_below(mag, 0.0, plant.d)));
  EXPECT_FALSE(std::isfinite(pm::certified_force_below(mag, -1.0, plant.d)));
}

// The em converged sets are proven (prove_converged_set) and a level far beyond the valid
// range is refused; an unstable lead (its gain's sign flipped) has no converged set at all.
TEST(EmCertificate, ConvergedSetIsProvenAndLargeLevelsAreRefused) {
  for (const char* name : {"em1d", "em2d-vertical", "em2d-horizontal"}) {
    const auto sys = model_system(name, {});
    const auto loop = sys->close(0.0);
    const auto* lead = dynamic_cast<const em::LeadLoop*>(loop.get());
    ASSERT_NE(lead, nullptr);
    const double c = lead->lyapunov_level();
    ASSERT_GT(c, 0.0) << name;
    EXPECT_TRUE(lead->prove_converged_set(c)) << name;
    EXPECT_FALSE(lead->prove_converged_set(1e6 * c)) << name;
    EXPECT_NE(lead->describe_convergence().find("proven"), std::string::npos);
  }
  // the lead with its gain's sign flipped destabilises em1d: no converged set, no interval
  const ModelSpec& spec = find_model("em1d");
  const auto sys = model_system("em1d", {});
  const auto nominal = sys->close(0.0);
  const auto* lead = dynamic_cast<const em::LeadLoop*>(nominal.get());
  ASSERT_NE(lead, nullptr);
  em::Lead bad = params_from<em::Lead>(spec.params, default_params(spec));
  bad.gain_v_per_m = -bad.gain_v_per_m;
  const em::LeadLoop unstable(lead->plant(), bad, em::Drive{});
  EXPECT_LE(unstable.lyapunov_level(), 0.0);
  EXPECT_FALSE(unstable.certified_interval().has_value());
}

// A gain that does not stabilise the FL loop (K = 0: the open loop, a′(0) > 0, is unstable;
// K with the sign of its position gain flipped) is refused by the pm prover: no Lyapunov
// matrix can be proven, so no certified interval.
TEST(PmCertificate, NonStabilisingGainIsRefused) {
  const PmCase c = pm_case(0.0, 1e-6);
  EXPECT_FALSE(pm::FlCertifier(c.plant, RowVec4::Zero()).certify().has_value());
  RowVec4 K = c.K;
  K(0) = -K(0);
  EXPECT_FALSE(pm::FlCertifier(c.plant, K).certify().has_value());
  EXPECT_TRUE(pm::FlCertifier(c.plant, c.K).certify().has_value());
}

// Validated integration of the saturated loop extends the corn-syrup certificate beyond the
// ellipsoid (β = 1e-6: there ROA′ is mostly saturated recovery), and what it proves
// converges in simulation: the extended end points and interior points (source: the
// Integrator, 10 s horizon, extended when undecided). A piece beyond ROA′ is never proven:
// the extended bounds stay inside the simulated ROA′.
TEST(PmCertificate, ValidatedIntegrationExtendsAndItsPointsConverge) {
  const PmCase c = pm_case(1.3806, 1e-6);
  const auto base = c.cert->certify();
  ASSERT_TRUE(base);
  pm::FlCertifier::ExtendOptions eo;
  eo.max_steps = 20000;
  const auto ext = c.cert->certify_extended(eo);
  ASSERT_TRUE(ext);
  EXPECT_GT(ext->high, base->high * 1.05) << ext->proof;
  EXPECT_GT(ext->low, base->low * 1.05) << ext->proof;
  EXPECT_NE(ext->proof.find("validated integration"), std::string::npos);
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;
  ro.extend_undecided = true;
  const RoaResult r = find_roa(*c.loop, integ, io, ro);
  EXPECT_LE(ext->low, r.low.boundary + ro.tol);
  EXPECT_LE(ext->high, r.high.boundary + ro.tol);
  for (double x0 : {-ext->low, -0.5 * (ext->low + base->low), 0.5 * (ext->high + base->high), ext->high})
    EXPECT_EQ(integ.run_displacement(*c.loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
  // the cached loop entry point gives the same interval for the same budget
  const auto viaLoop = c.loop->certified_interval_extended(20000);
  ASSERT_TRUE(viaLoop);
  EXPECT_EQ(viaLoop->high, ext->high);
}

// em1d: the extension by validated integration keeps what it proves inside ROA′ and its
// end points converge in simulation (the Integrator); never smaller than the base interval.
TEST(EmCertificate, ValidatedIntegrationExtensionConvergesInSimulation) {
  const auto sys = model_system("em1d", {{"v_min", 0.0}, {"v_max", 12.0}});
  const auto loop = sys->close(0.0);
  const auto base = loop->certified_interval();
  ASSERT_TRUE(base);
  const auto ext = loop->certified_interval_extended(20000);
  ASSERT_TRUE(ext);
  EXPECT_GE(ext->low, base->low);
  EXPECT_GE(ext->high, base->high);
  Integrator integ;
  IntegratorOptions io;
  for (double x0 : {-ext->low, ext->high})
    EXPECT_EQ(integ.run_displacement(*loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0 << " " << ext->proof;
}
