// magnet_scale cells of seed 000 (models/pm_cell_certificate.h, docs/certificates.md "Whole
// parameter cells"): F_m = k F0(w) for every k of a range, each plant at its own equilibrium
// with its own feedback linearisation and the point's gains. Against the point certificates
// and simulations of plants built independently (tests' pm_plant, from the field data).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_pm_cell_support.h"

namespace roasweep {
namespace pm_cell_magnet {

using namespace roasweep::testing;
using namespace roasweep::pm_cell_test;

// The vacuum loop of `roa --medium vacuum --beta 1e-6`.
const pm::PmClosedLoop& vacuum_loop() {
  static const auto loop = pm_loop("vacuum", 1e-6);
  return dynamic_cast<const pm::PmClosedLoop&>(*loop);
}

pm::CellBox box_of(const pm::Plant& p, double k_lo, double k_hi) {
  pm::CellBox b = point_box(p);
  b.magnet_scale = Interval(k_lo, k_hi);
  return b;
}

// The plant of the point's parameters at magnet scale k, built from the field data.
pm::Plant plant_k(const pm::Plant& base, double k) {
  pm::Params p = base.p;
  p.magnet_scale = k;
  return pm_plant(p);
}

TEST(PmCellMagnet, RescaledMagnetIsTheModelsOwn) {
  // Source: the plant make_model builds at k (the fit of the field data and kC) is the one
  // the cell's enclosures are computed for: the same d, a'(0) and kC bit for bit.
  const pm::Plant& base = vacuum_loop().plant();
  for (double k : {0.9, 1.05}) {
    pm::Params p = base.p;
    p.magnet_scale = k;
    const pm::Plant a = pm_plant(p), b = pm::make_plant(p, base.magnet->rescaled(p));
    EXPECT_EQ(a.magnet->coefficient(), b.magnet->coefficient());
    EXPECT_EQ(a.d, b.d);
    EXPECT_EQ(a.a1, b.a1);
  }
}

TEST(PmCellMagnet, OnePointRangeIsThePointCertificate) {
  // Source: a range of one k (the point's) is the point (expect_point_cell).
  const auto& L = vacuum_loop();
  const double k = L.plant().p.magnet_scale;
  expect_point_cell(L, box_of(L.plant(), k, k));
}

TEST(PmCellMagnet, CellWithinThePointCertificatesAndConverges) {
  // Source: the point certificates at the range's ends, middle and the point (the point's
  // gains, each plant's own feedback linearisation) bound the cell's from above; the exact
  // loops there converge from the cell's ends and interior; the d enclosure holds each
  // plant's equilibrium.
  const auto& L = vacuum_loop();
  pm::CellOptions opt;
  opt.max_depth = 2;  // a budget of a few pieces keeps the test fast
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box_of(L.plant(), 0.99, 1.01), kInf, opt);
  ASSERT_TRUE(cell.proven) << cell.refused;
  EXPECT_GE(cell.pieces, 1);
  EXPECT_GT(cell.low, 0.0);
  EXPECT_GT(cell.high, 0.0);
  EXPECT_NE(cell.proof.find("magnet_scale k in [0.99, 1.01]"), std::string::npos) << cell.proof;
  for (double k : {0.99, 1.0, 1.01}) {
    const pm::Plant p = plant_k(L.plant(), k);
    EXPECT_TRUE(cell.d.contains(p.d)) << k;
    const auto pc = pm::FlCertifier(p, L.gains()).certify();
    ASSERT_TRUE(pc) << k;
    EXPECT_LE(cell.low, pc->low) << k;
    EXPECT_LE(cell.high, pc->high) << k;
    expect_converges(p, L.gains(), cell.low, cell.high);
  }
}

TEST(PmCellMagnet, TooWideOrWithoutEquilibriumIsRefused) {
  // A range the bisection budget cannot cover is refused naming the sub-range; a range whose
  // low end has no equilibrium in the field data (k F0(w) < m g for every sampled w) is
  // refused with make_plant's reason.
  const auto& L = vacuum_loop();
  pm::CellOptions opt;
  opt.max_depth = 1;
  const pm::CellProof wide = pm::certify_cell(L.plant(), L.gains(), box_of(L.plant(), 0.3, 3.0), kInf, opt);
  EXPECT_FALSE(wide.proven);
  EXPECT_NE(wide.refused.find("k in ["), std::string::npos) << wide.refused;
  EXPECT_EQ(wide.low, 0.0);
  const pm::CellProof none = pm::certify_cell(L.plant(), L.gains(), box_of(L.plant(), 1e-3, 1.0), kInf, opt);
  EXPECT_FALSE(none.proven);
  EXPECT_NE(none.refused.find("no equilibrium"), std::string::npos) << none.refused;
  opt.mismatch = true;
  const pm::CellProof mm = pm::certify_cell(L.plant(), L.gains(), box_of(L.plant(), 0.99, 1.01), kInf, opt);
  EXPECT_FALSE(mm.proven);
  EXPECT_EQ(mm.refused, pm::kMagnetMismatch);
}

TEST(PmCellMagnet, CliCertifiesTheCellAndRefusesBadRanges) {
  const auto ok = run_command(roasweep_cmd("roa --medium vacuum --beta 1e-6 --json --cell magnet_scale=0.999:1"));
  ASSERT_EQ(ok.status, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  ASSERT_TRUE(j.contains("cell"));
  EXPECT_EQ(j["cell"]["ranges"][0]["name"], "magnet_scale");
  EXPECT_GT(j["cell"]["x_L_certified_mm"].get<double>(), 0.0);
  EXPECT_LE(j["cell"]["x_L_certified_mm"].get<double>(), j["x_L_certified_mm"].get<double>());
  EXPECT_LE(j["cell"]["x_H_certified_mm"].get<double>(), j["x_H_certified_mm"].get<double>());
  struct Bad {
    std::string args, says;
  };
  for (const Bad& b : std::vector<Bad>{
           {"--cell magnet_scale=1.1:0.9", "low end exceeds the high end"},
           {"--cell magnet_scale=1.05:1.1", "does not contain the point's value 1"},
           {"--cell magnet_scale=0.9:1.1 --cell-mismatch", "family of plants only"},
       }) {
    const auto r = run_command(roasweep_cmd("roa --medium vacuum --beta 1e-6 " + b.args));
    EXPECT_EQ(r.status, 2) << b.args << ": " << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << b.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << b.args;
  }
}

}  // namespace pm_cell_magnet
}  // namespace roasweep
