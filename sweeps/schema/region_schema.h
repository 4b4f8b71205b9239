// The region file's groups (outputs/slice_file.h, format roasweep-region) from the engine's
// region results (engine/region.h): each analysis's attributes and columns (name, shape,
// type, SI unit, description, legend) declared here once, in the order they are written;
// the HDF5 layer writes whatever groups it is given.
#pragma once
#include <limits>
#include <string>

#include "engine/closed_loop.h"
#include "engine/region.h"
#include "outputs/slice_file.h"

namespace roasweep {

// Legends written with every Outcome / flag column.
std::string outcome_legend();  // "0 converged, 1 captured, 2 escaped, ..."
std::string ray_flag_legend(); // "1 limited, 2 not_interval, 4 solver_failure"

// The line search's results along the slice's first component, written with /slice.
struct SliceLine {
  double roa_x_L = std::numeric_limits<double>::quiet_NaN();  // SI, ≥ 0; NaN: not written
  double roa_x_H = std::numeric_limits<double>::quiet_NaN();
  double certified_low = std::numeric_limits<double>::quiet_NaN();   // SI, ≥ 0
  double certified_high = std::numeric_limits<double>::quiet_NaN();
};

// The results of one run; not owned, null: group not written.
struct RegionResults {
  const RaySlice* slice = nullptr;
  SliceLine line;  // extras of /slice
  const GridSlice* grid = nullptr;
  const MinDisplacement* min_displacement = nullptr;
  const BasinResult* basin = nullptr;
};

// The state block of `f` from a closed loop.
void set_state(RegionFile& f, const ClosedLoop& loop);

// Appends the groups of `r` to `f` (slice, grid, min_displacement, basin, in this order).
// InputError when the state block of `f` is incomplete or a result does not fit it.
void add_region_groups(RegionFile& f, const RegionResults& r);

}  // namespace roasweep
