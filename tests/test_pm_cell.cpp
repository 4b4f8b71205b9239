// Certified intervals for whole parameter cells of seed 000 (models/pm_cell_certificate.h,
// docs/certificates.md "Whole parameter cells"): against the point certificates of the
// box's points, in simulation at its corners and midpoint, refusals, and the CLI.
#include <gtest/gtest.h>

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_pm_cell_support.h"

namespace roasweep {
namespace {

using namespace roasweep::testing;
using namespace roasweep::pm_cell_test;

// Corn syrup at the tuning `roa --medium corn_syrup` optimises (beta = 1.05328e-9).
const pm::PmClosedLoop& corn_loop() {
  static const auto loop = pm_loop("corn_syrup", 1.05328e-9);
  return dynamic_cast<const pm::PmClosedLoop&>(*loop);
}

// The plant of the point with another viscosity and slew rate (magnet, radius as the point's).
pm::Plant plant_at(const pm::Plant& base, double eta, double S) {
  pm::Plant p = base;
  p.p.viscosity_pa_s = eta;
  p.p.slew_rate_m_per_s = S;
  p.sigma = 4.5 * eta / (p.p.density_kg_per_m3 * p.p.radius_m * p.p.radius_m);
  return p;
}

TEST(PmCell, DegenerateBoxIsThePointCertificate) {
  // Source: a box of one point is that point (expect_point_cell).
  expect_point_cell(corn_loop(), point_box(corn_loop().plant()));
}

TEST(PmCell, SlewRateCellIsThePointCertificateAtItsLowEnd) {
  // Source: S enters only the saturation level alpha S, so |xi| <= alpha S_lo proves it for
  // every S >= S_lo: the cell is the point certificate at S_lo with the same gains.
  const auto& L = corn_loop();
  pm::CellBox box = point_box(L.plant());
  box.slew_rate = Interval(40e-3, L.plant().p.slew_rate_m_per_s);
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box, kInf);
  ASSERT_TRUE(cell.proven) << cell.refused;
  const auto at_lo = pm::FlCertifier(plant_at(L.plant(), L.plant().p.viscosity_pa_s, 40e-3), L.gains()).certify();
  const auto at_hi = pm::FlCertifier(L.plant(), L.gains()).certify();
  ASSERT_TRUE(at_lo && at_hi);
  EXPECT_EQ(cell.low, at_lo->low);
  EXPECT_EQ(cell.high, at_lo->high);
  EXPECT_LE(cell.low, at_hi->low);
  EXPECT_LE(cell.high, at_hi->high);
  EXPECT_GT(cell.low, 0.3 * at_hi->low);  // a real interval, not a sliver (measured 0.07 of 0.132 mm)
  for (double S : {40e-3, 60e-3, L.plant().p.slew_rate_m_per_s})
    expect_converges(plant_at(L.plant(), L.plant().p.viscosity_pa_s, S), L.gains(), cell.low, cell.high);
}

TEST(PmCell, ViscosityCellWithinThePointCertificatesAndConverges) {
  // Source: the point certificates of the box's corners, its midpoint and the point (each
  // with the same gains, the feedback linearisation at its own sigma) bound the cell's from
  // above, and the exact loops there converge from the cell's ends and interior.
  const auto& L = corn_loop();
  pm::CellBox box = point_box(L.plant());
  box.viscosity = Interval(1.2, 1.6);
  box.slew_rate = Interval(60e-3, L.plant().p.slew_rate_m_per_s);
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box, kInf);
  ASSERT_TRUE(cell.proven) << cell.refused;
  EXPECT_GT(cell.pieces, 1);
  EXPECT_GT(cell.low, 0.0);
  EXPECT_GT(cell.high, 0.0);
  for (double eta : {1.2, 1.4, 1.6, L.plant().p.viscosity_pa_s})
    for (double S : {60e-3, L.plant().p.slew_rate_m_per_s}) {
      const pm::Plant p = plant_at(L.plant(), eta, S);
      const auto pc = pm::FlCertifier(p, L.gains()).certify();
      ASSERT_TRUE(pc) << eta;
      EXPECT_LE(cell.low, pc->low) << eta << " " << S;
      EXPECT_LE(cell.high, pc->high) << eta << " " << S;
      expect_converges(p, L.gains(), cell.low, cell.high);
    }
  // The sigma enclosure covers the stored sigma of every corner plant.
  for (double eta : {1.2, 1.6}) EXPECT_TRUE(cell.sigma.contains(plant_at(L.plant(), eta, 0.08).sigma));
}

TEST(PmCell, MismatchCellIsProvenNearThePointAndBelowIt) {
  // Source: the point certificate bounds it (the point's plant is in the box), and a box of
  // width zero in sigma is the point; the mismatch term grows with |sigma - sigma0|.
  const auto& L = corn_loop();
  pm::CellBox box = point_box(L.plant());
  box.viscosity = Interval(1.36, 1.40);
  pm::CellOptions opt;
  opt.mismatch = true;
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box, kInf, opt);
  ASSERT_TRUE(cell.proven) << cell.refused;
  const auto point = pm::FlCertifier(L.plant(), L.gains()).certify();
  ASSERT_TRUE(point);
  EXPECT_GT(cell.low, 0.0);
  EXPECT_LE(cell.low, point->low);
  EXPECT_LE(cell.high, point->high);
}

// The point's controller (its feedback linearisation at sigma0 included) on the plant of
// `plant` (another sigma, S): the model-mismatch loop, which no model builds. Classical RK4
// with a fixed step well inside its stability region (sigma dt <= 0.12); true when x and y
// have decayed below 1e-3 of |x0| and stayed there for 1 s, within 6 s.
bool mismatch_run_converges(const pm::PmClosedLoop& ctrl, const pm::Plant& plant, double x0) {
  auto f = [&](const std::array<double, 4>& s, std::array<double, 4>& ds) {
    const double u = ctrl.control(s.data());
    double a[4];
    plant.a_derivs(s[0] - s[2], a);
    ds = {s[1], -plant.sigma * s[1] + a[0], s[3], pm::servo_accel(plant.p, s[2], s[3], u)};
  };
  std::array<double, 4> s{};
  ctrl.initial_state(x0, s.data());
  const double dt = 2e-5;
  const int hold = 50000;  // steps of 1 s
  for (int k = 0, below = 0; k < 300000 && below < hold; ++k) {
    std::array<double, 4> k1, k2, k3, k4, t;
    f(s, k1);
    for (int i = 0; i < 4; ++i) t[i] = s[i] + 0.5 * dt * k1[i];
    f(t, k2);
    for (int i = 0; i < 4; ++i) t[i] = s[i] + 0.5 * dt * k2[i];
    f(t, k3);
    for (int i = 0; i < 4; ++i) t[i] = s[i] + dt * k3[i];
    f(t, k4);
    for (int i = 0; i < 4; ++i) s[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    if (!std::isfinite(s[0])) return false;
    below = std::abs(s[0]) < 1e-3 * std::abs(x0) && std::abs(s[2]) < 1e-3 * std::abs(x0) ? below + 1 : 0;
  }
  return std::abs(s[0]) < 1e-3 * std::abs(x0) && std::abs(s[2]) < 1e-3 * std::abs(x0);
}

TEST(PmCell, MismatchCellConvergesInSimulationAtTheCorners) {
  // Source: the mismatch loop integrated independently of the proof (RK4 above) at the
  // box's corners and midpoint, from the cell's ends and interior.
  const auto& L = corn_loop();
  pm::CellBox box = point_box(L.plant());
  box.viscosity = Interval(1.36, 1.40);
  box.slew_rate = Interval(70e-3, L.plant().p.slew_rate_m_per_s);
  pm::CellOptions opt;
  opt.mismatch = true;
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box, kInf, opt);
  ASSERT_TRUE(cell.proven) << cell.refused;
  for (double eta : {1.36, 1.38, 1.40})
    for (double S : {70e-3, L.plant().p.slew_rate_m_per_s})
      for (double x0 : {-cell.low, -0.5 * cell.low, 0.5 * cell.high, cell.high})
        EXPECT_TRUE(mismatch_run_converges(L, plant_at(L.plant(), eta, S), x0)) << eta << " " << S << " " << x0;
}

TEST(PmCell, RefusesABoxTheGainsDoNotServe) {
  // Vacuum gains over viscosities 0..1000 Pa s (sigma up to 2.3e6 1/s): no Lyapunov matrix
  // is proven for the lowest sub-range after the bisection budget: refused, with the check.
  ParamValues v = pm_params();
  v.set_text("medium", "vacuum");
  const auto loop = pm_system(v)->close(1e-6);
  const auto& L = dynamic_cast<const pm::PmClosedLoop&>(*loop);
  pm::CellBox box = point_box(L.plant());
  box.viscosity = Interval(0.0, 1000.0);
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box, kInf);
  EXPECT_FALSE(cell.proven);
  EXPECT_NE(cell.refused.find("M^T P + P M < 0 refused"), std::string::npos) << cell.refused;
  EXPECT_EQ(cell.low, 0.0);
}

TEST(PmCell, CliNamesTheCellAndRefusesBadOnes) {
  const auto ok = run_command(roasweep_cmd("roa --medium soybean_oil --beta 1e-6 --json --cell slew_rate=60:81.62"));
  ASSERT_EQ(ok.status, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  ASSERT_TRUE(j.contains("cell"));
  EXPECT_EQ(j["cell"]["ranges"][0]["name"], "slew_rate");
  EXPECT_EQ(j["cell"]["ranges"][0]["lo"], 60.0);
  EXPECT_EQ(j["cell"]["controller"], "gains");
  EXPECT_GT(j["cell"]["x_L_certified_mm"].get<double>(), 0.0);
  EXPECT_LE(j["cell"]["x_L_certified_mm"].get<double>(), j["x_L_certified_mm"].get<double>());
  EXPECT_LE(j["cell"]["x_H_certified_mm"].get<double>(), j["x_H_certified_mm"].get<double>());
  struct Bad {
    std::string args, says;
  };
  for (const Bad& b : std::vector<Bad>{
           {"--cell viscositee=0.8:2.5", "unknown parameter"},
           {"--cell viscosity=2.5:0.8", "low end exceeds the high end"},
           {"--cell viscosity=0.8", "expected NAME=LO:HI"},
           {"--cell magnet_scale=0.9:1.1 --cell-mismatch", "family of plants only"},
           {"--cell viscosity=0.8:1.2", "does not contain the point's value 1.3806"},
           {"--cell slew_rate=-1:81.62", "out of range"},
           {"--cell-mismatch", "needs --cell"},
           {"--medium vacuum --cell viscosity=0:1000", "refused by the prover"},
       }) {
    const std::string medium = b.args.find("--medium") == std::string::npos ? "--medium corn_syrup " : "";
    const auto r = run_command(roasweep_cmd("roa --beta 1e-6 " + medium + b.args));
    EXPECT_EQ(r.status, 2) << b.args << ": " << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << b.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << b.args;
  }
}

}  // namespace
}  // namespace roasweep
