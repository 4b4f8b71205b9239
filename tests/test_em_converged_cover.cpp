// The em models' cover proofs (models/em_lead_certificate.h): the converged set proven by the
// cover of directions (LeadLoop::prove_converged_set_cover), checked against floating-point
// samples of V̇ on the model's own right-hand side.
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
