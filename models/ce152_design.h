// Seed 003's controller design space and gain replay (docs/design.md).
//
// Design space: the LQR cost of the seed, ∫ δx² + ρ δu² dt, extended by weights on the
// other two states, δ = (x, v_x, i) − equilibrium:
//   J = ∫ δx² + q_v δv² + q_i δi² + ρ δu² dt,   z = (log10 ρ, log10 q_v, log10 q_i);
// a weight coordinate at the lower end of its box means that weight is exactly 0, so
// z = (log10 ρ, lo, lo) is the seed's controller at ρ (the ρ family is the face q = 0 of
// the box, bit for bit). Every point maps to the stabilising LQR gain of the linearisation
// (engine/care.h); the plain and the feedback-linearised loop use that gain as the seed does.
#pragma once
#include <memory>
#include <vector>

#include "models/ce152.h"
#include "models/model.h"

namespace roasweep::ce152 {

// The LQR gain of J above for the weights q = (q_v, q_i) (each >= 0); q = 0 gives exactly
// lqr_gain(plant, rho).
RowVec3 lqr_gain_weighted(const Plant& plant, double rho, const double q[2]);

DesignSpace design_space(double rho);
std::vector<double> design_gains(const Plant& plant, const std::vector<double>& z);

// The gain vector K = (k_x, k_v, k_i) checked: three finite values with A − BK Hurwitz;
// throws InputError naming the eigenvalues otherwise.
RowVec3 checked_gains(const Plant& plant, const std::vector<double>& k);

}  // namespace roasweep::ce152
