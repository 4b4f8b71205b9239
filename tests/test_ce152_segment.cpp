// The ce152 `lqr` loop's extension by segments of starts (LqrLoop::prove_piece,
// certified_interval_corner; engine/validated_segment.h, docs/certificates.md "ce152 `lqr`:
// the extension by segments"). Sources: independent simulations (fine-step RK4 of the loop's
// own right-hand side in z for the enclosure; the Integrator on the plant for convergence)
// and the proofs' own conditions for the refusals.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "engine/integrator.h"
#include "engine/validated_segment.h"
#include "models/ce152.h"
#include "models/ce152_certificate.h"
#include "models/registry.h"
#include "test_certified_support.h"

using namespace roasweep;

namespace {

// ce152 `lqr` at its defaults (set point −2.85 mm, no amplifier limits unless given) with the
// LQR weight ρ.
struct LqrCase {
  explicit LqrCase(double rho, const std::map<std::string, double>& num = {})
      : sys(model_system("ce152", num)), loop(sys->close(rho)) {}
  std::unique_ptr<System> sys;
  std::shared_ptr<const ClosedLoop> loop;
  const ce152::LqrLoop& ll = dynamic_cast<const ce152::LqrLoop&>(*loop);
  validated::FlowOptions fo() const {
    validated::FlowOptions o;
    o.h = ce152::LqrLoop::kSegmentStep / ll.stiffness_hint();
    o.t_max = 1.0;
    o.max_steps = 20000;
    o.check_every = 4;
    return o;
  }
};

// The extension's budget (validated steps per side) and the growth it gives at least
// (measured at ρ = 3.16e-3: `lqr` 0.0107 -> 0.0177 mm per side, ×1.65; `fl` [−0.894, 0.819]
// -> [−2.731, 1.782] mm).
constexpr long kBudget = 6000;
constexpr double kGrowth = 1.5;
// `fl` at ρ = 3.16e-3: a displacement up (m) from which the plant does not converge.
constexpr double kFlFar = 2.7e-3;

// A piece of `width` (m) at `factor` times the default certificate's bound on side `dir`: proven, and
// the solutions from five points of it (fine-step RK4, 8 substeps per validated step) stay
// within the proven ε of z~ + u s (in the P-norm) at every accepted step and end inside E_c.
// Returns whether the simulated linear law passes a limit of the amplifier.
bool expect_enclosure(const LqrCase& k, int dir, double factor, double width) {
  const auto base = k.loop->certified_interval();
  const auto cert = k.ll.flow_certificate();
  EXPECT_TRUE(base && cert);
  if (!base || !cert) return false;
  const Mat3 P = k.ll.lyapunov_matrix();
  const double c = base->level_low, sc0 = k.ll.lyapunov_scale()(0);
  const double b = factor * (dir > 0 ? base->high : base->low);
  const Interval X = dir > 0 ? Interval(b, b + width) : Interval(-b - width, -b);
  struct Node {
    double t;
    Vec z, s;
    double eps;
  };
  std::vector<Node> nodes;
  validated::SegmentOptions so{k.fo(), [&](double t, const Vec& z, const Vec& s, double e) {
                                 nodes.push_back({t, z, s, e});
                               }};
  const auto fm = k.ll.flow_model();
  so.branches = static_cast<bool>(fm.jac_branches);
  // the proof as prove_piece runs it, observed
  const double xm = X.mid(), rho = 0.5 * X.width() * (1 + 1e-12);
  Vec z0 = Vec::Zero(3), s0 = Vec::Zero(3);
  z0(0) = xm / sc0;
  s0(0) = rho / sc0;
  const Interval is0(sc0);
  const std::array<Interval, 3> e0 = {(Interval(xm) / is0 - Interval(z0(0))) +
                                          Interval(-1.0, 1.0) * (Interval(rho) / is0 - Interval(s0(0))),
                                      Interval(0.0), Interval(0.0)};
  const auto fr = validated::prove_segment_enters(fm, *cert, c, z0, s0, validated::p_norm_upper(cert->P, e0), so);
  EXPECT_TRUE(fr.proven) << fr.failed;  // prove_piece itself: the refusal test's control
  EXPECT_GT(nodes.size(), 10u);
  const ce152::Plant& pl = k.ll.plant();
  const Vec3& sc = k.ll.lyapunov_scale();
  bool limited = false;
  for (double u : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    Vec3 z = Vec3::Zero();
    z(0) = (xm + u * rho) / sc0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (i > 0) z = rk4_flow(fm, z, nodes[i].t - nodes[i - 1].t, 8);
      const Vec d = z - nodes[i].z - u * nodes[i].s;
      EXPECT_LE(std::sqrt(d.dot(P * d)), nodes[i].eps * (1 + 1e-6) + 1e-12) << "u " << u << " t " << nodes[i].t;
      const double un = pl.u_e - k.ll.gains().dot(Vec3(z.cwiseProduct(sc)));  // the linear law's voltage
      limited = limited || un < pl.p.u_min_v || un > pl.p.u_max_v;
    }
    EXPECT_LE(z.dot(P * z), c * 1.0001);  // the runs end inside the target
  }
  return limited;
}

}  // namespace

// Without amplifier limits: a 10 µm piece at twice the bound below the set point.
TEST(Ce152Segment, EnclosureHoldsSimulatedTrajectories) {
  const LqrCase k(3.16e-3);
  EXPECT_FALSE(expect_enclosure(k, -1, 2.0, 10e-6));
}

// With the amplifier's lower limit 0.0224 V below u_e = 2.0024 V (K1 = 831 V/m: the linear
// law reaches it about 0.027 mm above the set point): a 1 µm piece at three times the bound
// above it (0.032 mm), whose runs pass the limit (asserted), proven with the drive's two
// branch Jacobians (a 10 µm piece there is not proven).
TEST(Ce152Segment, EnclosureHoldsSimulatedTrajectoriesAcrossTheAmplifierLimit) {
  const LqrCase k(3.16e-3, {{"u_min", 1.98}});
  ASSERT_TRUE(k.ll.flow_model().jac_branches);
  EXPECT_TRUE(expect_enclosure(k, 1, 3.0, 1e-6));
}

// certified_interval_corner proves more than the default certificate on both sides, and the
// plant converges from its ends and from the middles of what the segments added.
TEST(Ce152Segment, ExtensionGrowsAndItsEndsAndInteriorConverge) {
  const LqrCase k(3.16e-3);
  const auto base = k.loop->certified_interval();
  const auto seg = k.loop->certified_interval_corner(kBudget);
  ASSERT_TRUE(base && seg);
  EXPECT_GT(seg->low, kGrowth * base->low) << seg->proof;
  EXPECT_GT(seg->high, kGrowth * base->high) << seg->proof;
  EXPECT_NE(seg->proof.find("segment"), std::string::npos);
  Integrator integ;
  IntegratorOptions io;
  for (double x0 : {-seg->low, seg->high, -0.5 * (seg->low + base->low), 0.5 * (seg->high + base->high)})
    EXPECT_EQ(integ.run_displacement(*k.loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
}

// Refusals: a piece that reaches beyond ROA′ (ρ = 1e-6: ROA′ high 2.303 mm; the plant does not
// converge from its far end, asserted with the Integrator) and a non-stabilising gain (K
// negated: A − BK unstable, asserted) are not proven; the same small piece with the
// stabilising gain is (control).
TEST(Ce152Segment, RefusesAWidePieceAndANonStabilisingGain) {
  const LqrCase k(1e-6);
  const auto base = k.loop->certified_interval();
  ASSERT_TRUE(base);
  const auto cert = k.ll.flow_certificate();
  ASSERT_TRUE(cert);
  const double c = base->level_low, b = base->high;
  const auto fm = k.ll.flow_model();
  Integrator integ;
  IntegratorOptions io;
  EXPECT_NE(integ.run_displacement(*k.loop, 2.6e-3, io).outcome, Outcome::converged);
  EXPECT_FALSE(k.ll.prove_piece(fm, *cert, c, Interval(b, 2.6e-3), k.fo()).proven);
  const Interval small(b, b + 1e-6);
  EXPECT_TRUE(k.ll.prove_piece(fm, *cert, c, small, k.fo()).proven);
  const ce152::LqrLoop unstable(k.ll.plant(), -k.ll.gains());
  EXPECT_GT(eigenvalues(Mat(unstable.closed_loop_matrix())).real().maxCoeff(), 0.0);
  EXPECT_FALSE(k.ll.prove_piece(unstable.flow_model(), *cert, c, small, k.fo()).proven);
}

// `fl`: certified_interval_corner (the exactly linear loop's segments) proves more than the
// default certificate on both sides, never leaves the device range, and the plant converges
// from its ends and from the middles of what the segments added.
TEST(Ce152Segment, FlExtensionGrowsAndItsEndsAndInteriorConverge) {
  const auto sys = model_system("ce152", {}, {{"controller", "fl"}});
  const auto loop = sys->close(3.16e-3);
  const auto base = loop->certified_interval();
  const auto seg = loop->certified_interval_corner(kBudget);
  ASSERT_TRUE(base && seg);
  EXPECT_GT(seg->low, kGrowth * base->low) << seg->proof;
  EXPECT_GT(seg->high, kGrowth * base->high) << seg->proof;
  const ce152::Params p;
  EXPECT_LT(seg->low, p.set_point_m - p.x_min_m);
  EXPECT_LT(seg->high, -p.set_point_m);
  Integrator integ;
  IntegratorOptions io;
  for (double x0 : {-seg->low, seg->high, -0.5 * (seg->low + base->low), 0.5 * (seg->high + base->high)})
    EXPECT_EQ(integ.run_displacement(*loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
}

// `fl` refusals: a piece from the certified bound to where the plant does not converge
// (asserted with the Integrator), and a small piece through the loop with K negated (A − BK
// unstable, asserted); the small piece is proven with the stabilising gain (control).
TEST(Ce152Segment, FlRefusesAWidePieceAndANonStabilisingGain) {
  const auto sys = model_system("ce152", {}, {{"controller", "fl"}});
  const auto loop = sys->close(3.16e-3);
  const auto& fl = dynamic_cast<const ce152::FlLqrLoop&>(*loop);
  const auto base = loop->certified_interval();
  ASSERT_TRUE(base);
  const ce152::FlCertifier good(fl.plant(), fl.gains(), fl.current_floor());
  const ce152::FlCertifier bad(fl.plant(), -fl.gains(), fl.current_floor());
  EXPECT_GT(eigenvalues(Mat(bad.closed_loop().mid())).real().maxCoeff(), 0.0);
  const auto cert = good.certificate();
  ASSERT_TRUE(cert);
  validated::FlowOptions fo;
  fo.h = ce152::FlLqrLoop::kSegmentStep / loop->stiffness_hint();
  fo.t_max = 1.0;
  fo.max_steps = 20000;
  fo.check_every = 4;
  const double c = base->level_low, b = base->high, far = kFlFar;
  Integrator integ;
  IntegratorOptions io;
  EXPECT_NE(integ.run_displacement(*loop, far, io).outcome, Outcome::converged);
  EXPECT_FALSE(good.prove_piece(good.flow_model(), *cert, c, Interval(b, far), fo).proven);
  const Interval small(b, b + 1e-6);
  const auto ok = good.prove_piece(good.flow_model(), *cert, c, small, fo);
  EXPECT_TRUE(ok.proven) << ok.failed;
  EXPECT_GT(ok.steps, 0);  // not inside E_c from the start
  EXPECT_FALSE(good.prove_piece(bad.flow_model(), *cert, c, small, fo).proven);
}
