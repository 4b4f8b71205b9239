// The certified inner ROA' interval of seed 000 (models/pm_certificate.h). Sources of the
// expected values: the model's own floating-point code paths (the dual-number derivatives of
// MagnetModel, fl_coordinates (9), saturation_argument via the control law (10)) for every
// enclosure; a Brent root of a(q) = a′(0)(x − ỹ) for Φ⁻¹; the matrix exponential of A − BK for
// the best linear bound of any invariant set; simulation (find_roa, the Integrator) for the
// certified interval lying inside ROA'.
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
  ASSERT_GT(symmetric_eigenvalues(Mat(M + M.transpose())).maxCoeff(), 0.0);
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
      const Vec4 z = expm(Mat4(M * (i * 1e-3))).col(0);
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
// exceeds αS at every depth, and start each cover where the previous proven one was
// tightest: the same certified bits as the exhaustive covers tested left to right (every
// proven level and proven cover the same), with fewer slabs tested where covers fail deep
// (corn syrup; the media's viscosities of data/media.csv).
TEST(PmCertificate, EarlyRefutationKeepsEveryCertifiedBit) {
  long fast_tested = 0, plain_tested = 0, full_tested = 0, sum_fast = 0, sum_plain = 0;
  for (const auto& [mu, beta] : {std::pair{0.0, 1e-6}, {0.025, 1e-6}, {0.056, 1e-5}, {1.3806, 1e-6},
                                 {1.3806, 1e-9}, {0.0035, 1e-7}}) {
    const PmCase c = pm_case(mu, beta);
    pm::FlCertifier plain(c.plant, c.K), full(c.plant, c.K);
    plain.set_focus(false);
    full.set_focus(false);
    full.set_exhaustive(true);
    const auto a = c.cert->certify_detail(), p = plain.certify_detail(), b = full.certify_detail();
    ASSERT_TRUE(a.low && a.high && p.low && p.high && b.low && b.high) << mu;
    for (const auto* x : {&a, &p}) {
      EXPECT_EQ(x->low->low, b.low->low) << mu << " " << beta;
      EXPECT_EQ(x->high->high, b.high->high) << mu << " " << beta;
      EXPECT_EQ(x->low->level, b.low->level) << mu << " " << beta;
      EXPECT_EQ(x->high->level, b.high->level) << mu << " " << beta;
      EXPECT_EQ(x->low->boxes, b.low->boxes) << mu << " " << beta;
      EXPECT_EQ(x->high->boxes, b.high->boxes) << mu << " " << beta;
      EXPECT_EQ(x->low->proofs, b.low->proofs) << mu << " " << beta;
    }
    EXPECT_LE(p.low->tested, b.low->tested) << mu << " " << beta;
    sum_fast += a.low->tested;
    sum_plain += p.low->tested;
    if (mu == 1.3806 && beta == 1e-6) {
      fast_tested = a.low->tested;
      plain_tested = p.low->tested;
      full_tested = b.low->tested;
    }
  }
  EXPECT_LT(2 * plain_tested, full_tested);  // measured: 2386 against 4920 slabs
  EXPECT_LT(3 * fast_tested, 2 * plain_tested);  // measured: 1293 against 2386
  EXPECT_LT(sum_fast, sum_plain);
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
