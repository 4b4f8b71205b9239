// ROA' along a line: for each side of the equilibrium, bracket the first displacement
// whose simulation does not converge, then bisect to a tolerance (seed 000 §III-C).
//
// Plain path: scan outward from 0 in steps of scan_step until the first non-converging
// point (or scan_max), then bisect the last step. Fast path: given a hint (the boundary
// found for a neighbouring tuning or sweep point), probe the hint and expand a bracket
// geometrically around it, then bisect; tests check both paths agree to the tolerance.
//
// Interval check (optional, plain scan grid): all scan points inside the boundary must
// converge and none of the scan points beyond it, up to interval_check_factor × boundary,
// may converge; otherwise the converging set along the line is reported as not an interval.
//
// Evidence (ARCHITECTURE.md, "Evidence travels with every result"): each side says which
// run decided it — the run at the upper end of the final bracket, i.e. the first
// non-converging run just beyond the boundary — with its Outcome, end time and whether it
// left the model's valid range (EventSpec::Action::mark), whether any run inside the
// interval left it, and `horizon_limited` when the deciding run was undecided (the horizon,
// not the closed loop, ended it). Optionally undecided runs are re-run with a longer
// horizon before they are classified (extend_undecided), and roa_sensitivity() re-bisects
// each boundary under perturbed assumptions.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/integrator.h"
#include "engine/options.h"
#include "engine/outcome.h"

namespace roasweep {

// The in-class values are the project's defaults (the settings schema reads them; a model
// states its own scale: ModelSpec::default_tol, default_scan_step, default_scan_max).
struct RoaOptions {
  double tol = 1e-5;         // bisection tolerance, SI units of the line (m): 0.01 mm
  double scan_step = 2.5e-4; // scan resolution (m): 0.25 mm
  double scan_max = 0.05;    // largest displacement tried on each side (m)
  bool check_interval = true;
  double interval_check_factor = 2.0;
  // Re-run a run that ended undecided with extend_factor × its horizon, at most
  // extend_max times (default cap: 4² = 16 × IntegratorOptions::horizon_s), before its
  // Outcome is used. Each re-run starts again from the initial state.
  bool extend_undecided = true;
  double extend_factor = 4.0;
  int extend_max = 2;
  // Proven inner bounds (ClosedLoop::certified_interval, SI ≥ 0; 0: none): every
  // displacement up to start_low / start_high converges, so the plain scan of that side
  // starts beyond it and its scan points inside are counted converged without simulation.
  double start_low = 0.0, start_high = 0.0;
  // find_roa without a hint: take start_low/high from the loop's certified interval
  // (computed then; cached by the loop) and report it in RoaResult::certified.
  bool certify = true;
  // With certify: extend the certified interval by validated integration, at most this many
  // validated steps per side (ClosedLoop::certified_interval_extended); 0: no extension.
  long certify_extend_steps = 0;
  // With certify: the model's invariant sets of the SATURATED loop are candidates too
  // (ClosedLoop::certified_interval_saturated; seed 000: the Hu–Lin sector ellipsoid). Off by
  // default: it costs more than the rest of the certificate (docs/certificates.md).
  bool certify_saturated = false;
  // With certify and certify_saturated's candidates: the extension's pieces carried across the
  // saturation corner as segments (ClosedLoop::certified_interval_corner). Off by default.
  bool certify_corner = false;
  // With certify: the model's cover proof (ClosedLoop::certified_interval_cover; the em
  // models: a designed Lyapunov matrix and a cover of directions, 1-3 s per loop).
  bool certify_cover = false;

  // The numeric members with their valid ranges (engine/options.h), and the first violated
  // constraint: a range, scan_step <= scan_max, at most 1e6 scan points per side.
  static const std::vector<OptionField<RoaOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
};

inline const std::vector<OptionField<RoaOptions>>& RoaOptions::fields() {
  using O = RoaOptions;
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const std::vector<OptionField<O>> f = {
      {"tol", &O::tol, {1e-9, 1.0}},
      {"scan_step", &O::scan_step, {0, 1.0, true}},
      {"scan_max", &O::scan_max, {0, 10.0, true}},
      {"interval_check_factor", &O::interval_check_factor, {1, inf, true}},
      {"extend_factor", &O::extend_factor, {1, inf, true}},
      {"extend_max", &O::extend_max, {0, 16}},
      {"start_low", &O::start_low, {0, inf}},
      {"start_high", &O::start_high, {0, inf}},
      {"certify_extend_steps", &O::certify_extend_steps, {0, 1e8}},
  };
  return f;
}

inline std::optional<OptionViolation> RoaOptions::IsValid() const {
  if (auto v = check_fields(*this, fields(), "RoaOptions")) return v;
  using R = OptionViolation::Rule;
  if (scan_step > scan_max)
    return OptionViolation{.owner = "RoaOptions", .rule = R::at_most, .field = "scan_step", .value = scan_step,
                           .other = "scan_max", .other_value = scan_max};
  if (scan_max / scan_step > 1e6)
    return OptionViolation{.owner = "RoaOptions", .rule = R::ratio, .field = "scan_max",
                           .value = scan_max / scan_step, .other = "scan_step", .other_value = scan_step,
                           .limit = 1e6, .what = "scan points per side"};
  return std::nullopt;
}

// One simulation that decided something, as evidence.
struct RunEvidence {
  double displacement = 0.0;   // along the side (≥ 0, SI units of the line)
  Outcome outcome = Outcome::undecided;
  double t_end_s = 0.0;
  double horizon_s = 0.0;      // horizon of the run (after any extension)
  bool left_valid_range = false;  // RunResult::left_valid_range
  std::string event;           // stop event that ended the run ("" if none)
  bool threshold = false;      // that event is a stop threshold (EventSpec::threshold)
  std::string valid_range_event;  // first valid-range mark ("" if none)
};

struct RoaSide {
  double boundary = 0.0;       // converging up to here (≥ 0, to within tol)
  bool limited = false;        // every point up to scan_max converged: boundary = scan_max
  std::optional<bool> interval;  // set when the interval check ran
  double first_gap = 0.0;      // when not an interval: a converging point beyond the boundary
                               // (or a failing point inside it), signed
  Outcome outside_outcome = Outcome::undecided;  // how the first point outside ended
                                                 // (= decided->outcome when decided)
  // The run at the final bracket's upper end (boundary < displacement ≤ boundary + tol);
  // empty when the side is limited.
  std::optional<RunEvidence> decided;
  bool horizon_limited = false;          // decided->outcome == undecided
  bool threshold_limited = false;        // decided by a stop threshold (decided->threshold)
  double proven = 0.0;                   // the proven start of the scan (RoaOptions::start_*)
  bool inside_left_valid_range = false;  // some run at a displacement ≤ boundary left the
                                         // model's valid range
  long extended = 0;                     // runs re-run with a longer horizon
  long simulations = 0;                  // including the re-runs
};

struct RoaResult {
  RoaSide low;   // negative displacements: x_L = low.boundary
  RoaSide high;  // positive displacements: x_H = high.boundary
  OutcomeCounts counts;  // one final Outcome per initial state (re-runs not counted twice)
  long simulations() const { return counts.total(); }
  double payoff() const { return std::min(low.boundary, high.boundary); }  // P = min(x_L, x_H)
  bool horizon_limited() const { return low.horizon_limited || high.horizon_limited; }
  bool threshold_limited() const { return low.threshold_limited || high.threshold_limited; }
  std::optional<CertifiedInterval> certified;  // of the loop, when the search used it
};

struct RoaHint {
  double low = 0.0, high = 0.0;  // previous boundaries; 0 = none
};

RoaResult find_roa(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                   const RoaOptions& ropt, const RoaHint* hint = nullptr);

// The loop's certified interval as `ropt` asks for it (certify_extend_steps,
// certify_saturated; certify itself is the caller's test): the one find_roa reports.
std::optional<CertifiedInterval> certified_interval(const ClosedLoop& loop, const RoaOptions& ropt);

// The options of one classifying run under ropt: with extend_undecided (and early stop),
// the horizon extend_factor^extend_max × iopt's. A run ends at its first stop event or at
// convergence whatever the horizon, so this one run equals re-running an undecided run
// with the longer horizons; only runs still undecided at iopt's horizon go on.
IntegratorOptions classifying_options(const IntegratorOptions& iopt, const RoaOptions& ropt);

// One side only; `direction` is −1 or +1.
RoaSide find_roa_side(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                      const RoaOptions& ropt, int direction, double hint, OutcomeCounts& counts);

// --------------------------------------------------------------------------- sensitivity --

// One perturbed assumption: a closed loop (null: the nominal one) and solver options.
struct Perturbation {
  std::string name;                        // e.g. "horizon x2", "capture_distance x0.8"
  std::shared_ptr<const ClosedLoop> loop;  // null: the nominal loop
  IntegratorOptions iopt;
};

// The engine's own assumptions: horizon × 2 and tolerances (rtol, atol) ÷ 100. A model adds
// its own (stop thresholds as parameters, e.g. models/model.h assumption_perturbations()).
std::vector<Perturbation> solver_perturbations(const IntegratorOptions& iopt);

struct PerturbedRoa {
  std::string name;
  RoaSide low, high;  // boundary and its evidence under this perturbation
};

struct RoaSensitivity {
  std::vector<PerturbedRoa> perturbations;  // in the order given
  // max − min of each boundary over the nominal result and every perturbation (SI).
  double low_spread = 0.0, high_spread = 0.0;
  bool low_sensitive = false, high_sensitive = false;  // spread > RoaOptions::tol
  bool assumption_sensitive = false;                   // either side
  OutcomeCounts counts;
};

// Re-bisects each side of `nominal` (found for `loop` with `iopt`, `ropt`) under every
// perturbation, starting from the nominal final bracket [boundary, decided->displacement]:
// both ends are re-simulated; when the boundary has moved out of the bracket, a bracket is
// expanded geometrically from it (width doubling) and bisected to ropt.tol. A limited side
// is not re-bisected (its boundary is the scan limit under every perturbation).
RoaSensitivity roa_sensitivity(const ClosedLoop& loop, const RoaResult& nominal, Integrator& integ,
                               const IntegratorOptions& iopt, const RoaOptions& ropt,
                               const std::vector<Perturbation>& perturbations);

}  // namespace roasweep
