// The em models' cover proofs (models/em_lead_certificate.h): the converged set proven by the
// cover of directions (LeadLoop::prove_converged_set_cover) and the drive's dead zone in the
// cover's remainder, checked against floating-point samples of V̇ on the model's own
// right-hand side (saturated drive) and the exact dead zone on a grid.
#include "models/em_lead.h"
#include "models/em_lead_certificate.h"
#include "models/registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_certified_support.h"
#include "test_support.h"

using namespace roasweep;

namespace {

const em::LeadLoop& lead_of(const ClosedLoop& loop) { return dynamic_cast<const em::LeadLoop&>(loop); }

// The point z = √c y of rays y (V(y) = 1) in physical units.
void state_at(const em::LeadLoop& L, const Vec4& z, double* s) {
  double eq[4];
  L.equilibrium_state(eq);
  for (int k = 0; k < 4; ++k) s[k] = eq[k] + z(k) * L.lyapunov_scale()(k);
}

// The smallest level c ≥ c0 on `rays` fixed-seed rays where V̇ ≥ 0 first (steps of 5 % in c,
// floating point, the model's saturated right-hand side): no proof can pass it.
double sampled_vdot_level(const em::LeadLoop& L, double c0, int rays) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  double best = INFINITY;
  for (int r = 0; r < rays; ++r) {
    Vec4 y(n01(rng), n01(rng), n01(rng), n01(rng));
    y /= std::sqrt(y.dot(L.lyapunov_matrix() * y));
    for (double c = c0; c < best; c *= 1.05) {
      double s[4];
      state_at(L, std::sqrt(c) * y, s);
      if (!(L.lyapunov_derivative(s) < 0)) {
        best = c;
        break;
      }
    }
  }
  return best;
}

}  // namespace

// em1d's converged set by the cover: a level 1/4 of the smallest sampled level with V̇ ≥ 0
// is proven (the norm bound's level is 1/3,600 of it: measured), the sampled level itself and
// anything below the norm bound's level are refused.
TEST(EmConvergedCover, ProvesMostOfTheSampledLevelAndRefusesBeyondIt) {
  const auto sys = model_system("em1d", {});
  const auto loop = sys->close(0.0);
  const em::LeadLoop& L = lead_of(*loop);
  const double e0 = L.norm_level();
  ASSERT_GT(e0, 0.0);
  EXPECT_EQ(L.lyapunov_level(), e0);  // the simulation's level: the norm bound's
  const double cs = sampled_vdot_level(L, e0, 200);
  ASSERT_TRUE(std::isfinite(cs));
  EXPECT_GT(cs, 100.0 * e0);
  EXPECT_TRUE(L.prove_converged_set_cover(0.25 * cs)) << cs / e0;
  EXPECT_FALSE(L.prove_converged_set_cover(cs)) << cs / e0;
  EXPECT_FALSE(L.prove_converged_set_cover(0.5 * e0));
  EXPECT_FALSE(L.prove_converged_set_cover(INFINITY));
  EXPECT_FALSE(L.prove_converged_set_cover(NAN));
}

// The dead zone's enclosure (LevelProver::dead_zone) contains dz(t a)/t on a grid of (a, t)
// in each box, dz(w) = w − clamp(w, v_min − v_e, v_max − v_e) computed directly, and is
// exactly 0 where |t a| stays inside the margins.
TEST(EmConvergedCover, DeadZoneEnclosureContainsTheExactDeadZone) {
  const auto sys = model_system("em1d", {{"v_min", 0.0}, {"v_max", 12.0}});
  const auto loop = sys->close(0.0);
  const em::LeadLoop& L = lead_of(*loop);
  const em::Plant& P = L.plant();
  const ModelSpec& spec = find_model("em1d");
  ParamValues v = default_params(spec);
  const em::Lead lead = params_from<em::Lead>(spec.params, v);
  const em::Drive drive{0.0, 12.0};
  em::proof::LevelProver prove(L, lead, drive, P.a3 < 0 ? -1.0 : 1.0, L.lyapunov_scale(), L.lyapunov_matrix(),
                               L.norm_level(), true);
  const double mlo = P.v_e - drive.v_min_v, mhi = drive.v_max_v - P.v_e;
  auto dz_over_t = [&](double a, double t) {
    const double w = t * a;
    return (w - std::clamp(w, -mlo, mhi)) / t;
  };
  int boxes = 0, nonzero = 0;
  for (double a0 : {-300.0, -40.0, -3.0, 0.5, 20.0, 200.0})
    for (double t0 : {1e-3, 0.02, 0.1, 0.5}) {
      const Interval A(a0, a0 + 0.3 * std::abs(a0)), T(t0, 1.7 * t0);
      const Interval g = prove.dead_zone(A, T);
      ++boxes;
      for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j) {
          const double a = A.lo + (A.hi - A.lo) * i / 20, t = T.lo + (T.hi - T.lo) * j / 20;
          const double d = dz_over_t(a, t);
          nonzero += d != 0.0;
          EXPECT_TRUE(g.contains(d)) << a << " " << t << " " << d << " [" << g.lo << ", " << g.hi << "]";
        }
      if (std::max(std::abs(A.lo), std::abs(A.hi)) * T.hi < std::min(mlo, mhi)) {
        EXPECT_EQ(g.lo, 0.0);
        EXPECT_EQ(g.hi, 0.0);
      }
    }
  EXPECT_EQ(boxes, 24);
  EXPECT_GT(nonzero, 1000);  // the grid reaches both saturations
}

// A drive whose upper limit lies 0.1 V above v_e saturates on most of the ellipsoids: the
// cover proves a level where the linear drive voltage provably leaves the limits on E_c
// (before the dead zone was in the remainder such a level was refused), V̇ < 0 holds at
// sampled points of that level's annulus, and a run from its boundary on the line converges.
TEST(EmConvergedCover, ProvesLevelsOnWhichTheDriveSaturates) {
  const auto sys = model_system("em1d", {{"v_min", 0.0}, {"v_max", 1.31109}});
  const auto loop = sys->close(0.0);
  const em::LeadLoop& L = lead_of(*loop);
  const em::Plant& P = L.plant();
  const ModelSpec& spec = find_model("em1d");
  const em::Lead lead = params_from<em::Lead>(spec.params, default_params(spec));
  // the linear drive voltage's deviation ℓ·z (z scaled) and its largest value on E_c: √(c ℓ P⁻¹ ℓᵀ)
  const double sg = P.a3 < 0 ? -1.0 : 1.0;
  const Vec4 sc = L.lyapunov_scale();
  Vec4 ell(-sg * lead.gain_v_per_m * sc(0), 0, 0, -sg * lead.gain_v_per_m * (lead.zero_per_s - lead.pole_per_s) * sc(3));
  const double spread = ell.dot(L.lyapunov_matrix().inverse() * ell);
  const double margin = 1.31109 - P.v_e;
  const double c_drive = margin * margin / spread;  // beyond: E_c holds saturated states
  const double c = 4.0 * c_drive;
  ASSERT_GT(c, L.norm_level());
  EXPECT_TRUE(L.prove_converged_set_cover(c)) << c / c_drive;
  EXPECT_TRUE(L.prove_certified_level(c));
  // sampled annulus points: V̇ < 0, some of them saturated
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  int saturated = 0;
  for (int r = 0; r < 2000; ++r) {
    Vec4 y(n01(rng), n01(rng), n01(rng), n01(rng));
    y /= std::sqrt(y.dot(L.lyapunov_matrix() * y));
    double s[4];
    state_at(L, std::sqrt(c) * y, s);
    EXPECT_LT(L.lyapunov_derivative(s), 0.0);
    saturated += L.voltage(s) == 1.31109;
  }
  EXPECT_GT(saturated, 100);
  const double d = sc(0) * std::sqrt(c / L.lyapunov_matrix()(0, 0));
  Integrator integ;
  IntegratorOptions io;
  for (double x0 : {-d, d}) EXPECT_EQ(integ.run_displacement(*loop, x0, io).outcome, Outcome::converged) << x0;
}
