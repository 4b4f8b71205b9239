#include "engine/closed_loop.h"

#include <cmath>
#include <stdexcept>

namespace roasweep {

void ClosedLoop::jacobian(const double*, double*) const {
  throw std::logic_error("ClosedLoop::jacobian called on a model without a Jacobian");
}

void ClosedLoop::abs_tol_scale(double* scale) const {
  for (int i = 0; i < dim(); ++i) scale[i] = 1.0;
}

std::vector<std::string> ClosedLoop::state_names() const {
  std::vector<std::string> names;
  for (int i = 0; i < dim(); ++i) names.push_back("x" + std::to_string(i));
  return names;
}

// ---- Arbitrary initial states.
void ClosedLoop::equilibrium_state(double* x) const { initial_state(0.0, x); }

void ClosedLoop::offset_state(const double* offset, double* x0) const {
  equilibrium_state(x0);
  for (int i = 0; i < dim(); ++i) x0[i] += offset[i];
}

std::vector<std::string> ClosedLoop::state_units() const {
  return std::vector<std::string>(static_cast<std::size_t>(dim()), "1");
}
// ---- end of the arbitrary-initial-state block.

}  // namespace roasweep
