// The invariant ellipsoid of seed 000's SATURATED loop (models/pm_certificate_sat.cpp): the
// Hu-Lin sector proof in outward-rounded intervals. Sources: simulation (the Integrator,
// 10 s horizon) for the claim that runs from the proven part of the line converge; the
// proof's own conditions for the refusals (a sector row whose band |Hζ| ≤ αS E_c leaves,
// a row that does not stabilise the saturated vertex, a level beyond the proven one).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/integrator.h"
#include "engine/outcome.h"
#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

namespace {

struct SatCase {
  pm::Plant plant;
  RowVec4 K;
};

SatCase sat_case(double viscosity, double beta) {
  pm::Params p;
  p.viscosity_pa_s = viscosity;
  SatCase c{pm_plant(p), RowVec4::Zero()};
  c.K = pm::lqr_gains(c.plant.a1, c.plant.sigma, c.plant.p, beta).K;
  return c;
}

}  // namespace

// Vacuum and soybean oil at β = 3.16e-6: a saturated-loop ellipsoid is proven (level > 0,
// both line bounds > 0), and runs from its line bounds and from half of them converge.
TEST(SaturatedCertificate, ProvenEllipsoidsLineStartsConverge) {
  for (double visc : {0.0, 0.025}) {
    const SatCase c = sat_case(visc, 3.16e-6);
    const pm::FlCertifier fc(c.plant, c.K);
    const auto eps = fc.saturated_margins();
    ASSERT_EQ(eps.size(), 2u);
    const auto proofs = fc.saturated_proofs(eps);
    ASSERT_FALSE(proofs.empty()) << "viscosity " << visc;
    const pm::PmClosedLoop loop(c.plant, c.K);
    Integrator integ;
    const IntegratorOptions io;
    for (const auto& pr : proofs) {
      EXPECT_EQ(pr.design, 3);
      EXPECT_GT(pr.level, 0.0);
      EXPECT_LE(pr.level, pr.level_linear);
      ASSERT_GT(pr.low, 0.0);
      ASSERT_GT(pr.high, 0.0);
      for (double x0 : {-pr.low, -0.5 * pr.low, 0.5 * pr.high, pr.high})
        EXPECT_EQ(integ.run_displacement(loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
    }
  }
}

// The prover refuses: the proven level times 100 (E_c leaves the band |Hζ| ≤ αS, (3)); the
// row scaled by 3 at the proven level ((3) again); H = 0, which leaves the saturated vertex
// the open loop with its unstable pole (+36.7 1/s in vacuum), so (2) fails at once.
TEST(SaturatedCertificate, WrongRowOrLevelIsRefused) {
  const SatCase c = sat_case(0.0, 3.16e-6);
  const pm::FlCertifier fc(c.plant, c.K);
  const auto eps = fc.saturated_margins();
  const auto proofs = fc.saturated_proofs(eps);
  ASSERT_FALSE(proofs.empty());
  const auto& pr = proofs.back();
  EXPECT_TRUE(fc.prove_level_saturated(pr.cert, pr.H, pr.level));
  EXPECT_FALSE(fc.prove_level_saturated(pr.cert, pr.H, 100.0 * pr.level_linear));
  EXPECT_FALSE(fc.prove_level_saturated(pr.cert, 3.0 * pr.H, pr.level_linear));
  EXPECT_FALSE(fc.prove_level_saturated(pr.cert, Vec4::Zero(), pr.level));
}
