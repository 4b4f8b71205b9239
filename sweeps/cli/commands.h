// Subcommands of the `roasweep` program. Each registers itself on the program's command
// line (sweeps/cli/cli.h) and, when selected, sets `action` to the function that runs it
// (returning the exit status). The commands that take settings register the flags of one
// model, `spec` (the one --model names; sweeps/cli/cli_common.h).
#pragma once
#include <functional>

#include "sweeps/cli/cli.h"
#include "sweeps/cli/cli_common.h"
#include "sweeps/run/point.h"

namespace roasweep {

void add_roa_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec);
void add_simulate_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec);
void add_slice_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec);  // sweeps/cli/cmd_slice.cpp
void add_design_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec);   // sweeps/cli/cmd_design.cpp
void add_require_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec);  // sweeps/cli/cmd_require.cpp
void add_run_command(cli::App& app, std::function<int()>& action);
void add_info_command(cli::App& app, std::function<int()>& action);
void add_regress_command(cli::App& app, std::function<int()>& action);
void add_merge_command(cli::App& app, std::function<int()>& action);
void add_schema_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec);

}  // namespace roasweep
