// The corner model branch by branch and with segments halved in flight
// (SegmentOptions::branches and max_split, ExtendOptions::corner_sharp; docs/certificates.md
// "Crossing the corner"). Sources: independent simulations (fine-step RK4 of the loop in ζ
// for the enclosure, the Integrator on the plant for convergence) and the proofs' own
// conditions for the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/care.h"
#include "engine/integrator.h"
#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"
#include "test_certified_support.h"

using namespace roasweep;

namespace {

// Vacuum at S = 10 mm/s and β = 1e-6 (the Fig. 5 point): a loop that rides the saturation
// corner (ξ ≈ ±αS at the saturated certificate's bounds, 0.066 / 0.067 mm).
struct Slow {
  std::shared_ptr<const ClosedLoop> loop;
  const pm::PmClosedLoop* pl;
  pm::FlCertifier fc;
  pm::FlCertifier::Result res;
  double rate;
  Slow() : loop(make()), pl(dynamic_cast<const pm::PmClosedLoop*>(loop.get())), fc(pl->plant(), pl->gains()) {
    fc.set_saturated(true);
    res = fc.certify_detail();
    const Mat Mm = fc.closed_loop().mid();
    rate = std::max({Mm.eigenvalues().cwiseAbs().maxCoeff(), pl->plant().sigma, pl->plant().p.alpha_per_s});
  }
  static std::shared_ptr<const ClosedLoop> make() {
    ParamValues v = roasweep::testing::pm_params();
    v.set_text("medium", "vacuum");
    v.set_number("slew_rate", 10e-3);
    return roasweep::testing::pm_system(v)->close(1e-6);
  }
  validated::SegmentOptions options(int split) const {
    validated::SegmentOptions so;
    so.flow.h = 0.01 / rate;
    so.flow.check_every = 4;
    so.flow.max_steps = 40000;
    so.branches = split > 0;
    so.max_split = split;
    return so;
  }
};

}  // namespace

// The piece x0 ∈ [0.090, 0.092] mm (1.35 times the saturated certificate's bound, ξ beyond
// αS at the start) is refused by the corner model as first built and proven branch by
// branch with the segment halved in flight. At every observed node of every part, the
// simulated states (fine-step RK4, 32 substeps between nodes) from the points of the piece
// in that part's range of u lie within its bound ε of z̃ + u′ s (P norm).
TEST(CornerSplit, HalvesHoldSimulatedTrajectoriesOfThePiece) {
  const Slow c;
  ASSERT_TRUE(c.res.high);
  const auto& proof = *c.res.high;
  const Interval X(0.090e-3, 0.092e-3);
  EXPECT_GT(c.fc.xi_point(c.fc.initial_zeta(X.lo)), c.fc.sat_limit());  // a saturated start
  EXPECT_FALSE(c.fc.prove_piece_corner(proof, X, c.options(0)).proven);
  PartNodes rec;
  validated::SegmentOptions so = c.options(8);
  rec.attach(so);
  const auto fr = c.fc.prove_piece_corner(proof, X, so);
  ASSERT_TRUE(fr.proven) << fr.failed << " " << fr.steps;
  EXPECT_GT(fr.splits, 0);
  rec.sort();
  const auto& nodes = rec.nodes;
  const double m = nodes[0].z(0), rho = nodes[0].s(0);
  const auto fm = c.fc.corner_flow_model(true);
  const long checked = check_parts(
      fm, proof.cert.P, nodes, [&](double u) { return c.fc.initial_zeta(m + u * rho); },
      [](double) { return 32; });
  EXPECT_GT(checked, 1000);  // measured 2,545 (5,368 steps, 127 halvings; the largest err/ε 0.997)
  Integrator integ;
  const IntegratorOptions io;
  for (double x0 : {X.lo, X.hi}) EXPECT_EQ(integ.run_displacement(*c.loop, x0, io).outcome, Outcome::converged);
}

// Refusals with halving on: a piece to 0.30 mm (the plant does not converge from there, by
// the Integrator; ROA' ends at 0.175 mm), and the gain −K (M unstable; the loop from the
// piece's middle stays outside E_c for 1 s).
TEST(CornerSplit, RefusesAWidePieceAndANonStabilisingGain) {
  const Slow c;
  ASSERT_TRUE(c.res.high);
  const auto& proof = *c.res.high;
  Integrator integ;
  const IntegratorOptions io;
  ASSERT_NE(integ.run_displacement(*c.loop, 0.30e-3, io).outcome, Outcome::converged);
  EXPECT_FALSE(c.fc.prove_piece_corner(proof, Interval(proof.high, 0.30e-3), c.options(8)).proven);
  const pm::FlCertifier bad(c.pl->plant(), -c.pl->gains());
  ASSERT_GT(bad.closed_loop().mid().eigenvalues().real().maxCoeff(), 0.0);
  const Interval X(proof.high, proof.high + 2e-6);
  Vec4 z = bad.initial_zeta(X.mid());
  const auto fm = bad.flow_model();
  for (int k = 0; k < 1000; ++k) {
    z = rk4_flow(fm, z, 1e-3, 20);
    if (!z.allFinite()) break;
    ASSERT_GT(z.dot(proof.cert.P * z), proof.level) << "enters at step " << k;
  }
  EXPECT_FALSE(bad.prove_piece_corner(proof, X, c.options(8)).proven);
}
