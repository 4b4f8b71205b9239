// The library entry points behind `roasweep roa` and `roasweep simulate`, for callers that
// are not the CLI (the Python module roasweep._core, tests): settings given as
// name -> text (the settings schema's names, unit-qualified keys or legacy aliases, values
// as a user would type them), validated exactly as the CLI validates them (InputError with
// the same message), results in the same JSON as --json.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/integrator.h"
#include "models/model.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

// One trajectory of `simulate`: the tuning `roa` would use (optimised unless fixed), then
// one run from the line displacement x0 (SI). `on_sample`, if set, sees the run's dense
// output every `sample_dt` seconds together with the loop (for its signals).
struct Trajectory {
  double tuning = 0;
  bool tuning_optimized = false;
  RunResult run;
  double wall_s = 0;  // the timed run alone (tuning and the solver's first set-up excluded)
  std::vector<std::string> state_names, state_units;
  std::vector<double> initial_state;  // SI, the run's start (from x0 or the given state)
  std::vector<double> equilibrium;    // SI
  bool from_state = false;            // started from a given state (not x0 along the line)
};
using SampleSink = std::function<void(const ClosedLoop&, double t, const double* x)>;
// `state` (not empty): the initial state as NAME=VALUE,... in the model's state names and
// milli units (mm, mm/s, mA, mm*s: the form every analysis prints), components not named at
// the equilibrium; then x0 is not used. InputError naming the item otherwise.
Trajectory simulate_trajectory(const ModelSpec& spec, const Configured& conf, double x0_si, double sample_dt,
                               const SampleSink& on_sample = nullptr, const std::string& state = "");
// simulate's JSON (keys: docs/schema.md, "simulate").
nlohmann::ordered_json trajectory_json(const ModelSpec& spec, const Configured& conf, double x0_si,
                                       const Trajectory& t, const std::string& out_path);

// `roa --json` of settings given as text; "model" selects the model (default
// pm_levitation). Throws InputError. With an analysis other than roa, `slice --json`:
// the point's keys and the analysis's details (rays, grid cells and vertices, the
// minimising state, basin samples), the analysis on all threads. With tuning = design the
// point is designed (roa --tuning design) and the analysis runs at the designed controller:
// its summary columns, and the details of that controller's analysis.
std::string roa_json(const std::map<std::string, std::string>& settings);
// `slice --json` of a configured point (sweeps/cli/cmd_slice.cpp); threads 0: all cores.
std::string analysis_point_json(const ModelSpec& spec, const Configured& conf, int threads);

// `simulate --json` and the sampled trajectory; settings as for roa_json plus "x0" (the
// model's line unit) or "state" (NAME=VALUE,... as for simulate --state; one of the two is
// required) and "sample_dt" (s, default 1e-3).
struct SimulateOutput {
  std::string json;
  std::vector<double> t;
  std::vector<std::string> state_names;
  std::vector<double> states;  // row-major, t.size() x state_names.size(), SI
};
SimulateOutput simulate(const std::map<std::string, std::string>& settings);

// The JSON keys roa_json gives for `settings`, as a JSON array of {key, group (the object
// it is nested in, "" = top level), name, unit (SI; "" for flags, counts, texts),
// display_unit, display_per_si, description}: what a caller needs to convert the values
// to SI. Throws InputError as roa_json does.
std::string result_columns_json(const std::map<std::string, std::string>& settings);

}  // namespace roasweep
