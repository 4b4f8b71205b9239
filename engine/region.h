// Beyond the ROA' line: the region of attraction in a plane through the
// equilibrium (rays or a quadtree grid), the smallest displacement that is lost over
// quasi-random directions of the full state, and the basin-stability fraction of a box.
// Model-agnostic: every analysis starts the closed loop from ClosedLoop::offset_state
// (equilibrium + offset, SI) and counts only Outcome::converged as inside.
//
// Scaled coordinates: component i of an offset is measured in its reference magnitude
// s_i (e.g. 1 mm for x, 10 mm/s for v_x): z_i = offset_i / s_i. Rays, radii and the unit
// sphere live in z, so a plane of a position and a velocity is isotropic.
//
// Determinism: every function splits its work into jobs that depend only on their index
// (one ray, one grid vertex, one block of Monte Carlo samples) and runs them over the
// engine scheduler (engine/scheduler.h, one Integrator per thread); results are collected
// by index, so they are bit-identical for any thread count. Basin samples come from a
// counter-based generator (Philox4x32-10 of (seed, sample index)), so a fraction is also
// identical for any split into sample ranges (shards) and any resume.
//
// Bad input throws InputError (engine/error.h) with one line naming the value and the
// allowed range.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/integrator.h"
#include "engine/options.h"
#include "engine/outcome.h"

namespace roasweep {

inline constexpr double kRegionNaN = std::numeric_limits<double>::quiet_NaN();

// How an analysis runs its jobs: over `threads` OpenMP threads (0: omp_get_max_threads),
// one Integrator per thread; or, when `integrator` is set, serially on that one (inside a
// sweep job that already owns an Integrator). The results are the same either way.
struct RegionExec {
  int threads = 0;
  Integrator* integrator = nullptr;
};

// ------------------------------------------------------------------------- one ray --

// The search along one ray from the equilibrium, in scaled radius (units of the reference
// magnitudes). The algorithm of the ROA' line search (engine/roa_search.h, plain path):
// scan outward to the first start that does not converge, bisect that step to `tol`, then
// scan on beyond the boundary up to beyond_factor × boundary: a start there that converges
// is a second crossing, the ray is flagged not_interval.
// Scan points: r_k = k·scan_step while scan_growth·r_k ≤ scan_step, then growing
// geometrically by the factor (1 + scan_growth) (capped at scan_max). scan_growth = 0 is the
// ROA' scan exactly; the default 0.1 keeps it up to 10 scan steps (2.5 reference units) and
// then spends about 10 % of the radius per step on the long thin tongues a plane of a
// position and a velocity has (vacuum loop: 2460 → see bench/README.md simulations per
// 64-ray slice).
struct RaySearchOptions {
  double scan_step = 0.25;    // scaled (with a 1 mm scale: 0.25 mm, ROA' default)
  double scan_growth = 0.1;   // relative scan step beyond 1/scan_growth steps; 0: linear
  double scan_max = 50.0;     // scaled
  double tol = 0.01;          // scaled bisection tolerance
  double beyond_factor = 2.0; // second-crossing scan up to this × boundary (≥ 1)
  double scan_point(long k) const;  // r_k (k ≥ 1), not capped

  // The numeric members with their valid ranges (engine/options.h), and the first violated
  // constraint: a range, tol <= scan_step <= scan_max, at most 1e7 scan steps to scan_max.
  static const std::vector<OptionField<RaySearchOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
  void validate() const;      // require_valid(*this): InputError naming the member
};

enum RayFlag : std::uint8_t {
  kRayLimited = 1,        // every start up to scan_max converged: radius = scan_max
  kRayNotInterval = 2,    // a start beyond the boundary converged again (second crossing)
  kRaySolverFailure = 4,  // a simulation on this ray ended in solver_failure
};
std::string ray_flags_text(std::uint8_t flags);  // "limited+not_interval", "ok"

struct RayResult {
  double radius = 0.0;  // scaled: every scanned start up to here converged, within tol
  Outcome outcome = Outcome::converged;  // how the nearest failing start beyond ended
                                         // (converged when limited)
  std::uint8_t flags = 0;
  double lost = kRegionNaN;  // scaled radius of the nearest start beyond that did not converge
                             // (radius < lost <= radius + tol; NaN when limited)
  double gap = kRegionNaN;  // not_interval: a converging scaled radius beyond the boundary
  OutcomeCounts counts;     // the simulations of this ray
};

// -------------------------------------------------------------------- ray slices --

// The index of the state component called `name` (ClosedLoop::state_names()); InputError
// naming it and the model's state names otherwise.
int state_component(const ClosedLoop& loop, const std::string& name);
// Default reference magnitudes from the state units (SI): m → 1 mm, m/s → 10 mm/s,
// A → 10 mA, m*s → 1e-5 m s (a lead compensator's state ξ ≈ e/p), anything else 1.
std::vector<double> default_reference_scales(const ClosedLoop& loop);

// A plane through the equilibrium spanned by two distinct state components, with their
// reference magnitudes (SI units of the components, > 0).
struct PlaneSpec {
  int comp_a = 0, comp_b = 1;
  double scale_a = 1e-3, scale_b = 1e-2;

  // The members with their ranges (components ≥ 0, scales > 0) and the first violated one.
  static const std::vector<OptionField<PlaneSpec>>& fields();
  std::optional<OptionViolation> IsValid() const;
  // IsValid, then what needs the state's dimension: both components < dim and distinct.
  void validate(int dim) const;
};

struct SliceOptions {
  PlaneSpec plane;
  int rays = 64;  // ≥ 4; ray k at angle 2πk/rays from +a towards +b (scaled coordinates),
                  // so for an even count ray 0 is +a and ray rays/2 is −a
  RaySearchOptions search;

  // rays with its range, then the plane's and the search's constraints (engine/options.h).
  static const std::vector<OptionField<SliceOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
  void validate(int dim) const;  // IsValid, then the plane's components against dim
};

struct RaySlice {
  PlaneSpec plane;
  RaySearchOptions search;
  std::vector<double> angle;       // rad, per ray
  std::vector<RayResult> ray;
  // Boundary polygon (ray order): the offsets of the ray boundaries from the equilibrium,
  // SI units of comp_a and comp_b.
  std::vector<double> boundary_a, boundary_b;
  OutcomeCounts counts;            // all simulations, summed in ray order
  double area() const;             // polygon area, SI (unit of a × unit of b)
  double area_scaled() const;      // polygon area in scaled coordinates
};

RaySlice ray_slice(const ClosedLoop& loop, const IntegratorOptions& iopt,
                   const SliceOptions& opt, const RegionExec& exec = {});

// ---------------------------------------------------------------- quadtree grid --

// A box of the plane (SI offsets from the equilibrium) classified by Outcome on a coarse
// grid, then refined: every leaf cell whose perimeter samples (its corners and any vertex
// of a finer neighbour on its edges) differ is split in four, round after round, until no
// leaf can be split or the leaves are 1/2^levels of a coarse cell. Features smaller than a
// coarse cell that no coarse vertex sees are not found (as with any grid).
struct GridOptions {
  PlaneSpec plane;  // components; the scales only scale area_scaled
  double a_lo = -3e-3, a_hi = 3e-3;  // SI, a_lo < a_hi
  double b_lo = -3e-2, b_hi = 3e-2;  // SI
  int coarse = 16;  // coarse cells per side (1..1024)
  int levels = 4;   // refinement levels (0..12); coarse·2^levels ≤ 65536
  // false: refine where converged meets not converged (the region's boundary);
  // true: also between two different failing Outcomes (e.g. captured / escaped).
  bool split_on_outcome = false;

  // The box (finite), coarse and levels with their ranges, then a_lo < a_hi, b_lo < b_hi,
  // coarse·2^levels ≤ 65536 (named as the range of levels) and the plane's constraints.
  static const std::vector<OptionField<GridOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
  void validate(int dim) const;  // IsValid, then the plane's components against dim
};
// Smallest number of levels whose finest cells are no larger than `resolution` (SI) along
// a, and `resolution_b` along b; InputError if that needs more than 12 levels.
int grid_levels_for_resolution(const GridOptions& opt, double resolution_a, double resolution_b);

struct GridCell {
  std::int32_t i = 0, j = 0, size = 0;  // lower-left vertex and edge, finest-lattice units
  std::int8_t outcome = -1;             // the Outcome all perimeter samples share, −1 if not
  std::int8_t converged_corners = 0;    // 0..4
  bool boundary = false;                // perimeter samples both converged and not
};

struct GridSlice {
  GridOptions opt;
  int n = 0;  // finest lattice: n cells per side, vertices (i, j) ∈ [0, n]²
  // Every evaluated vertex in evaluation order (round by round, sorted within a round).
  std::vector<std::int32_t> point_i, point_j;
  std::vector<Outcome> point_outcome;
  std::vector<GridCell> leaves;  // sorted by (j, i)
  int rounds = 0;
  OutcomeCounts counts;
  double a_of(std::int32_t i) const;  // SI offset of lattice index i along a
  double b_of(std::int32_t j) const;
  double cell_area(const GridCell& c) const;  // SI
  // Area of the converged set, SI: inner = leaves whose samples all converged; outer = inner
  // + boundary leaves; estimate = Σ leaf area × converged corners / 4.
  double area_inner() const;
  double area_outer() const;
  double area_estimate() const;
  // Converged vertices on the box's edge (i or j at 0 or n): the converged set reaches the
  // box, so it may extend beyond it and the areas are of the part inside (lower bounds).
  long clipped_vertices() const;
};

GridSlice grid_slice(const ClosedLoop& loop, const IntegratorOptions& iopt,
                     const GridOptions& opt, const RegionExec& exec = {});

// --------------------------------------------------- smallest lost displacement --

// Directions on the unit sphere of the displaced components (scaled coordinates): the
// first `directions` points of the Halton sequence (bases 2, 3, 5, ..., indices 1, 2, ...)
// mapped to normal deviates by Box–Muller and normalised, preceded by ±e_i of every
// displaced component when include_axes (so the result is never larger than the ROA'
// line's radius on the axes). Along each direction the boundary radius is found as for a
// ray; the minimum over directions is the smallest displacement that is lost.
//
// Local refinement (refine_starts > 0): sampling directions gives an upper bound on the
// minimum that is only as good as the sample. From each of the refine_starts sampled
// directions of smallest radius (ties: lower index) a derivative-free pattern search on the
// sphere follows: with the current direction d (radius r) and an orthonormal basis t_1..t_{m−1}
// of the tangent space at d (Gram–Schmidt of the displaced axes projected onto it, in axis
// order), the 2(m−1) polls d' = normalise(cos h·d ± sin h·t_j) are tried in order; a poll
// whose start at radius r does not converge gets the full ray search, and it replaces d when
// its radius is smaller (first improvement). A sweep of polls without improvement halves
// h. The search ends when h·r ≤ tol (the step on the sphere is below the radial tolerance),
// or after refine_max_probes simulations. Each start is one job: deterministic and
// independent of the thread count. The result is the smallest radius found over the sample
// and the refined directions: the radius of a start that converged with a failing start
// within tol beyond it — an upper bound on the true smallest lost displacement (a smaller
// one may lie in a direction neither the sample nor the local searches reached).
struct MinDisplacementOptions {
  std::vector<double> scales;  // per state component, SI, ≥ 0; 0: component not displaced
  int directions = 256;        // quasi-random directions (≥ 0; total ≥ 1)
  bool include_axes = true;
  int refine_starts = 4;       // local searches from the best sampled directions (0: none)
  double refine_step = 0.25;   // initial pattern step h on the sphere, rad (0, π/2]
  int refine_max_probes = 400; // simulations per local search at most
  RaySearchOptions search;

  // The numeric members with their ranges, then the search's constraints (engine/options.h).
  static const std::vector<OptionField<MinDisplacementOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
  // IsValid, then what needs the state: one scale per component (finite, ≥ 0, one > 0, at
  // most 32 displaced), and a direction to search (directions > 0 or the axes).
  void validate(int dim) const;
};

// One local search from a sampled direction.
struct RefinedDirection {
  int start = -1;                 // index of the sampled direction it started from
  std::vector<double> direction;  // the best direction it reached (dim values, unit, scaled)
  RayResult ray;                  // its ray search
  int moves = 0;                  // accepted improvements
  double step = 0.0;              // the pattern step h at the end, rad
  bool converged = false;         // ended by h·r ≤ tol (false: by refine_max_probes)
  OutcomeCounts counts;           // every simulation of this search
};

struct MinDisplacement {
  MinDisplacementOptions opt;
  int dim = 0;
  std::vector<double> direction;  // rows of dim values: unit vectors in scaled coordinates
  std::vector<RayResult> ray;
  int argmin = -1;                   // the sampled direction of the smallest radius (first on ties)
  double sample_min_radius = kRegionNaN;  // its radius, scaled: the minimum over the sample alone
  std::vector<RefinedDirection> refined;  // the local searches, in start order
  int min_refined = -1;              // the local search that found the minimum (-1: the sample)
  double min_radius = kRegionNaN;    // scaled: smallest radius found (an upper bound, see above)
  std::vector<double> min_direction; // its unit direction (dim values, scaled)
  RayResult min_ray;                 // its ray search (outcome: how the failing start ended)
  std::vector<double> min_offset;    // SI offset of that boundary point (dim values)
  OutcomeCounts counts;              // the sample's and the local searches' simulations
  int directions() const { return static_cast<int>(ray.size()); }
};

MinDisplacement min_displacement(const ClosedLoop& loop, const IntegratorOptions& iopt,
                                 const MinDisplacementOptions& opt, const RegionExec& exec = {});
// The direction set alone (rows of dim values), for replay and tests.
std::vector<double> sphere_directions(const MinDisplacementOptions& opt, int dim);

// ----------------------------------------------------------- basin stability --

// Monte Carlo over a box of offsets from the equilibrium (SI): sample k has component i at
// low_i + u_{k,i} (high_i − low_i), u from Philox4x32-10 with key = seed and counter =
// (k, i/2): any sample can be replayed from (seed, k). A component with low = high is fixed.
struct BasinOptions {
  std::vector<double> low, high;  // dim() values each; low ≤ high, at least one low < high
  long samples = 1000;            // ≥ 1
  std::uint64_t seed = 1;

  // samples with its range (engine/options.h); the box is checked against the state by validate.
  static const std::vector<OptionField<BasinOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
  // IsValid, then the box: dim finite values per end, low ≤ high, at least one low < high.
  void validate(int dim) const;
};

struct BasinResult {
  BasinOptions opt;
  long begin = 0, end = 0;            // the samples [begin, end) this result covers
  std::vector<Outcome> outcome;       // per sample, index begin + k
  OutcomeCounts counts;
  long samples() const { return end - begin; }
  long converged() const { return counts[Outcome::converged]; }
  double fraction() const;            // converged / samples
  // Wilson score interval at 95 % (z = 1.959963984540054).
  double wilson_low() const;
  double wilson_high() const;
};

// Samples [begin, end) of opt (end < 0: opt.samples); 0 ≤ begin ≤ end ≤ opt.samples.
BasinResult basin_fraction(const ClosedLoop& loop, const IntegratorOptions& iopt,
                           const BasinOptions& opt, const RegionExec& exec = {},
                           long begin = 0, long end = -1);
// Joins results of adjacent sample ranges (any order); throws InputError on a gap or
// overlap, or parts of different boxes, sample counts or seeds. Equal to the result of the
// whole range, sample by sample.
BasinResult merge_basin(std::vector<BasinResult> parts);
// The offset of sample `index` (dim values).
void basin_sample(const BasinOptions& opt, long index, double* offset);

struct WilsonInterval {
  double low = 0, high = 0;
};
WilsonInterval wilson_interval(long successes, long n, double z = 1.959963984540054);

// Philox4x32-10 (Salmon et al., SC'11; Random123): 4 words of output for a counter and key.
std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> ctr,
                                           std::array<std::uint32_t, 2> key);

// --------------------------------------------------------- per-point scalars --

// Scalar summaries of the analyses for one sweep point (NaN / 0 where an analysis did not
// run). Units: SI; radii in scaled units (reference magnitudes, dimensionless).
struct RegionSummary {
  double slice_area = kRegionNaN;         // ray polygon area, unit of a × unit of b
  double slice_area_scaled = kRegionNaN;  // the same in scaled coordinates
  double slice_min_radius = kRegionNaN;   // smallest ray radius, scaled
  double slice_max_radius = kRegionNaN;   // largest ray radius, scaled
  long slice_rays_not_interval = 0, slice_rays_limited = 0;
  double grid_area = kRegionNaN, grid_area_inner = kRegionNaN, grid_area_outer = kRegionNaN;
  double min_displacement = kRegionNaN;   // scaled radius
  int min_displacement_direction = -1;    // index into the direction set (best sampled)
  int min_displacement_outcome = -1;      // Outcome of the failing start that decided it
  double min_displacement_sampled = kRegionNaN;  // the sample's minimum before refinement
  std::vector<double> min_displacement_offset;   // SI offset of the minimiser (dim values)
  std::vector<double> min_displacement_state;    // equilibrium + that offset (SI; set by the
                                                 // caller, who has the loop)
  long grid_clipped_vertices = 0;         // GridSlice::clipped_vertices
  std::vector<double> grid_box;           // a_lo, a_hi, b_lo, b_hi (SI) the grid used
  double basin_fraction = kRegionNaN, basin_low = kRegionNaN, basin_high = kRegionNaN;
  long basin_samples = 0;
  std::vector<double> basin_box_low, basin_box_high;  // the box sampled (SI, dim values)
  // The result is limited by what the analysis looked at, not by the region: a slice ray
  // converged up to scan_max (the area is a lower bound), the grid's converged set reaches
  // its box (the areas are of the part inside), the smallest lost displacement found no lost
  // start up to scan_max, or the basin box does not contain ROA' along the line (set by the
  // caller, who knows ROA').
  bool region_limited = false;
  std::uint8_t ray_flags = 0;  // OR of every ray's flags (RayFlag) of the analyses summarised
  OutcomeCounts counts;        // simulations of the analyses summarised
};
void summarize(const RaySlice& s, RegionSummary& out);
void summarize(const GridSlice& g, RegionSummary& out);
void summarize(const MinDisplacement& m, RegionSummary& out);
void summarize(const BasinResult& b, RegionSummary& out);

}  // namespace roasweep
