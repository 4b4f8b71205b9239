// The segment prover's step not tied to the fastest rate (SegmentOptions::ref_h,
// ExtendOptions::stiff_step; docs/certificates.md "Crossing the corner"). Sources: the
// analytic exponential, independent simulations (fine-step RK4 of the loop in ζ for the
// enclosure, the Integrator on the plant for convergence) and the proofs' own conditions for
// the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/integrator.h"
#include "engine/validated_flow_detail.h"
#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"
#include "test_certified_support.h"

using namespace roasweep;

namespace {

// Corn syrup at S = 81.62 mm/s and β = 1.053e-9 (the Fig. 5 point): fastest rate 3,186 /s,
// slowest mode 9.7 /s.
struct Stiff {
  std::shared_ptr<const ClosedLoop> loop;
  const pm::PmClosedLoop* pl;
  pm::FlCertifier fc;
  pm::FlCertifier::Result res;
  double rate, slow;
  Stiff() : loop(make()), pl(dynamic_cast<const pm::PmClosedLoop*>(loop.get())), fc(pl->plant(), pl->gains()) {
    fc.set_saturated(true);
    res = fc.certify_detail();
    const Mat Mm = fc.closed_loop().mid();
    rate = std::max({Mm.eigenvalues().cwiseAbs().maxCoeff(), pl->plant().sigma, pl->plant().p.alpha_per_s});
    slow = Mm.eigenvalues().real().cwiseAbs().minCoeff();
  }
  static std::shared_ptr<const ClosedLoop> make() {
    ParamValues v = roasweep::testing::pm_params();
    v.set_text("medium", "corn_syrup");
    v.set_number("slew_rate", 81.62e-3);
    return roasweep::testing::pm_system(v)->close(1.053e-9);
  }
  // As ExtendOptions with stiff_step = 0.01: steps up to 0.01 / slow (3.2 / rate), the
  // reference in substeps of 0.01 / rate.
  validated::SegmentOptions options() const {
    validated::SegmentOptions so;
    so.flow.h = 0.01 / slow;
    so.flow.check_every = 4;
    so.flow.max_steps = 20000;
    so.branches = true;
    so.max_split = 4;
    so.ref_h = so.h_min = 0.01 / rate;
    so.growth_time = 1.0 / slow;
    so.stiff_growth = 0.01;
    return so;
  }
};

}  // namespace

// exp_upper beyond 1 (range reduction and squaring): above e^x (std::exp within 2 ulp) and
// within 1e-9 of it (k squarings, k ≤ 17 here, each doubling the relative rounding: ≤ 2^(k+1)
// ulp).
TEST(CornerStiff, ExpUpperBoundsTheExponentialBeyondOne) {
  for (double x : {1.0 + 1e-12, 1.5, 5.0, 37.3, 300.0}) {
    const double e = std::exp(x), u = validated::detail::exp_upper(x);
    EXPECT_GE(u, e * (1 + 4.5e-16)) << x;
    EXPECT_LE(u, e * (1 + 1e-9)) << x;
  }
  EXPECT_EQ(validated::detail::exp_upper(800.0), INFINITY);
}

// A piece of 10 µm at the saturated certificate's high bound (ξ ≈ 0.8 αS), P norm: proven
// with steps of up to 3.2 / rate (RK4 alone is unstable beyond 2.8 / rate), and at every
// observed node of every part the simulated states (RK4 in substeps of at most 0.02 / rate)
// from 17 points of the piece lie within ε of z̃ + u′ s.
TEST(CornerStiff, LargeStepsHoldSimulatedTrajectoriesOfThePiece) {
  const Stiff c;
  ASSERT_TRUE(c.res.high);
  ASSERT_GT(c.rate, 300 * c.slow);
  const auto& proof = *c.res.high;
  const Interval X(proof.high, proof.high + 10e-6);
  PartNodes rec;
  validated::SegmentOptions so = c.options();
  rec.attach(so);
  const auto fr = c.fc.prove_piece_corner(proof, X, so);
  ASSERT_TRUE(fr.proven) << fr.failed << " " << fr.steps;
  rec.sort();
  const auto& nodes = rec.nodes;
  double h_max = 0;
  for (std::size_t i = 1; i < nodes.size(); ++i)
    if (nodes[i].u_lo == nodes[i - 1].u_lo && nodes[i].u_hi == nodes[i - 1].u_hi)
      h_max = std::max(h_max, nodes[i].t - nodes[i - 1].t);
  EXPECT_GT(h_max * c.rate, 2.8);  // past RK4's stability limit
  const double m = nodes[0].z(0), rho = nodes[0].s(0);
  const auto fm = c.fc.corner_flow_model(true);
  const long checked = check_parts(
      fm, proof.cert.P, nodes, [&](double u) { return c.fc.initial_zeta(m + u * rho); },
      [&](double dt) { return static_cast<int>(std::ceil(dt * c.rate / 0.02)); });
  EXPECT_GT(checked, 1000);
  Integrator integ;
  const IntegratorOptions io;
  for (double x0 : {X.lo, X.hi}) EXPECT_EQ(integ.run_displacement(*c.loop, x0, io).outcome, Outcome::converged);
}

// Refusals at the large step: a piece from the bound past ROA′'s high end (the Integrator does
// not converge from there) and the gain −K (M unstable; the loop from the piece's middle stays
// outside E_c for 1 s).
TEST(CornerStiff, RefusesAWidePieceAndANonStabilisingGainAtTheLargeStep) {
  const Stiff c;
  ASSERT_TRUE(c.res.high);
  const auto& proof = *c.res.high;
  Integrator integ;
  const IntegratorOptions io;
  const double far = 14.5e-3;  // ROA′ ends at 13.750 mm (the Fig. 5 table)
  ASSERT_NE(integ.run_displacement(*c.loop, far, io).outcome, Outcome::converged);
  const auto wide = c.fc.prove_piece_corner(proof, Interval(proof.high, far), c.options());
  EXPECT_FALSE(wide.proven);  // measured: the tube leaves the admissible set after 13 steps
  const pm::FlCertifier bad(c.pl->plant(), -c.pl->gains());
  ASSERT_GT(bad.closed_loop().mid().eigenvalues().real().maxCoeff(), 0.0);
  const Interval X(proof.high, proof.high + 2e-6);
  Vec4 z = bad.initial_zeta(X.mid());
  const auto fm = bad.flow_model();
  for (int k = 0; k < 1000; ++k) {
    z = rk4_flow(fm, z, 1e-3, 40);  // substeps of 0.08 / rate
    if (!z.allFinite()) break;
    ASSERT_GT(z.dot(proof.cert.P * z), proof.level) << "enters at step " << k;
  }
  validated::SegmentOptions so = c.options();
  so.flow.max_steps = 2000;  // at least 2000 h_min = 6.3 ms of the unstable loop (11,487 steps refuse it outright)
  EXPECT_FALSE(bad.prove_piece_corner(proof, X, so).proven);
}

// The extension's defaults (certify_corner) take the stiff step exactly where the fastest
// rate exceeds 100 × the slowest mode's |Re λ(M)|, both computed here from M by Eigen:
// corn syrup at 81.62 mm/s (ratio 327) gets steps up to 0.01 / slow with RK4 substeps of
// corner_step / rate; soybean oil at the same S (β = 3.162e-6, ratio 7.0) keeps its step.
TEST(CornerStiff, DefaultExtensionTakesTheStiffStepOnlyOnAStiffLoop) {
  for (const char* medium : {"corn_syrup", "soybean_oil"}) {
    ParamValues v = roasweep::testing::pm_params();
    v.set_text("medium", medium);
    v.set_number("slew_rate", 81.62e-3);
    const bool syrup = std::string(medium) == "corn_syrup";
    const auto loop = roasweep::testing::pm_system(v)->close(syrup ? 1.053e-9 : 3.162e-6);
    const auto* pl = dynamic_cast<const pm::PmClosedLoop*>(loop.get());
    ASSERT_TRUE(pl);
    const pm::FlCertifier fc(pl->plant(), pl->gains());
    const Mat Mm = fc.closed_loop().mid();
    const double rate = std::max({Mm.eigenvalues().cwiseAbs().maxCoeff(), pl->plant().sigma, pl->plant().p.alpha_per_s});
    const double slow = Mm.eigenvalues().real().cwiseAbs().minCoeff();
    EXPECT_NEAR(fc.rates().fastest, rate, 1e-9 * rate) << medium;
    EXPECT_NEAR(fc.rates().slowest, slow, 1e-9 * slow) << medium;
    EXPECT_EQ(rate > 100 * slow, syrup) << medium << ": " << rate / slow;
    const pm::FlCertifier::ExtendOptions eo;  // as certify_corner
    validated::FlowOptions fo;
    fo.h = eo.corner_step / rate;
    const validated::SegmentOptions so = fc.corner_segment_options(eo, fo, rate);
    if (syrup) {
      EXPECT_EQ(so.ref_h, fo.h);
      EXPECT_NEAR(so.flow.h, 0.01 / slow, 1e-12 / slow);
      EXPECT_GT(so.flow.h, 2.8 / rate);  // beyond RK4's stability limit
      EXPECT_EQ(so.stiff_growth, 0.01);
    } else {
      EXPECT_EQ(so.ref_h, 0.0);
      EXPECT_EQ(so.flow.h, fo.h);
    }
  }
}
