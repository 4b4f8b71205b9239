// Command-line pieces shared by the subcommands: model parameter flags (generated from the
// registry, so a new model's parameters appear without CLI changes), solver and search
// options, and strict number parsing with messages that name the flag and allowed range.
#pragma once
#include <CLI/CLI.hpp>
#include <map>
#include <string>

#include "models/model.h"
#include "sweeps/point.h"

namespace roasweep {

// Parses a whole string as a finite double; throws InputError naming `what`.
double parse_number(const std::string& text, const std::string& what);

struct ModelArgs {
  std::string model = "pm_levitation";
  std::map<std::string, std::string> raw;  // flag → text as given
};
void add_model_options(CLI::App& app, ModelArgs& args);
// Validates the given flags against the chosen model; returns its parameters (SI).
ParamValues resolve_model_args(const ModelArgs& args, const ModelSpec& spec);

struct SolverArgs {
  double rtol = 1e-6, atol = 1e-9, horizon_s = 10.0;
  std::string method = "auto";
  double tol_mm = -1, scan_step_mm = -1, scan_max_mm = -1;  // -1: model default
  double settling_max_s = 1.0, settling_x0_mm = 0.1;
  double tuning_min = 1e-10, tuning_max = 1e-2;
  long max_steps = 500000;
  std::string tuning_text;    // --beta
  bool optimize_flag = false; // --optimize-beta
};
void add_solver_options(CLI::App& app, SolverArgs& args);
SolveSettings resolve_solver_args(const SolverArgs& args, const ModelSpec& spec,
                                  const CLI::App& app);

}  // namespace roasweep
