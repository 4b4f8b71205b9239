// The defaults of System's design interface (models/model.h): no design space.
#include "engine/error.h"
#include "models/model.h"

namespace roasweep {

std::shared_ptr<const ClosedLoop> System::close_gains(const std::vector<double>&) const {
  throw InputError("gains: this model's controller cannot be given as a gain vector");
}

std::optional<DesignSpace> System::design_space(double) const { return std::nullopt; }

std::vector<double> System::design_gains(const std::vector<double>&) const {
  throw InputError("this model has no controller design space");
}

}  // namespace roasweep
