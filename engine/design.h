// Controller design by simulation (docs/design.md): maximise P = min(x_L, x_H) (or the
// caller's objective, DesignProblem::objective) over a box of design coordinates z (the
// model says what they mean: LQR weights, compensator parameters), subject to the
// settling-time constraint T(z) ≤ T_s of engine/tuning.h.
//
// The objective is piecewise constant at the bisection tolerance and may be discontinuous,
// so the method uses comparisons only (no gradients, no model of the objective):
//  1. the incumbent: the start point z0 (the model's tuned controller, e.g. β*), measured;
//  2. a global stage: `global_points` points of a Halton sequence in the box, each
//     compared with the incumbent;
//  3. a local stage: compass (pattern) search around the incumbent, polling ±step·(hi − lo)
//     along every coordinate, doubling the step after a successful round (up to the
//     initial step) and halving it after a failed one, until step < min_step;
//  4. restarts: the same local search from each feasible seed of the problem (the caller's
//     further starts) and from each of the best `restarts` feasible points of the global
//     stage, each with its own incumbent; a restart's result replaces the overall
//     incumbent under the same rule as a candidate (below).
// A candidate replaces the incumbent only if its P exceeds the incumbent's by at least
// `improvement` × tol (default 1: one bisection tolerance), so the incumbent — and with it
// the start controller — is never replaced by a controller that is only as good at the
// resolution of the search. Each candidate is first shown able to beat the incumbent: both
// displacements ±(P_best + improvement·tol) must converge (two simulations; a candidate
// that fails is `excluded` and costs nothing more), then its settling run, then its ROA'
// (warm-started from the incumbent's boundaries). With the caller's objective there is no
// such shortcut and no inner ROA': the settling run, then the objective, and the margin is
// `improvement` × DesignProblem::resolution.
//
// Determinism: the candidates of a round are fixed before the round and evaluated as
// independent jobs (engine/scheduler.h, any thread count); the round's result is the best
// candidate by P, ties to the lowest index. So the design is a function of the problem
// alone, identical for any number of threads.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/integrator.h"
#include "engine/options.h"
#include "engine/roa_search.h"
#include "engine/tuning.h"

namespace roasweep {

struct DesignOptions {
  int global_points = 128;     // Halton points of the global stage (0: none)
  // Compass step as a fraction of each coordinate's box width (hi − lo): the first step,
  // and the step below which the local stage stops.
  double initial_step = 0.25;
  double min_step = 0.004;
  int max_rounds = 60;         // rounds of each local search at most
  // Local searches also started from the best `restarts` feasible points of the global
  // stage (each with its own incumbent); the global stage then measures every feasible
  // point's P instead of excluding it.
  int restarts = 3;
  int max_evaluations = 2000;  // candidates at most (global + local)
  double improvement = 1.0;    // a candidate must beat the incumbent by this × tol
  int threads = 0;             // 0: OpenMP's default
  // What the caller maximises, by name (sweeps/run/design_point.h: P, slice_area,
  // min_lost_displacement, basin_fraction, certified); the engine itself maximises
  // DesignProblem::objective (P when that is null).
  std::string objective = "P";

  // The numeric members with their valid ranges (engine/options.h), and the first violated
  // constraint: a range, min_step <= initial_step. optimize_design refuses invalid options.
  static const std::vector<OptionField<DesignOptions>>& fields();
  std::optional<OptionViolation> IsValid() const;
};

// Builds the closed loop of design coordinates z; throws when z has no controller (then
// the candidate counts as infeasible, with the message).
using DesignFactory = std::function<std::shared_ptr<const ClosedLoop>(const std::vector<double>& z)>;

// An objective other than P: its value for the loop of a candidate that met the settling
// constraint, larger is better (an area, a radius, a fraction, a proven bound). It runs on
// the job's Integrator, adds its simulations to `counts`, and must be a function of the
// loop alone (so the design stays independent of the thread count).
using DesignObjective = std::function<double(const ClosedLoop& loop, Integrator& integ, OutcomeCounts& counts)>;

struct DesignProblem {
  std::vector<std::string> names;  // of the coordinates
  std::vector<double> lo, hi;      // the box
  std::vector<double> start;       // z0, inside the box
  // Further starts of the local search the caller knows (e.g. the model's own family at
  // other tunings): measured after the global stage; each feasible one is searched from
  // locally (before the global restarts), each with its own incumbent.
  std::vector<std::vector<double>> seeds;
  DesignFactory make;
  // Null: P = min(x_L, x_H) of the inner ROA'. Otherwise the value maximised, and
  // `resolution` (> 0, the objective's unit) its resolution: a candidate must beat the
  // incumbent by improvement × resolution. DesignEvaluation::payoff then holds its value
  // and x_L, x_H stay 0 (no inner ROA').
  DesignObjective objective;
  double resolution = 0.0;
};

struct DesignEvaluation {
  std::vector<double> z;
  int round = 0;          // 0: the start point; 1: the global stage; 2, 3, ...: local rounds
                          // (DesignResult::rounds says which search each belongs to)
  bool built = false;     // a controller exists for z
  bool excluded = false;  // shown by ≤ 2 simulations not to beat the incumbent
  bool feasible = false;  // settling run done and T ≤ T_s
  double settling_s = 0.0;  // when measured (not excluded)
  double x_L = 0.0, x_H = 0.0, payoff = 0.0;  // when feasible (payoff: P or the objective)
  long simulations = 0;
  std::string note;       // why not built
};

struct DesignRound {
  int round = 0;
  std::string stage;      // "start", "global", "seeds", "local", "seed k", "restart k"
  double step = 0.0;      // compass step of a local round (fraction of the box width)
  int candidates = 0;
  bool improved = false;
  double best_payoff = 0.0;  // the incumbent's P (or objective) after the round (SI)
};

struct DesignResult {
  std::vector<double> z;       // the incumbent at the end
  DesignEvaluation best;       // its evaluation
  bool start_feasible = false;  // the start point met the settling constraint
  std::vector<DesignEvaluation> evaluations;  // every candidate, in evaluation order
  std::vector<DesignRound> rounds;
  OutcomeCounts counts;
};

// `ropt` is the inner ROA' search (cheap: no certificate, no interval check); `topt` gives
// the settling constraint. Each candidate is one job on its own thread's Integrator.
DesignResult optimize_design(const DesignProblem& problem, const IntegratorOptions& iopt,
                             const RoaOptions& ropt, const TuningOptions& topt,
                             const DesignOptions& dopt);

// The i-th point (i ≥ 1) of the Halton sequence in [0, 1)^dim (bases 2, 3, 5, 7, 11, ...).
std::vector<double> halton_point(long i, int dim);

}  // namespace roasweep
