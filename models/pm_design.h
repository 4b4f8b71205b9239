// Seed 000's controller design space and gain replay (docs/design.md).
//
// Design space: the LQR cost (8), x² + β ξ², extended by weights on the other three
// feedback-linearising coordinates (9), ζ = (x, v_x, ỹ, ṽ_y):
//   J = ∫ x² + q_v v_x² + q_y ỹ² + q_w ṽ_y² + β ξ² dt,
// coordinates z = (log10 β, log10 q_v, log10 q_y, log10 q_w); a weight coordinate at the
// lower end of its box means that weight is exactly 0, so z = (log10 β, lo, lo, lo) is the
// seed's controller at β: the family of (8) lies in the space. Every point maps to the
// stabilising LQR gain of the exactly linear FL loop (6) (engine/care.h).
#pragma once
#include <memory>
#include <vector>

#include "models/model.h"
#include "models/pm_levitation.h"

namespace roasweep::pm {

DesignSpace design_space(const Plant& plant, double beta);
std::vector<double> design_gains(const Plant& plant, const std::vector<double>& z);

// The closed loop of a gain vector K = (k1, k2, k3, k4) (u = −K ζ, SI: k1, k3 in m/m, k2, k4
// in s); throws InputError unless A − BK of (6) is Hurwitz.
std::shared_ptr<const ClosedLoop> close_with_gains(const Plant& plant, const std::vector<double>& k);

}  // namespace roasweep::pm
