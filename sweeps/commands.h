// Subcommands of the `roasweep` program. Each registers itself on the CLI11 app and, when
// selected, sets `action` to the function that runs it (returning the exit status).
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <ostream>

#include "sweeps/cli_common.h"
#include "sweeps/point.h"

namespace roasweep {

void add_roa_command(CLI::App& app, std::function<int()>& action);
void add_run_command(CLI::App& app, std::function<int()>& action);
void add_info_command(CLI::App& app, std::function<int()>& action);
void add_simulate_command(CLI::App& app, std::function<int()>& action);
void add_regress_command(CLI::App& app, std::function<int()>& action);
void add_merge_command(CLI::App& app, std::function<int()>& action);

void print_point_json(const ModelSpec& spec, const ParamValues& params, const PointResult& r,
                      std::ostream& os);
void print_point_text(const ModelSpec& spec, const ParamValues& params, const PointResult& r,
                      const SolveSettings& st, std::ostream& os);

}  // namespace roasweep
