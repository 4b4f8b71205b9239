// The roasweep command line as a function (sweeps/cli/program.h).
#include "sweeps/cli/program.h"

#include <exception>
#include <algorithm>
#include <functional>
#include <string>
#include <vector>
#include <iostream>

#include "engine/error.h"
#include "engine/message.h"
#include "engine/text.h"
#include "sweeps/cli/cli.h"
#include "sweeps/cli/commands.h"
#include "sweeps/version.h"
#ifdef ROASWEEP_WITH_MPI
#include <mpi.h>

namespace {
// MPI_Init_thread / MPI_Finalize around the whole program (sweeps/run/mpi_run.h). Only the
// calling thread talks to MPI; rank 0 uses no OpenMP threads when distributing over ranks.
struct MpiSession {
  MpiSession(int* argc, char*** argv) {
    int provided = 0;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};
}  // namespace
#endif

namespace {

const std::vector<std::string> kCommands = {"roa", "simulate", "slice", "design", "require", "run", "info", "regress", "merge", "schema"};

// The first argument that is not an option: the subcommand as typed (or "").
std::string typed_command(const std::vector<std::string>& args) {
  for (const std::string& a : args)
    if (a.empty() || a[0] != '-') return a;
  return "";
}

bool is_command(const std::string& a) { return std::find(kCommands.begin(), kCommands.end(), a) != kCommands.end(); }

// The first flag typed before the subcommand ("roasweep --model em1d roa"), or "": every flag
// but --help and --version belongs to a subcommand.
std::string flag_before_command(const std::vector<std::string>& args) {
  const auto command = std::find_if(args.begin(), args.end(), is_command);
  for (auto a = args.begin(); a != command; ++a)
    if (a->rfind("-", 0) == 0 && *a != "-h" && *a != "--help" && *a != "--version")
      return command == args.end() ? std::string() : *a;
  return "";
}

// The subcommand typed after the flag `early`.
std::string typed_after(const std::vector<std::string>& args, const std::string& early) {
  const auto from = std::find(args.begin(), args.end(), early);
  return *std::find_if(from, args.end(), is_command);
}

}  // namespace

namespace roasweep::cli {

int run_program(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const std::string typed = typed_command(args);
  if (const std::string early = flag_before_command(args); !early.empty()) {
    std::cerr << "roasweep: error: '" << shown(early) << "' comes before the subcommand '" << typed_after(args, early)
              << "': flags go after it (roasweep " << typed_after(args, early) << " " << shown(early) << " ...)\n";
    return 2;
  }
  if (!typed.empty() && std::find(kCommands.begin(), kCommands.end(), typed) == kCommands.end()) {
    std::cerr << "roasweep: error: '" << shown(typed) << "' is not a subcommand" << did_you_mean(shown(typed), kCommands)
              << "; subcommands: " << join(kCommands) << " (roasweep --help)\n";
    return 2;
  }
  // The model whose settings the flags are: the one --model names (its flags alone are
  // registered, so --help is per model).
  const ModelSpec* spec = nullptr;
  try {
    spec = &model_from_args(args);
  } catch (const InputError& e) {
    std::cerr << "roasweep: error: --model: " << message_line(e.what()) << "\n";
    return 2;
  }
#ifdef ROASWEEP_WITH_MPI
  MpiSession mpi(&argc, &argv);
#endif
  cli::Program program("roasweep " + std::string(kVersion) +
                       ": regions of attraction (ROA' = [-x_L, x_H]) of magnetic levitation control "
                       "systems by simulation, and sweeps of them over system parameters.");
  program.require_subcommand(1);
  program.set_version_flag("--version", std::string(kVersion) + " (" + kGitCommit + ")");
  program.footer("Run 'roasweep SUBCOMMAND --help' for the flags of each subcommand.\n"
                 "Exit status: 0 completed (flags that qualify a result are information), 1 a point without a valid "
                 "result (solver_failure, error) or a flag named by --fail-on, or drift (regress), 2 bad input, a "
                 "damaged file or files not comparable, 3 internal error, 4 output failure (nothing partial written; "
                 "a run's finished points kept in the journal).");
  std::function<int()> action;
  cli::App& app = program.app();
  // The flags of the typed subcommand only (those of roa, simulate, slice, design and
  // require are every settings row of the model: building all of them was a third of a
  // start under the sanitizers); every subcommand when none is typed (roasweep --help).
  const auto wanted = [&typed](const char* name) { return typed.empty() || typed == name; };
  if (wanted("roa")) add_roa_command(app, action, *spec);
  if (wanted("simulate")) add_simulate_command(app, action, *spec);
  if (wanted("slice")) add_slice_command(app, action, *spec);
  if (wanted("design")) add_design_command(app, action, *spec);
  if (wanted("require")) add_require_command(app, action, *spec);
  if (wanted("run")) add_run_command(app, action);
  if (wanted("info")) add_info_command(app, action);
  if (wanted("regress")) add_regress_command(app, action);
  if (wanted("merge")) add_merge_command(app, action);
  if (wanted("schema")) add_schema_command(app, action, *spec);
  try {
    const int status = program.parse_or_report(argc, argv, kCommands);
    if (status >= 0) return status;
  } catch (const InputError& e) {
    std::cerr << "roasweep: error: " << message_line(e.what()) << "\n";
    return 2;
  }
  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::cerr << "roasweep: error: " << message_line(e.what()) << "\n";
    return 2;
  } catch (const OutputError& e) {
    std::cerr << "roasweep: output error: " << message_line(e.what()) << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "roasweep: internal error: " << message_line(e.what()) << "\n";
    return 3;
  }
}

}  // namespace roasweep::cli
