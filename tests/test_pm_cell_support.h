// Helpers of the seed 000 parameter-cell tests (tests/test_pm_cell.cpp,
// test_pm_cell_magnet.cpp): the box of one point, the point-equals-cell check and the
// convergence check of a cell's interval in simulation.
#pragma once
#include <gtest/gtest.h>

#include <limits>

#include "engine/integrator.h"
#include "models/pm_cell_certificate.h"
#include "models/pm_certificate.h"
#include "test_support.h"

namespace roasweep::pm_cell_test {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// The cell box of the point's viscosity, radius and slew rate (magnet_scale unset: the point's).
inline pm::CellBox point_box(const pm::Plant& p) {
  return {Interval(p.p.viscosity_pa_s), Interval(p.p.radius_m), Interval(p.p.slew_rate_m_per_s)};
}

// Source: a box of one point is that point; the cell's proof is the point certificate's, bit
// for bit, in one piece.
inline void expect_point_cell(const pm::PmClosedLoop& L, const pm::CellBox& box) {
  const auto point = pm::FlCertifier(L.plant(), L.gains()).certify();
  ASSERT_TRUE(point);
  const pm::CellProof cell = pm::certify_cell(L.plant(), L.gains(), box, kInf);
  ASSERT_TRUE(cell.proven) << cell.refused;
  EXPECT_EQ(cell.low, point->low);
  EXPECT_EQ(cell.high, point->high);
  EXPECT_EQ(cell.pieces, 1);
}

// Every start in {-low, -low/2, high/2, high} converges for the loop of `plant` with gains K.
inline void expect_converges(const pm::Plant& plant, const RowVec4& K, double low, double high) {
  const pm::PmClosedLoop loop(plant, K);
  Integrator integ;
  for (double x0 : {-low, -0.5 * low, 0.5 * high, high}) {
    double s[4];
    loop.initial_state(x0, s);
    const RunResult r = integ.run(loop, s, IntegratorOptions{});
    EXPECT_EQ(r.outcome, Outcome::converged) << "eta " << plant.p.viscosity_pa_s << " S "
                                             << plant.p.slew_rate_m_per_s << " k " << plant.p.magnet_scale
                                             << " x0 " << x0;
  }
}

}  // namespace roasweep::pm_cell_test
