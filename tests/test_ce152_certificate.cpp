// The plain-LQR ce152 loop's proofs (models/ce152_lqr_certificate.cpp): the converged set
// proven in interval arithmetic, the certified inner interval of ROA' (norm bound and cover
// of directions) checked against simulation and against dense sampling of V̇ with the
// model's own right-hand side (seed 003, (26a)–(26c)).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/integrator.h"
#include "models/ce152.h"

using namespace roasweep;
using namespace roasweep::ce152;

namespace {

LqrLoop loop_at(double rho, double drag = 0.0) {
  Params p;
  p.drag_kg_per_m = drag;
  const Plant pl = make_plant(p);
  return LqrLoop(pl, lqr_gain(pl, rho));
}

// The largest V̇ (the loop's rhs, floating point) over `n` random states with
// lo ≤ V ≤ hi, V the loop's Lyapunov function: the states are scaled along random
// directions (in the coordinates (1 mm, 0.1 m/s, 0.1 A)) to a V drawn between lo and hi.
double max_vdot_on_annulus(const LqrLoop& loop, double lo, double hi, int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 1.0);
  double e[3], worst = -INFINITY;
  loop.equilibrium_state(e);
  const double sc[3] = {1e-3, 1e-1, 1e-1};
  for (int k = 0; k < n; ++k) {
    double d[3], s[3];
    for (int i = 0; i < 3; ++i) d[i] = u(gen) * sc[i], s[i] = e[i] + d[i];
    const double v1 = loop.lyapunov_value(s);  // V is quadratic: V(e + t d) = t² v1
    const double target = lo + (hi - lo) * w(gen);
    const double t = std::sqrt(target / v1);
    for (int i = 0; i < 3; ++i) s[i] = e[i] + t * d[i];
    worst = std::max(worst, loop.lyapunov_derivative(s));
  }
  return worst;
}

}  // namespace

// The converged-set level is proven (the equilibrium enclosed, V about it decreasing, inside
// the device range with i > 0), and larger levels are refused: ×16 of the default level,
// and a level whose ellipsoid reaches the coil (x = 0) or the pad.
TEST(Ce152LqrCertificate, ConvergedSetProvenAndLargerLevelsRefused) {
  for (double rho : {1e-6, 3.16e-3})
    for (double drag : {0.0, 0.02}) {
      const LqrLoop loop = loop_at(rho, drag);
      const double c = loop.lyapunov_level();
      ASSERT_GT(c, 0.0) << rho;
      EXPECT_TRUE(loop.prove_converged_set(c)) << rho << " " << drag;
      EXPECT_FALSE(loop.prove_converged_set(16.0 * c)) << rho << " " << drag;
      EXPECT_FALSE(loop.prove_converged_set(1e6 * c)) << rho << " " << drag;
      EXPECT_FALSE(loop.prove_converged_set(-c));
      EXPECT_FALSE(loop.prove_converged_set(INFINITY));
    }
}

// With amplifier limits u_e ± 1 mV (tight enough to set the level) the converged set keeps
// the drive unsaturated: sampled on the boundary of {V ≤ c} the linear control u_e − Kδ stays
// within the limits, and a level at which sampling finds it outside is refused, though the
// same level is proven without limits (so the drive condition refuses it).
TEST(Ce152LqrCertificate, ConvergedSetKeepsDriveUnsaturated) {
  Params p;
  const Plant free_pl = make_plant(p);
  p.u_min_v = free_pl.u_e - 1e-3;
  p.u_max_v = free_pl.u_e + 1e-3;
  const Plant pl = make_plant(p);
  const LqrLoop loop(pl, lqr_gain(pl, 1e-6));
  const LqrLoop free_loop(free_pl, lqr_gain(free_pl, 1e-6));
  EXPECT_LT(loop.lyapunov_level(), 0.5 * free_loop.lyapunov_level());
  const double c = loop.lyapunov_level();
  ASSERT_GT(c, 0.0);
  EXPECT_TRUE(loop.prove_converged_set(c));
  const RowVec3 K = loop.gains();
  double e[3];
  loop.equilibrium_state(e);
  // the largest |u − u_e| over 2000 sampled boundary points of {V ≤ level}
  auto max_du = [&](double level) {
    std::mt19937 gen(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double sc[3] = {1e-3, 1e-1, 1e-1};
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      double d[3], s[3];
      for (int i = 0; i < 3; ++i) d[i] = u(gen) * sc[i], s[i] = e[i] + d[i];
      const double t = std::sqrt(level / loop.lyapunov_value(s));
      worst = std::max(worst, std::abs(t * (K(0) * d[0] + K(1) * d[1] + K(2) * d[2])));
    }
    return worst;
  };
  const double margin = std::min(p.u_max_v - pl.u_e, pl.u_e - p.u_min_v);
  EXPECT_LT(max_du(c), margin);
  double bad = c;
  while (max_du(bad) < margin) bad *= 1.25;
  EXPECT_FALSE(loop.prove_converged_set(bad)) << bad / c;
  ASSERT_LT(bad, free_loop.lyapunov_level());
  EXPECT_TRUE(free_loop.prove_converged_set(bad));
  std::printf("ce152 lqr, u_e +- 1 mV: level %.4g (free %.4g), sampled |du| %.2e V of %.2e V\n", c,
              free_loop.lyapunov_level(), max_du(c), margin);
}

// The certified interval exists, is symmetric, inside the device range, its ends and
// interior points converge in simulation, and it grows with the softer gain of rho = 3.16e-3.
TEST(Ce152LqrCertificate, CertifiedEndsConverge) {
  Integrator integ;
  IntegratorOptions io;
  double prev = 0.0;
  for (double rho : {1e-6, 3.16e-3}) {
    const LqrLoop loop = loop_at(rho);
    const auto ci = loop.certified_interval();
    ASSERT_TRUE(ci) << rho;
    ASSERT_GT(ci->low, 0.0) << ci->proof;
    EXPECT_EQ(ci->low, ci->high);
    EXPECT_LT(ci->high, 2.85e-3);  // x_e = −2.85 mm: the coil and the pad
    EXPECT_GE(ci->level_low, loop.lyapunov_level());
    for (double f : {-1.0, -0.5, 0.3, 1.0}) {
      const double d = f * (f < 0 ? ci->low : ci->high);
      const RunResult r = integ.run_displacement(loop, d, io);
      EXPECT_EQ(r.outcome, Outcome::converged) << rho << " d = " << d;
      EXPECT_FALSE(r.left_valid_range);
    }
    EXPECT_GT(ci->high, prev);
    prev = ci->high;
    std::printf("ce152 lqr rho = %g: certified [-%.3f, %.3f] mm, level %.4g (converged set %.4g)\n", rho,
                ci->low * 1e3, ci->high * 1e3, ci->level_low, loop.lyapunov_level());
  }
}

// Dense sampling of V̇ with the loop's own rhs on the proven annulus {level ≤ V ≤ c} never
// finds V̇ ≥ 0 (an independent check of the proof); the cover of directions proves at
// least as much as the norm bound, and the same sampling holds on its annulus.
TEST(Ce152LqrCertificate, SamplingNeverContradictsTheProof) {
  for (double rho : {1e-6, 3.16e-3}) {
    const LqrLoop loop = loop_at(rho);
    const auto ci = loop.certified_interval();
    ASSERT_TRUE(ci && ci->level_low > 0);
    EXPECT_LT(max_vdot_on_annulus(loop, loop.lyapunov_level(), ci->level_low, 4000, 7), 0.0) << rho;
    const auto cc = loop.certified_interval_cover(0);
    ASSERT_TRUE(cc && cc->level_low > 0);
    EXPECT_GE(cc->high, ci->high);
    EXPECT_LT(max_vdot_on_annulus(loop, loop.lyapunov_level(), cc->level_low, 4000, 8), 0.0) << rho;
    std::printf("ce152 lqr rho = %g: cover certified [-%.3f, %.3f] mm (%s)\n", rho, cc->low * 1e3,
                cc->high * 1e3, cc->proof.c_str());
  }
}

// Refusals: a level far beyond the certified one (E_c past the coil), a level where sampling
// finds V̇ > 0, and a non-stabilising gain (no converged set, no interval).
TEST(Ce152LqrCertificate, RefusesOverlargeLevelsAndUnstableGains) {
  const LqrLoop loop = loop_at(1e-6);
  const auto ci = loop.certified_interval();
  ASSERT_TRUE(ci && ci->level_low > 0);
  EXPECT_TRUE(loop.prove_certified_level(ci->level_low, false));
  EXPECT_FALSE(loop.prove_certified_level(1e4 * ci->level_low, false));
  EXPECT_FALSE(loop.prove_certified_level(1e4 * ci->level_low, true));
  // the smallest level (of a ×1.25 ladder) at which sampling finds V̇ ≥ 0 must be refused
  double bad = ci->level_low;
  while (max_vdot_on_annulus(loop, bad, bad, 2000, 9) < 0 && bad < 1e8 * ci->level_low) bad *= 1.25;
  EXPECT_FALSE(loop.prove_certified_level(bad, true)) << bad;
  EXPECT_FALSE(loop.prove_certified_level(bad, false)) << bad;
  Params p;
  const Plant pl = make_plant(p);
  RowVec3 K = lqr_gain(pl, 1e-6);
  K(0) = -K(0);  // positive position feedback: A − BK has an unstable eigenvalue
  const LqrLoop bad_loop(pl, K);
  EXPECT_LE(bad_loop.lyapunov_level(), 0.0);
  EXPECT_FALSE(bad_loop.prove_converged_set(1e-6));
  EXPECT_FALSE(bad_loop.certified_interval());
  EXPECT_FALSE(bad_loop.certified_interval_cover(0));
}
