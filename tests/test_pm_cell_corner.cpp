// The corner extension of seed 000's parameter cells (CellOptions::corner_steps,
// models/pm_cell_corner.cpp; docs/certificates.md "Whole parameter cells"). Sources:
// independent simulations of the plants at the cell's ends and inside it (fine-step RK4 of
// each plant's own loop in ζ, into the cell's E_c; the Integrator on the plant), the corner
// plants' ROA' (find_roa with the point's gains), and the proofs' own conditions for the
// refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/roa_search.h"
#include "test_certified_support.h"
#include "test_pm_cell_support.h"

namespace roasweep {
namespace {

using namespace roasweep::testing;
using namespace roasweep::pm_cell_test;

// Vacuum at β = 1e-6 with the point at S_hi (its gains for every S of the cell).
std::shared_ptr<const ClosedLoop> vacuum_loop(double S) {
  ParamValues v = pm_params();
  v.set_text("medium", "vacuum");
  v.set_number("slew_rate", S);
  return pm_system(v)->close(1e-6);
}

pm::Plant at_slew(const pm::Plant& base, double S) {
  pm::Plant p = base;
  p.p.slew_rate_m_per_s = S;
  return p;
}

constexpr double kLo = 79.9e-3, kHi = 80e-3;  // the cell's S range (m/s)
constexpr long kSteps = 3000;                 // validated steps per side
constexpr long kViscSteps = 1500;

pm::CellProof slew_cell(const pm::PmClosedLoop& L, long steps) {
  pm::CellBox box = point_box(L.plant());
  box.slew_rate = Interval(kLo, kHi);
  pm::CellOptions opt;
  opt.corner_steps = steps;
  return pm::certify_cell(L.plant(), L.gains(), box, kInf, opt);
}

// The loop of plant `p` with the point's gains, in ζ (its own flow model's floating-point
// right-hand side), fine-step RK4 from ζ0(x0): true when it enters E_c within t_max.
bool enters(const pm::Plant& p, const RowVec4& K, const pm::FlCertifier::Proof& target, double x0, double t_max) {
  const pm::FlCertifier fc(p, K);
  const auto fm = fc.flow_model();
  Vec4 z = fc.initial_zeta(x0);
  const double dt = 1e-4;
  for (double t = 0; t < t_max; t += dt) {
    z = rk4_flow(fm, z, dt, 8);
    if (!z.allFinite()) return false;
    if (z.dot(target.cert.P * z) <= target.level) return true;
  }
  return false;
}

}  // namespace

TEST(PmCellCorner, SlewCellExtendedEntersItsEllipsoidForEveryPlant) {
  // Source: the plants at S_lo, the middle and S_hi (the point's gains) simulated from the
  // extended part of the interval enter the cell's E_c and converge (Integrator), and the
  // extended interval lies inside the ROA' of the plants at both ends.
  const auto loop = vacuum_loop(kHi);
  const auto& L = dynamic_cast<const pm::PmClosedLoop&>(*loop);
  const pm::CellProof plain = slew_cell(L, 0), cell = slew_cell(L, kSteps);
  ASSERT_TRUE(plain.proven && cell.proven) << cell.refused;
  EXPECT_EQ(cell.ellipsoid_low, plain.low);  // the ellipsoid part is the cell without the extension
  EXPECT_EQ(cell.ellipsoid_high, plain.high);
  EXPECT_GT(cell.low, 1.2 * plain.low);  // measured 0.468 / 0.501 -> 0.631 / 0.676 mm
  EXPECT_GT(cell.high, 1.2 * plain.high);
  EXPECT_NE(cell.proof.find("corner model"), std::string::npos);
  ASSERT_EQ(cell.sub_ranges.size(), 1u);
  const auto& sr = cell.sub_ranges[0];
  Integrator integ;
  for (double S : {kLo, 0.5 * (kLo + kHi), kHi}) {
    const pm::Plant p = at_slew(L.plant(), S);
    for (double f : {0.0, 0.5, 1.0}) {
      const double xl = -(plain.low + f * (cell.low - plain.low)), xh = plain.high + f * (cell.high - plain.high);
      EXPECT_TRUE(enters(p, L.gains(), sr.low, xl, 1.0)) << S << " " << xl;
      EXPECT_TRUE(enters(p, L.gains(), sr.high, xh, 1.0)) << S << " " << xh;
    }
    expect_converges(p, L.gains(), cell.low, cell.high);
  }
  for (double S : {kLo, kHi}) {
    const pm::PmClosedLoop corner(at_slew(L.plant(), S), L.gains());
    const RoaResult roa = find_roa(corner, integ, IntegratorOptions{}, RoaOptions{});
    EXPECT_LE(cell.low, roa.low.boundary);
    EXPECT_LE(cell.high, roa.high.boundary);
  }
}

TEST(PmCellCorner, ViscosityCellExtendedEntersItsEllipsoidForEveryPlant) {
  // Source: as above, for a cell of soybean-oil viscosities (sigma an interval in f and its
  // Jacobian): the plants at the ends and the middle of the viscosity range, from the
  // extended part, enter the cell's E_c of their sub-range and converge; inside the end
  // plants' ROA'.
  ParamValues v = pm_params();
  v.set_text("medium", "soybean_oil");
  v.set_number("slew_rate", kHi);
  const auto loop = pm_system(v)->close(3.16228e-6);
  const auto& L = dynamic_cast<const pm::PmClosedLoop&>(*loop);
  pm::CellBox box = point_box(L.plant());
  box.viscosity = Interval(0.024, 0.026);
  pm::CellOptions opt;
  opt.corner_steps = kViscSteps;
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box, kInf, opt);
  ASSERT_TRUE(cell.proven) << cell.refused;
  // measured 0.971 / 1.108 -> 1.032 / 1.177 mm, one sub-range
  EXPECT_GT(cell.low, 1.03 * cell.ellipsoid_low);
  EXPECT_GT(cell.high, 1.03 * cell.ellipsoid_high);
  Integrator integ;
  for (double eta : {0.024, 0.025, 0.026}) {
    pm::Plant p = L.plant();
    p.p.viscosity_pa_s = eta;
    p.sigma = 4.5 * eta / (p.p.density_kg_per_m3 * p.p.radius_m * p.p.radius_m);
    const pm::CellPiece* sr = nullptr;
    for (const auto& s : cell.sub_ranges)
      if (s.sigma.contains(p.sigma)) sr = &s;
    ASSERT_NE(sr, nullptr) << eta;
    for (double f : {0.0, 0.5, 1.0}) {
      const double xl = -(cell.ellipsoid_low + f * (cell.low - cell.ellipsoid_low));
      const double xh = cell.ellipsoid_high + f * (cell.high - cell.ellipsoid_high);
      EXPECT_TRUE(enters(p, L.gains(), sr->low, xl, 1.0)) << eta << " " << xl;
      EXPECT_TRUE(enters(p, L.gains(), sr->high, xh, 1.0)) << eta << " " << xh;
    }
    expect_converges(p, L.gains(), cell.low, cell.high);
    if (eta == 0.025) continue;
    const RoaResult roa = find_roa(pm::PmClosedLoop(p, L.gains()), integ, IntegratorOptions{}, RoaOptions{});
    EXPECT_LE(cell.low, roa.low.boundary);
    EXPECT_LE(cell.high, roa.high.boundary);
  }
}

TEST(PmCellCorner, RefusesAPieceBeyondTheSlowestPlantAndAWideCell) {
  // Source: the Integrator. With the gains of S = 80 mm/s the plant at S = 40 mm/s does not
  // converge from x0 = 0.7475 mm (its ROA' ends at 0.711 mm, find_roa); the flow model of the
  // plant at 80 mm/s alone proves the piece [0.7465, 0.7485] mm into the cell's E_c (so the
  // piece is not beyond the method), the cell's, for every S in [40, 80] mm/s, must refuse it.
  const auto loop = vacuum_loop(kHi);
  const auto& L = dynamic_cast<const pm::PmClosedLoop&>(*loop);
  const double lo = 40e-3;
  pm::CellBox box = point_box(L.plant());
  box.slew_rate = Interval(lo, kHi);
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box, kInf);
  ASSERT_TRUE(cell.proven) << cell.refused;
  const Interval X(0.7465e-3, 0.7485e-3);
  Integrator integ;
  const pm::PmClosedLoop slow(at_slew(L.plant(), lo), L.gains());
  ASSERT_NE(integ.run_displacement(slow, X.mid(), IntegratorOptions{}).outcome, Outcome::converged);
  const auto& sr = cell.sub_ranges.at(0);
  const auto whole = pm::cell_certifier(at_slew(L.plant(), lo), L.gains(), kInf, sr, box.slew_rate);
  const auto fast = pm::cell_certifier(L.plant(), L.gains(), kInf, sr, Interval(kHi));
  ASSERT_TRUE(whole && fast);
  const Mat Mm = fast->closed_loop().mid();
  validated::SegmentOptions so;
  so.flow.h = 0.01 / std::max(Mm.eigenvalues().cwiseAbs().maxCoeff(), L.plant().p.alpha_per_s);
  so.flow.check_every = 4;
  so.flow.max_steps = 40000;
  so.branches = true;
  so.max_split = 4;
  EXPECT_TRUE(fast->prove_piece_corner(sr.high, X, so).proven);  // measured: 4,908 steps
  EXPECT_FALSE(whole->prove_piece_corner(sr.high, X, so).proven);
  // A cell whose plants the gains do not all stabilise is refused with the extension asked
  // for as without it (vacuum gains over viscosities 0..1000 Pa s).
  pm::CellBox wide = point_box(L.plant());
  wide.viscosity = Interval(0.0, 1000.0);
  pm::CellOptions opt;
  opt.corner_steps = kSteps;
  const pm::CellProof refused = pm::certify_cell(L.plant(), L.gains(), wide, kInf, opt);
  EXPECT_FALSE(refused.proven);
  EXPECT_EQ(refused.low, 0.0);
  EXPECT_NE(refused.refused.find("M^T P + P M < 0 refused"), std::string::npos) << refused.refused;
}

TEST(PmCellCorner, RoaPassesCertifyCornerToTheCell) {
  // Source: the option's path (cell_corner_steps): roa's cell with --certify-corner and
  // --certify-extend N is the extended cell (its proof names the method, the S range and N),
  // within the point's own interval with the same options.
  const auto r = run_command(roasweep_cmd("roa --medium vacuum --slew-rate 80 --beta 1e-6 --json "
                                          "--cell slew_rate=79.9:80 --certify-corner --certify-extend 3000"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::string proof = j["cell"]["proof"];
  EXPECT_NE(proof.find("the corner model"), std::string::npos) << proof;
  EXPECT_NE(proof.find("S in [79.9, 80] mm/s"), std::string::npos) << proof;
  EXPECT_NE(proof.find("at most 3000 validated steps"), std::string::npos) << proof;
  EXPECT_GT(j["cell"]["x_L_certified_mm"].get<double>(), 0.0);
  EXPECT_LE(j["cell"]["x_L_certified_mm"].get<double>(), j["x_L_certified_mm"].get<double>());
  EXPECT_LE(j["cell"]["x_H_certified_mm"].get<double>(), j["x_H_certified_mm"].get<double>());
}

}  // namespace roasweep
