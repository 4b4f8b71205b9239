// Controller tuning by simulation (seed 000 §III-C): maximise the payoff
// P = min(x_L, x_H) over a scalar tuning parameter θ > 0 (β for seed 000), searched in
// log θ, subject to a settling-time constraint T(θ) ≤ T_s.
//
// Settling time: simulate from the small displacement `x0` along the ROA' line; T is the
// last time the deviation ‖x(t) − x_e‖ is above `fraction` × its initial value (sampled
// every `sample_dt` from CVODE's dense output over `horizon`); +∞ if it is still above at
// the horizon or the run does not converge. One definition with two readings of "the state
// vector's magnitude" (seed 000 §III-C), the same for every model (SettlingNorm):
//   state_si  the Euclidean norm of the whole closed-loop state deviation in SI units
//             (ClosedLoop::equilibrium_state), the literal reading;
//   position  |x_k − x_e,k| of the line's component k (ClosedLoop::line_component).
//
// Optimisers (deterministic; TuningOptions::search). Both use a coarse grid of
// `grid_per_decade` points per decade over [lo, hi], refine around the best feasible grid
// point on its neighbouring grid cells to `log10_tol`, and end with the plain ROA' search
// (scan and interval check, the caller's RoaOptions) at θ*, which is the reported ROA'.
//  * classic (the original search): every grid point gets a settling run and, when
//    feasible (T ≤ T_s), an ROA' search warm-started from the nearest evaluated θ; then
//    golden-section search on P with such evaluations. ~406 simulations per fig5 point.
//  * fast (default): P is compared on the lattice of displacements k·q (q = tol ×
//    lattice_fraction): Λ(θ) = the largest k at which both sides converge. The grid is
//    visited from the largest θ down; the first feasible point is measured; every other
//    candidate must first show that it beats the best — both sides converge at level
//    Λ_best + 1, usually decided by one simulation — before its settling run and its
//    measurement (a bracket walk from Λ_best + 1); on a tie the smaller θ wins, as in the
//    classic grid. The refinement is a golden-section bracket around the best that moves
//    on any higher Λ; the reported θ* follows it only for a gain of 2 levels (P*(θ) >
//    P*(best) + q), so β* stays put where P(θ) is flat at the bisection resolution.
//    150 simulations per fig5 point (classic: 406); P within the tolerance of the classic
//    search at 199 of 200 fig5 points; β* moves where P is flat, and x_H with it
//    (bench/README.md, "the β search").
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/integrator.h"
#include "engine/options.h"
#include "engine/roa_search.h"

namespace roasweep {

enum class SettlingNorm { state_si, position };
const char* settling_norm_name(SettlingNorm n);

struct SettlingOptions {
  SettlingNorm norm = SettlingNorm::state_si;
  double x0 = 1e-4;          // displacement for the settling run (SI): 0.1 mm
  double fraction = 0.02;    // 2 % of the initial norm
  double horizon_s = 5.0;
  double sample_dt_s = 1e-3;

  static const std::vector<OptionField<SettlingOptions>>& fields();  // engine/options.h
  std::optional<OptionViolation> IsValid() const;
};

inline const std::vector<OptionField<SettlingOptions>>& SettlingOptions::fields() {
  using O = SettlingOptions;
  static const std::vector<OptionField<O>> f = {
      {"x0", &O::x0, {0, 1.0, true}},
      {"fraction", &O::fraction, {0, 1, true, true}},
      {"horizon_s", &O::horizon_s, {0, 1e6, true}, "s"},
      {"sample_dt_s", &O::sample_dt_s, {0, 1e6, true}, "s"},
  };
  return f;
}

inline std::optional<OptionViolation> SettlingOptions::IsValid() const {
  return check_fields(*this, fields(), "SettlingOptions");
}

double settling_time(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                     const SettlingOptions& sopt, OutcomeCounts* counts = nullptr);

// The optimiser of optimize_tuning (see its description above the function).
enum class TuningSearch {
  classic,  // grid, golden section on P to log10_tol (the original search)
  fast,     // lattice comparisons, candidates excluded by one simulation (see above)
};

struct TuningOptions {
  TuningSearch search = TuningSearch::fast;
  // fast search: spacing of the payoff lattice as a fraction of the ROA' tolerance (in the
  // first version of the search, 1 left |ΔP| > tol against the classic search at 11 fig5
  // points, 0.5 at 1 point).
  double lattice_fraction = 0.5;
  double lo = 1e-10;
  double hi = 1e-2;
  int grid_per_decade = 2;
  double log10_tol = 0.02;
  double settling_max_s = 1.0;  // T_s
  SettlingOptions settling;

  // The numeric members with their valid ranges (engine/options.h; lo and hi: the model's
  // TuningSpec narrows them), and the first violated constraint: a range, lo < hi, the
  // settling options.
  static const std::vector<OptionField<TuningOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
};

inline const std::vector<OptionField<TuningOptions>>& TuningOptions::fields() {
  using O = TuningOptions;
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const std::vector<OptionField<O>> f = {
      {"lattice_fraction", &O::lattice_fraction, {0, 1, true}},
      {"lo", &O::lo, {0, inf, true}},
      {"hi", &O::hi, {0, inf, true}},
      {"grid_per_decade", &O::grid_per_decade, {1, 1000}},
      {"log10_tol", &O::log10_tol, {0, 1, true}},
      {"settling_max_s", &O::settling_max_s, {0, 1e6, true}, "s"},
  };
  return f;
}

inline std::optional<OptionViolation> TuningOptions::IsValid() const {
  if (auto v = check_fields(*this, fields(), "TuningOptions")) return v;
  if (!(lo < hi))
    return OptionViolation{.owner = "TuningOptions", .rule = OptionViolation::Rule::below, .field = "lo",
                           .value = lo, .other = "hi", .other_value = hi};
  if (auto v = settling.IsValid()) return v->within("TuningOptions", "settling");
  return std::nullopt;
}

struct TuningEvaluation {
  double theta = 0.0;
  double settling_s = 0.0;
  bool feasible = false;
  double x_L = 0.0, x_H = 0.0;  // only when feasible
  double payoff = 0.0;          // fast search: Λ·tol, the lattice payoff (x_L, x_H unset)
  long simulations = 0;         // spent on this evaluation (settling run + ROA' search)
  bool excluded = false;        // fast search: shown by one or two simulations not to beat
                                // the best (no payoff measured)
};

struct TuningResult {
  bool feasible = false;     // some θ in [lo, hi] met the settling constraint
  double theta = 0.0;        // θ*
  double settling_s = 0.0;   // T(θ*)
  RoaResult roa;             // ROA' at θ*, plain scan with interval check
  OutcomeCounts counts;      // every simulation of the search, settling runs included
  std::vector<TuningEvaluation> evaluations;  // in the order evaluated
};

using LoopFactory = std::function<std::shared_ptr<const ClosedLoop>(double theta)>;

// What a point can take from a solved neighbour (e.g. the previous point along a sweep
// axis): its θ* and the ROA' there. With it the fast search measures the neighbour's θ*
// first (from its payoff: a few simulations instead of a cold bracket) and, when no grid
// point beats it, refines in a quarter-cell bracket around it. The result then depends on
// the neighbour's result: a runner must fix which neighbour each point uses independently
// of threads, shards and resume (docs/architecture.md).
// Ignored by the classic search.
struct TuningWarmStart {
  double theta = 0.0;           // the neighbour's θ*
  double x_L = 0.0, x_H = 0.0;  // its ROA' boundaries at θ* (SI)
};

TuningResult optimize_tuning(const LoopFactory& make_loop, Integrator& integ,
                             const IntegratorOptions& iopt, const RoaOptions& ropt,
                             const TuningOptions& topt, const TuningWarmStart* warm = nullptr);

// ROA' and settling time at a fixed θ (no optimisation), plain path with interval check.
TuningResult evaluate_fixed(const LoopFactory& make_loop, double theta, Integrator& integ,
                            const IntegratorOptions& iopt, const RoaOptions& ropt,
                            const TuningOptions& topt);

}  // namespace roasweep
