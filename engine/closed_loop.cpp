#include "engine/closed_loop.h"

#include <cmath>
#include <stdexcept>

namespace roasweep {

void ClosedLoop::jacobian(const double*, double*) const {
  throw std::logic_error("ClosedLoop::jacobian called on a model without a Jacobian");
}

void ClosedLoop::equilibrium_state(double* x) const {
  for (int i = 0; i < dim(); ++i) x[i] = 0.0;
}

void ClosedLoop::abs_tol_scale(double* scale) const {
  for (int i = 0; i < dim(); ++i) scale[i] = 1.0;
}

std::vector<std::string> ClosedLoop::state_names() const {
  std::vector<std::string> names;
  for (int i = 0; i < dim(); ++i) names.push_back("x" + std::to_string(i));
  return names;
}

}  // namespace roasweep
