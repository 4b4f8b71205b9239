// The em loops' extension by segments of starts (LeadLoop::prove_piece with `segment`,
// certified_interval_corner; engine/validated_segment.h with the drive's branch Jacobians,
// docs/certificates.md "The em loops' extension by segments"). Sources: independent
// simulations (fine-step RK4 of the loop's own right-hand side in z for the enclosure; the
// Integrator on the plant for convergence) and the proofs' own conditions for the refusals.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "engine/integrator.h"
#include "engine/validated_segment.h"
#include "models/em_lead.h"
#include "models/registry.h"
#include "test_certified_support.h"

using namespace roasweep;

namespace {

// em1d with the shipped 0–12 V drive at its defaults (set point 10 mm).
struct EmCase {
  std::unique_ptr<System> sys = model_system("em1d", {{"v_min", 0.0}, {"v_max", 12.0}});
  std::shared_ptr<const ClosedLoop> loop = sys->close(0.0);
  const em::LeadLoop& ll = dynamic_cast<const em::LeadLoop&>(*loop);
  validated::FlowOptions fo() const {
    validated::FlowOptions o;
    o.h = em::LeadLoop::kSegmentStep / ll.stiffness_hint();
    o.t_max = 1.0;
    o.max_steps = 20000;
    o.check_every = 4;
    return o;
  }
};

// A target the cover proves cheaply: {zᵀPz ≤ c} of the converged set's own P at c = 0.04
// (the cover proves up to 0.0434 here, docs/certificates.md "The converged set").
constexpr double kLevel = 0.04;

}  // namespace

// A 10 µm piece at twice the target's bound, whose runs saturate the drive: proven,
// and the solutions from five points of it (fine-step RK4, 16 substeps per validated step)
// stay within the proven ε of z~ + u s (in the P-norm) at every accepted step.
TEST(EmSegment, EnclosureHoldsSimulatedTrajectoriesAcrossTheDriveCorner) {
  const EmCase k;
  ASSERT_TRUE(k.ll.prove_converged_set_cover(kLevel));
  const Mat4 P = k.ll.lyapunov_matrix();
  const auto cert = k.ll.flow_certificate(P);
  ASSERT_TRUE(cert);
  const double sc0 = k.ll.lyapunov_scale()(0);
  const double bound = sc0 * std::sqrt(kLevel / P(0, 0));  // E_c's extent along the line
  const Interval X(-2 * bound - 10e-6, -2 * bound);
  struct Node {
    double t;
    Vec z, s;
    double eps;
  };
  std::vector<Node> nodes;
  validated::SegmentOptions so{k.fo(), [&](double t, const Vec& z, const Vec& s, double e) {
                                 nodes.push_back({t, z, s, e});
                               }};
  so.branches = true;  // as prove_piece runs it: the drive's two branches
  const auto fm = k.ll.flow_model(true);
  // the proof as prove_piece runs it, observed
  const double xm = X.mid(), rho = 0.5 * X.width() * (1 + 1e-12);
  Vec z0 = Vec::Zero(4), s0 = Vec::Zero(4);
  z0(0) = xm / sc0;
  s0(0) = rho / sc0;
  const Interval is0(sc0);
  const std::array<Interval, 4> e0 = {(Interval(xm) / is0 - Interval(z0(0))) +
                                          Interval(-1.0, 1.0) * (Interval(rho) / is0 - Interval(s0(0))),
                                      Interval(0.0), Interval(0.0), Interval(0.0)};
  const auto fr =
      validated::prove_segment_enters(fm, *cert, kLevel, z0, s0, validated::p_norm_upper(cert->P, e0), so);
  ASSERT_TRUE(fr.proven) << fr.failed;
  EXPECT_TRUE(k.ll.prove_piece(fm, *cert, kLevel, X, true, k.fo()).proven);
  ASSERT_GT(nodes.size(), 10u);
  bool saturated = false;
  for (double u : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    Vec4 z = Vec4::Zero();
    z(0) = (xm + u * rho) / sc0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (i > 0) {
        const double h = (nodes[i].t - nodes[i - 1].t) / 16;
        for (int j = 0; j < 16; ++j) z = rk4_flow(fm, z, h, 1);
      }
      const Vec d = z - nodes[i].z - u * nodes[i].s;
      EXPECT_LE(std::sqrt(d.dot(P * d)), nodes[i].eps * (1 + 1e-6) + 1e-12) << "u " << u << " t " << nodes[i].t;
      double s[4];
      k.ll.equilibrium_state(s);
      for (int j = 0; j < 4; ++j) s[j] += z(j) * k.ll.lyapunov_scale()(j);
      saturated = saturated || k.ll.voltage(s) <= 0.0 || k.ll.voltage(s) >= 12.0;
    }
    EXPECT_LE(z.dot(P * z), kLevel * 1.0001);  // the runs end inside the target
  }
  EXPECT_TRUE(saturated);  // the tube crosses a corner of the drive (0 or 12 V)
}

// certified_interval_corner proves more than the ball pieces on both sides (budget 3,000
// steps per side), never less than the base, and the plant converges from its ends and
// from the middles of what the segments added.
TEST(EmSegment, ExtensionGrowsAndItsEndsAndInteriorConverge) {
  const EmCase k;
  const auto base = k.loop->certified_interval();
  const auto ball = k.loop->certified_interval_extended(3000);
  const auto seg = k.loop->certified_interval_corner(3000);
  ASSERT_TRUE(base && ball && seg);
  EXPECT_GT(seg->low, 1.5 * ball->low) << seg->proof;
  EXPECT_GT(seg->high, 1.5 * ball->high) << seg->proof;
  EXPECT_NE(seg->proof.find("segment"), std::string::npos);
  Integrator integ;
  IntegratorOptions io;
  for (double x0 : {-seg->low, seg->high, -0.5 * (seg->low + base->low), 0.5 * (seg->high + base->high)})
    EXPECT_EQ(integ.run_displacement(*k.loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
}

// Refusals: a piece that reaches beyond ROA' (the plant diverges from its far end, asserted
// with the Integrator) and a non-stabilising gain (the lead's sign flipped: M unstable,
// asserted) are not proven; the same small piece with the stabilising gain is (control).
TEST(EmSegment, RefusesAWidePieceAndANonStabilisingGain) {
  const EmCase k;
  const auto base = k.loop->certified_interval();
  ASSERT_TRUE(base);
  const auto cert = k.ll.flow_certificate(k.ll.lyapunov_matrix());
  ASSERT_TRUE(cert);
  const double c = base->level_low, b = base->low;
  const auto fm = k.ll.flow_model(true);
  Integrator integ;
  IntegratorOptions io;
  EXPECT_NE(integ.run_displacement(*k.loop, -9e-3, io).outcome, Outcome::converged);
  EXPECT_FALSE(k.ll.prove_piece(fm, *cert, c, Interval(-9e-3, -b), true, k.fo()).proven);
  const Interval small(-b - 1e-6, -b);
  EXPECT_TRUE(k.ll.prove_piece(fm, *cert, c, small, true, k.fo()).proven);
  const ModelSpec& spec = find_model("em1d");
  em::Lead bad = params_from<em::Lead>(spec.params, default_params(spec));
  bad.gain_v_per_m = -bad.gain_v_per_m;
  em::Drive drive;
  drive.v_min_v = 0.0;
  drive.v_max_v = 12.0;
  const em::LeadLoop unstable(k.ll.plant(), bad, drive);
  EXPECT_GT(eigenvalues(unstable.closed_loop_matrix()).real().maxCoeff(), 0.0);
  EXPECT_FALSE(k.ll.prove_piece(unstable.flow_model(true), *cert, c, small, true, k.fo()).proven);
}
