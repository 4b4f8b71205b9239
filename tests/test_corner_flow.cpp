// The affine set model across the saturation corner (engine/validated_segment.h,
// FlCertifier::prove_piece_corner and ExtendOptions::corner, docs/certificates.md "Crossing
// the corner"). Sources: independent simulations (fine-step RK4 of the loop in ζ for the
// enclosure; the Integrator on the plant itself for convergence) and the proofs' own
// conditions for the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"
#include "test_certified_support.h"

using namespace roasweep;

namespace {

struct Case {
  std::shared_ptr<const ClosedLoop> loop;
  const pm::PmClosedLoop* pl;
  pm::FlCertifier fc;
  pm::FlCertifier::Result res;
  double rate;
  Case(const char* medium, double beta, bool saturated = true)
      : loop(roasweep::testing::pm_loop(medium, beta)), pl(dynamic_cast<const pm::PmClosedLoop*>(loop.get())),
        fc(pl->plant(), pl->gains()) {
    fc.set_saturated(saturated);
    res = fc.certify_detail();
    const Mat Mm = fc.closed_loop().mid();
    rate = std::max({eigenvalues(Mm).cwiseAbs().maxCoeff(), pl->plant().sigma, pl->plant().p.alpha_per_s});
  }
};

}  // namespace

// Olive oil, β = 2.02e-6 (the point of Fig. 5), the piece x0 ∈ [−2.2005, −2.2] mm of the low
// side (saturated at the start, ξ ≈ −1.14 αS) into the saturated loop's ellipsoid (measured:
// proven in 464 steps of 0.01/rate, entry after 33 ms; the simulated states leave saturation
// before). At the start and after every step, the simulated states from five points of the
// piece (its ends, middle and quarter points) lie within the proven bound ε of z̃ + u s in
// the norm W (fine-step RK4, 64 substeps per validated step).
TEST(CornerFlow, EnclosureHoldsSimulatedTrajectoriesOfThePiece) {
  const Case c("olive_oil", 2.02e-6);
  ASSERT_TRUE(c.res.low);
  const auto& proof = *c.res.low;
  const auto wc = validated::norm_certificate(lyapunov(c.fc.closed_loop().mid(), Mat::Identity(4, 4)));
  ASSERT_TRUE(wc);
  struct Node {
    double t;
    Vec z, s;
    double eps;
  };
  std::vector<Node> nodes;
  validated::SegmentOptions so;
  so.flow.h = 0.01 / c.rate;
  so.flow.check_every = 4;
  so.flow.norm = &*wc;
  so.observe = [&](double t, const Vec& z, const Vec& s, double e) { nodes.push_back({t, z, s, e}); };
  const Interval X(-2.2005e-3, -2.2e-3);
  const auto fr = c.fc.prove_piece_corner(proof, X, so);
  ASSERT_TRUE(fr.proven) << fr.failed << " " << fr.steps;
  ASSERT_GE(nodes.size(), 8u);
  const double m = nodes[0].z(0), rho = nodes[0].s(0);
  EXPECT_LE(m - rho, X.lo);
  EXPECT_GE(m + rho, X.hi);
  const auto fm = c.fc.flow_model();
  bool crossed = false;
  for (double u : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    Vec4 z = c.fc.initial_zeta(m + u * rho);
    for (size_t k = 0; k < nodes.size(); ++k) {
      if (k > 0) z = rk4_flow(fm, z, nodes[k].t - nodes[k - 1].t, 64);
      const Vec d = z - nodes[k].z - u * nodes[k].s;
      const double err = std::sqrt(d.dot(wc->P * d));
      EXPECT_LE(err, nodes[k].eps * (1 + 1e-9) + 1e-15) << "u " << u << " step " << k << " t " << nodes[k].t;
      if (c.fc.xi_point(z) > -c.fc.sat_limit()) crossed = true;
    }
  }
  EXPECT_TRUE(crossed);  // the piece crosses the corner within the tube (precondition)
  EXPECT_GT(c.fc.xi_point(c.fc.initial_zeta(X.hi)), -1.1 * c.fc.sat_limit() * 2);
  EXPECT_LT(c.fc.xi_point(c.fc.initial_zeta(X.hi)), -1.1 * c.fc.sat_limit());  // saturated start
}
// Soybean oil, β = 3.16e-6: the extension with each piece as a segment (ExtendOptions::corner,
// step 0.05/rate) grows both sides of the saturated loop's certificate where the ball
// pieces add nothing (measured: low 1.650 -> 1.846 mm, high 2.115 -> 2.367 mm; ball pieces:
// none). Source: the Integrator on the plant (10 s horizon) from the extended ends and the
// middles of the added parts converges.
TEST(CornerFlow, ExtensionGrowsAndItsEndsAndInteriorConverge) {
  const Case c("soybean_oil", 3.16e-6);
  ASSERT_TRUE(c.res.low && c.res.high);
  pm::FlCertifier::ExtendOptions eo;
  eo.max_steps = 20000;
  const auto ball = c.fc.extend(*c.res.high, 1, c.res.high->high, eo);
  eo.corner = true;
  eo.corner_step = 0.05;
  eo.corner_sharp = false;  // the model as first built (branch by branch: tests/test_corner_split.cpp)
  const auto lo = c.fc.extend(*c.res.low, -1, c.res.low->low, eo);
  const auto hi = c.fc.extend(*c.res.high, 1, c.res.high->high, eo);
  EXPECT_GT(lo.bound, 1.08 * c.res.low->low);  // measured 1.12
  EXPECT_GT(hi.bound, 1.08 * c.res.high->high);  // measured 1.12
  EXPECT_GT(hi.bound, ball.bound + 1e-4);
  Integrator integ;
  const IntegratorOptions io;
  for (double x0 : {-lo.bound, -0.5 * (lo.bound + c.res.low->low), 0.5 * (hi.bound + c.res.high->high), hi.bound})
    EXPECT_EQ(integ.run_displacement(*c.loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
}

// The prover refuses: a piece too wide (to 2 mm past a start from which the plant does not
// converge, by the Integrator), a target level too large (100 times the linear sector level:
// prove_level_saturated fails, so extend adds nothing) and a gain that does not stabilise
// (−K: M has an eigenvalue with real part > 0, and the
// floating-point loop from the piece's middle stays outside E_c for 1 s). Olive oil, β = 2.02e-6.
TEST(CornerFlow, RefusesAWidePieceAWrongLevelAndANonStabilisingGain) {
  const Case c("olive_oil", 2.02e-6);
  ASSERT_TRUE(c.res.low);
  const auto& proof = *c.res.low;
  validated::SegmentOptions so;
  so.flow.h = 0.01 / c.rate;
  so.flow.max_steps = 20000;
  Integrator integ;
  const IntegratorOptions io;
  const double far = 6e-3;
  ASSERT_NE(integ.run_displacement(*c.loop, -far, io).outcome, Outcome::converged);
  EXPECT_FALSE(c.fc.prove_piece_corner(proof, Interval(-far, -proof.low), so).proven);
  EXPECT_TRUE(c.fc.prove_piece_corner(proof, Interval(-proof.low - 1e-5, -proof.low), so).proven);
  pm::FlCertifier::ExtendOptions eo;
  eo.max_steps = 5000;
  eo.corner = true;
  pm::FlCertifier::Proof wrong = proof;
  wrong.level = 100.0 * proof.level_linear;
  const auto ext = c.fc.extend(wrong, -1, proof.low, eo);
  EXPECT_EQ(ext.pieces, 0);
  EXPECT_EQ(ext.bound, proof.low);
  const RowVec4 K = -c.pl->gains();
  const pm::FlCertifier bad(c.pl->plant(), K);
  ASSERT_GT(eigenvalues(bad.closed_loop().mid()).real().maxCoeff(), 0.0);
  const Interval X(-proof.low - 1e-5, -proof.low);
  Vec4 z = bad.initial_zeta(X.mid());
  const auto fm = bad.flow_model();
  for (int k = 0; k < 1000; ++k) {
    z = rk4_flow(fm, z, 1e-3, 20);
    if (!z.allFinite()) break;  // left the coordinates' domain
    ASSERT_GT(z.dot(proof.cert.P * z), proof.level) << "enters at step " << k;
  }
  EXPECT_FALSE(bad.prove_piece_corner(proof, X, so).proven);
}

// `[roa] certify_corner` (RoaOptions::certify_corner with certify_extend): the certified
// interval find_roa reports is the loop's certified_interval_corner, larger than the
// saturated certificate's extension by ball pieces on vacuum's both sides (measured at 4,000
// steps per side, branch by branch with halving: 0.894 / 1.017 against 0.616 / 0.678 mm,
// β = 3.16e-6, S = 81.62 mm/s); the plant converges from its ends (the Integrator, 10 s
// horizon).
TEST(CornerFlow, CertifyCornerOptionReportsTheSegmentExtension) {
  const auto loop = roasweep::testing::pm_loop("vacuum", 3.16e-6);
  RoaOptions ro;
  ro.certify_corner = true;
  ro.certify_extend_steps = 4000;
  const auto ci = certified_interval(*loop, ro);
  const auto direct = loop->certified_interval_corner(4000);
  const auto sat = loop->certified_interval_saturated(4000);
  ASSERT_TRUE(ci && direct && sat);
  EXPECT_EQ(ci->low, direct->low);
  EXPECT_EQ(ci->high, direct->high);
  EXPECT_GT(ci->low, 1.2 * sat->low);    // measured 1.45
  EXPECT_GT(ci->high, 1.2 * sat->high);  // measured 1.50
  // The evidence names the method that proved the extension, and the ball method's does not.
  EXPECT_NE(ci->proof.find("carried as a segment"), std::string::npos) << ci->proof;
  EXPECT_EQ(sat->proof.find("carried as a segment"), std::string::npos) << sat->proof;
  Integrator integ;
  const IntegratorOptions io;
  for (double x0 : {-ci->low, ci->high})
    EXPECT_EQ(integ.run_displacement(*loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
}
