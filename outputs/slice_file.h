// The region file (HDF5): one ray slice, grid slice, smallest-lost-displacement
// or basin-fraction result (or several of them) of one closed loop, format "roasweep-region"
// version 1. Pure data: it writes named groups of attributes and columns (the region schema,
// sweeps/schema/region_schema.h, builds them from the engine's results) and never simulates. Layout (SI units everywhere; every dataset has `units` and `description`
// attributes; per-component vectors carry their component units comma-joined):
//
//   /                       root attributes: format, format_version, analyses ("slice",
//                           "grid", "min_displacement", "basin", '+'-joined), then the
//                           caller's provenance as for results files (program,
//                           program_version, git_commit, date_utc, host, threads, model,
//                           model_source, parameters, ...)
//   /state/names, units     the closed loop's state components (strings, dim)
//   /state/equilibrium      the equilibrium the offsets are measured from (dim)
//   /model                  attributes: the caller's fixed model parameters (optional)
//   /slice/                 attributes: comp_a, comp_b, name_a, name_b, unit_a, unit_b,
//                           scale_a, scale_b (reference magnitudes, SI), rays, scan_step,
//                           scan_growth, scan_max, tol, beyond_factor (scaled units), area
//                           (SI), area_units, area_scaled, simulations
//     angle                 rad, ray k at 2πk/rays from +a towards +b (scaled coordinates)
//     radius                scaled radius of each ray's boundary ("1": reference magnitudes)
//     lost                  scaled radius of the nearest failing start beyond it (NaN: limited)
//     outcome               int8: the Outcome that decided each ray; attribute `legend`
//     flags                 int8: RayFlag bits; attribute `legend`
//     gap                   scaled radius of a converging start beyond the boundary (NaN)
//     simulations           int64 per ray
//     boundary_a, boundary_b   the boundary polygon, SI offsets of components a and b
//     limited               int8 per ray: 1 if it converged up to scan_max (a lower bound);
//                           attributes rays_limited, area_kind (boundary | lower_bound)
//     outcome_counts        int64 (6): simulations per Outcome; attribute `legend`
//     roa_x_L, roa_x_H      (optional) ROA' = [−x_L, x_H] of the line search at the same
//                           settings, SI, both ≥ 0, along component a
//     certified_low, certified_high   (optional) a certified inner interval along
//                           component a, [−certified_low, certified_high], SI, both ≥ 0
//   /grid/                  attributes: comp_a, comp_b, name_a, name_b, unit_a, unit_b,
//                           a_lo, a_hi, b_lo, b_hi (SI), coarse, levels, n, rounds,
//                           split_on_outcome, area_inner, area_outer, area_estimate (SI),
//                           area_units, simulations, clipped_vertices (converged vertices on
//                           the box's edge), area_kind (boundary | lower_bound)
//     point_a, point_b, point_outcome   every evaluated vertex (SI offsets; int8)
//     leaf_a_lo, leaf_a_hi, leaf_b_lo, leaf_b_hi   the leaf cells (SI offsets)
//     leaf_outcome          int8: the Outcome all perimeter samples share, −1 if not
//     leaf_boundary         int8: 1 if converged and not converged samples meet in the cell
//     leaf_converged_corners   int8, 0..4
//     outcome_counts
//   /min_displacement/      attributes: directions, include_axes, the ray search settings,
//                           min_radius (scaled; the smallest found, an upper bound on the
//                           true minimum), min_radius_kind, sampled_min_radius, argmin,
//                           min_refined, refine_*, min_outcome, simulations
//     scales                SI reference magnitudes per component (0: not displaced)
//     direction             (n, dim) unit vectors in scaled coordinates
//     radius, outcome, flags, gap, simulations   per direction, as for /slice
//     min_offset            SI offset of the smallest lost displacement's boundary point
//     min_direction, min_state   its unit direction; equilibrium + min_offset (SI)
//     refined_start, refined_radius, refined_moves, refined_converged,
//     refined_simulations, refined_direction   the local searches
//     outcome_counts
//   /basin/                 attributes: seed (decimal text, uint64), samples (of the whole
//                           run), begin, end, converged, fraction, ci_low, ci_high (Wilson),
//                           confidence (0.95), generator
//     low, high             the box, SI offsets per component
//     sample_outcome        int8 per sample begin..end−1
//     outcome_counts
#pragma once
#include <string>
#include <vector>

#include "outputs/h5.h"
#include "outputs/results_file.h"

namespace roasweep {

inline constexpr const char* kRegionFormat = "roasweep-region";
inline constexpr int kRegionFormatVersion = 1;

// One dataset of a group: values (SI) of the given shape ({}: a scalar), its type, its
// `units` and `description` attributes and, if not empty, its `legend` attribute.
struct RegionColumn {
  std::string name;
  std::vector<hsize_t> dims;
  std::vector<double> values;
  h5::DType type = h5::DType::f64;
  std::string units, description, legend;
};

// One group of the file (/slice, /grid, /min_displacement, /basin): its attributes and
// columns, written in this order.
struct RegionGroup {
  std::string name;
  std::vector<ResultAttr> attrs;
  std::vector<RegionColumn> columns;
};

// What one region file holds.
struct RegionFile {
  std::vector<ResultAttr> root;    // provenance (the caller's, as for results files)
  std::vector<ResultAttr> model;   // /model attributes (may be empty)
  std::vector<std::string> state_names, state_units;  // ClosedLoop::state_names/units
  std::vector<double> equilibrium;                    // ClosedLoop::equilibrium_state
  std::vector<RegionGroup> groups;  // the analyses, root attribute `analyses` their names
};

// InputError unless the state block is complete (names, units and equilibrium of one size).
void check_state_block(const RegionFile& f);

// The complete file as bytes (HDF5, built in memory). Throws std::runtime_error naming the
// object on an HDF5 failure, InputError when the state block is incomplete.
// `name` names the in-memory HDF5 file (and its messages).
std::string region_file_image(const RegionFile& f, const std::string& name = "region.h5");
// Writes it atomically (outputs/results_file.h write_image_atomically).
void write_region_file(const std::string& path, const RegionFile& f);

}  // namespace roasweep
