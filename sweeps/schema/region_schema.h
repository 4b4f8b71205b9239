// The region file's groups (outputs/slice_file.h, format roasweep-region) from the engine's
// region results (engine/region.h): each analysis's attributes and columns (name, shape,
// type, SI unit, description, legend) declared here once, in the order they are written;
// the HDF5 layer writes whatever groups it is given. Beside each group, its JSON view
// (`roasweep slice --json`, sweeps/cli/slice_views.h): the keys, each read from the group's
// columns and attributes in the form it states, so the file and the JSON report the same
// numbers.
#pragma once
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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

// How a JSON key shows the group's columns or attributes it is read from (its sources).
enum class JsonForm : std::uint8_t {
  value,           // as stored: a number (an integer for integer types), a text, or an array of them
  milli,           // SI × 1e3: thousandths of the unit (mm, mm/s, mA, mm*s)
  milli_squared,   // SI × 1e6: an area in thousandths of both components' units
  milli_units,     // the thousandths of SI unit texts ("m" -> "mm")
  outcome_names,   // Outcome codes as their names (-1: "mixed")
  ray_flag_texts,  // RayFlag bits as text ("limited+not_interval", "ok")
  outcome_counts,  // simulations per Outcome as an object {name: count}
  per_state_milli, // one value per state component as an object {x_mm: ..., v_x_mm_per_s: ...}
  fixed,           // no source: a value of the result not in the file (RegionJsonKey::fixed)
  given,           // no source: a value the caller knows (region_json's `given`), left out when absent
};

// One key of a group's JSON view. Several sources make a JSON array of them (one each).
struct RegionJsonKey {
  std::string key;  // state names and milli units resolved ("boundary_x_mm")
  std::vector<std::string> sources;
  JsonForm form = JsonForm::value;
  nlohmann::ordered_json fixed;  // JsonForm::fixed
};

// A group of the region file and its JSON view, keys in their order.
struct RegionView {
  RegionGroup group;
  std::vector<RegionJsonKey> json;
};

// The state block of `f` from a closed loop.
void set_state(RegionFile& f, const ClosedLoop& loop);

// The groups of `r` with their JSON views (slice, grid, min_displacement, basin, in this
// order), for the state block of `f`. InputError when that block is incomplete or a result
// does not fit it.
std::vector<RegionView> region_views(const RegionFile& f, const RegionResults& r);
// Appends the groups of region_views(f, r) to `f`.
void add_region_groups(RegionFile& f, const RegionResults& r);
// The JSON object of one view: each key in order from its sources, in its form, for the
// state block of `f`; the values of JsonForm::given keys from `given` (by key).
nlohmann::ordered_json region_json(const RegionView& v, const RegionFile& f,
                                   const std::map<std::string, nlohmann::ordered_json>& given = {});

}  // namespace roasweep
