// One point of a sweep (or one `roasweep roa` call): build the model, optionally optimise
// its tuning parameter, find ROA', and collect everything a report needs.
#pragma once
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "engine/design.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "engine/tuning.h"
#include "models/model.h"
#include "sweeps/run/analysis.h"

namespace roasweep {

struct SolveSettings {
  IntegratorOptions integ;
  RoaOptions roa;
  TuningOptions tuning;
  bool optimize = true;      // optimise the tuning parameter (β) when the model has one
  double fixed_tuning = 0;   // used when !optimize (0: the model's default)
  // The controller as a gain vector (ModelSpec::gain_names, System::close_gains): when
  // given, it replaces the tuning (a designed controller replayed; docs/design.md).
  std::vector<double> gains;
  bool sensitivity = false;  // re-bisect each boundary under perturbed assumptions
  AnalysisSettings analysis;  // [analysis]: what the point computes after ROA'
  // Threads of the [analysis] of one point (Python roa(threads=N)); 0: serially on the
  // point's Integrator (a sweep job). Results do not depend on it.
  int analysis_threads = 0;
  double max_simulations = 1e9;  // refuse a computation estimated above it (sweeps/run/work_estimate.h)
  // [controller] tuning = "design": the point's controller is designed (sweeps/run/design_point.h,
  // docs/design.md) from the model's tuned one; the result is the designed controller's.
  bool design = false;
  DesignOptions design_options;
  // [roa] certify_cells (a sweep only): each point also proves the certified interval of
  // the parameter cell between the next lower value of `cell_axis` and its own, with its
  // own controller (sweeps/run/cell.h). The axis (a real-valued model parameter) and its
  // distinct values in ascending order (SI) come from the sweep's config.
  bool certify_cells = false;
  std::string cell_axis;
  std::vector<double> cell_values;

  // Its own numeric members (engine/options.h), and the first violated constraint: its
  // own, then integ's, roa's and tuning's (their members named "roa.scan_step", ...).
  static const std::vector<OptionField<SolveSettings>>& fields();
  std::optional<OptionViolation> IsValid() const;
};

// Status bits of a point (0 = ok), as written to results files. Any bit set is a flag on
// the result; the flags whose point has no valid result (StatusBitInfo::fails) make `roa`,
// `slice` and `run` exit 1, the others are information (exit 0) unless named by --fail-on.
enum StatusBits : int {
  kStatusOk = 0,
  kStatusSettlingInfeasible = 1,  // no tuning in the bounds met the settling constraint
  kStatusNotInterval = 2,         // converging set along the line is not an interval
  kStatusScanLimit = 4,           // a side converged up to scan_max (boundary is a lower bound)
  kStatusSolverFailure = 8,       // some simulations ended in solver_failure
  kStatusError = 16,              // the point could not be evaluated (message says why)
  kStatusHorizonLimited = 32,     // a boundary was decided by a run undecided at the horizon
  kStatusThresholdLimited = 64,   // a boundary was decided by a stop threshold (a distance cut,
                                  // a travel bound), not by the closed loop
  kStatusExtrapolated = 128,      // a run inside ROA' (whose convergence the interval claims)
                                  // left the model's valid range (force extrapolated)
  kStatusAssumptionSensitive = 256,  // a boundary moved by more than the bisection tolerance
                                     // under a perturbed assumption (sensitivity)
  kStatusRegionLimited = 512,  // an [analysis] result is limited by its scan limit or box, not
                               // by the region (areas are lower bounds; RegionSummary)
};
// Bit k's name and meaning, in bit order (the one list the text, JSON, HDF5 legend and
// `info` use).
struct StatusBitInfo {
  int bit;
  const char* name;
  const char* meaning;
  // The point has no valid result (a run could not be completed, the point could not be
  // evaluated): the commands exit 1. The other flags qualify a valid result (a bound, what
  // decided it, the model's range) and are information: exit 0 unless --fail-on names them.
  bool fails = false;
};
const std::vector<StatusBitInfo>& status_bits();
std::string status_text(int status);  // "ok" or "a+b"

// The exit rule of the commands that report points (roa, slice, run): the bits that fail.
int failing_status_bits();
// --fail-on's value: a comma-separated list of flag names (or `any`) -> their bits, added to
// the failing ones. Throws InputError naming `flag`, the bad name and the allowed names.
int parse_fail_on(const std::string& text, const std::string& flag = "--fail-on");
// 0, or 1 when `status` (the union of the points' bits) has a failing bit or one of `fail_on`.
int exit_status_for(int status, int fail_on);
// The exit rule as text for --help: every flag, whether it fails, what it means.
std::string status_exit_help();

// What a designed point (SolveSettings::design) reports beside the designed controller's own
// result: the tuned controller it started from (the incumbent), the search's summary, and
// the check of its ROA' re-bisected with the solver's and the bisection's tolerances ÷ 100.
struct DesignSummary {
  std::string objective = "P";       // what was maximised (sweeps/run/design_point.h)
  std::string objective_is = "sample";  // what its value is: sample, upper_bound, lower_bound
  double objective_value = 0.0, tuned_objective_value = 0.0;  // SI of the objective
  std::vector<std::string> names;    // design coordinates
  std::vector<double> z;             // the chosen coordinates
  // The tuned controller (β* optimised, the fixed tuning, or the printed compensator).
  double tuned_tuning = 0.0;         // NaN when the model has no tuning
  bool tuned_feasible = false;
  double tuned_x_L = 0.0, tuned_x_H = 0.0, tuned_settling_s = 0.0;
  int tuned_status = 0;
  std::vector<double> tuned_gains;
  long candidates = 0, rounds = 0, search_simulations = 0;
  bool kept_tuned = false, fell_back = false;
  // The check: each decided boundary re-bisected from its bracket with rtol, atol and the
  // bisection tolerance ÷ 100; agrees when both move by at most the bisection tolerance.
  bool checked = false;
  double check_x_L = 0.0, check_x_H = 0.0;
  bool check_agrees = false;
};

// A sweep point's parameter cell (SolveSettings::certify_cells; sweeps/run/cell.h): the
// cell [lo, hi] along the cell axis, hi the point's own value and lo the next lower axis
// value, proven with the point's controller; or why there is none.
struct SweepCell {
  enum class Status { proven = 0, refused = 1, not_applicable = 2 };
  Status status = Status::not_applicable;
  double lo = NAN, hi = NAN;      // SI; NaN: no cell
  double low = NAN, high = NAN;   // the certified interval for every value of the cell (SI); NaN: none
  int pieces = 0;                 // sub-ranges of the proof
  long boxes = 0;                 // slabs of its covers
  std::string proof;              // what was proven (proven)
  std::string reason;             // why not (refused: the prover's message; not_applicable)
  double wall_s = 0.0;            // the cell proof's time
};

struct PointResult {
  std::vector<double> derived;  // values of ModelSpec::derived, in its order (SI)
  bool tunable = false;
  bool optimized = false;      // the tuning parameter was optimised (not fixed)
  double tuning = 0.0;
  bool feasible = true;
  double settling_s = 0.0;
  std::vector<double> gains;
  RoaResult roa;                            // roa.certified: the proven inner interval
  std::optional<RoaSensitivity> sensitivity;  // when SolveSettings::sensitivity
  OutcomeCounts counts;
  double wall_s = 0.0;
  std::optional<PaperRoa> paper;
  std::string convergence;
  std::string valid_range;     // ClosedLoop::describe_valid_range ("" if the model states none)
  std::string solver_message;  // first solver_failure message, if any
  std::string error;           // when kStatusError
  std::optional<RegionSummary> region;  // the [analysis] summary (none for analysis = roa)
  std::optional<DesignSummary> design;  // when SolveSettings::design
  std::optional<SweepCell> cell;        // when SolveSettings::certify_cells (a sweep's point)
  int status = kStatusOk;
};

// Throws InputError for parameters the model rejects; solver problems are recorded in the
// result, not thrown.
PointResult solve_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                        const SolveSettings& settings, Integrator& integ);
// The same with the System spec.build(params, data) gave (built once by the caller, e.g. a
// sweep's point check); `data` still serves the assumption perturbations' systems.
PointResult solve_point(const ModelSpec& spec, const System& system, const ParamValues& params,
                        const DataSource& data, const SolveSettings& settings, Integrator& integ);

// SolveSettings as constructed (the project's defaults) with the model's scale: its ROA'
// tolerance and scan (ModelSpec) and its tuning's search bounds (TuningSpec).
SolveSettings default_settings(const ModelSpec& spec);

}  // namespace roasweep
