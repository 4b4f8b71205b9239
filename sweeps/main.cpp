// roasweep: region-of-attraction estimates and parameter sweeps for magnetic levitation
// control systems. See README.md.
#include <CLI/CLI.hpp>
#include <exception>
#include <algorithm>
#include <functional>
#include <string>
#include <vector>
#include <iostream>

#include "engine/error.h"
#include "engine/message.h"
#include "engine/text.h"
#include "sweeps/commands.h"
#include "sweeps/version.h"
#ifdef ROASWEEP_WITH_MPI
#include <mpi.h>

namespace {
// MPI_Init_thread / MPI_Finalize around the whole program (sweeps/mpi_run.h). Only the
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

// CLI11's parse errors in the project's own words: one line naming the flag and the value
// and what is allowed (CLI11's texts such as "At Most 1 required but received 2" are for
// programmers).
std::string parse_error_text(const CLI::ParseError& e) {
  using roasweep::shown;
  const std::string m = e.what();
  const auto colon = m.find(": ");
  const std::string name = colon == std::string::npos ? "" : m.substr(0, colon);
  const std::string rest = colon == std::string::npos ? m : m.substr(colon + 2);
  auto number_after = [&](const std::string& key) -> std::string {
    const auto at = m.find(key);
    if (at == std::string::npos) return "";
    const auto b = at + key.size();
    return m.substr(b, m.find_first_not_of("0123456789", b) - b);
  };
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    if (m.find("At Most") != std::string::npos)
      return name + " is given " + number_after("received ") + " times; give it once (it takes one value)";
    if (m.find("At least") != std::string::npos || m.find("required") != std::string::npos)
      return (name.empty() ? m : name) + ": a value is missing (" + (name.empty() ? "" : name + " VALUE") + ")";
    const auto to = m.find("arguments to ");
    if (to != std::string::npos) {
      const std::string flag = m.substr(to + 13, m.find(',', to) - to - 13);
      return flag + " takes " + number_after("exactly ") + " value(s), got " + number_after("got ");
    }
  }
  if (dynamic_cast<const CLI::ValidationError*>(&e)) {
    if (rest.rfind("= ", 0) == 0) return name + " " + rest;  // the range checks of cli_common.h
    return shown(m, 300);
  }
  if (dynamic_cast<const CLI::ConversionError*>(&e)) {
    if (m.find("too many inputs for a flag") != std::string::npos)
      return name + " is a flag: it takes no value (give " + name + " alone)";
    if (m.rfind("Could not convert: ", 0) == 0) return shown(m.substr(19), 300) + " is not a valid value";
    return shown(m, 300);
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    const auto list = m.find(": ");
    return "unexpected argument" + std::string(m.find("arguments were") != std::string::npos ? "s " : " ") +
           shown(list == std::string::npos ? m : m.substr(list + 2), 200) + " (roasweep SUBCOMMAND --help lists the flags)";
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e) && m.rfind("A subcommand", 0) == 0)
    return "a subcommand is required: " + roasweep::join(kCommands) + " (roasweep --help)";
  return shown(m, 300);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace roasweep;
  const std::vector<std::string> args(argv + 1, argv + argc);
  const std::string typed = typed_command(args);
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
  CLI::App app{"roasweep " + std::string(kVersion) +
               ": regions of attraction (ROA' = [-x_L, x_H]) of magnetic levitation control "
               "systems by simulation, and sweeps of them over system parameters."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kVersion) + " (" + kGitCommit + ")");
  app.footer("Run 'roasweep SUBCOMMAND --help' for the flags of each subcommand.\n"
             "Exit status: 0 completed (flags that qualify a result are information), 1 a point without a valid "
             "result (solver_failure, error) or a flag named by --fail-on, or drift (regress), 2 bad input, a "
             "damaged file or files not comparable, 3 internal error, 4 output failure (nothing partial written; "
             "a run's finished points kept in the journal).");
  std::function<int()> action;
  add_roa_command(app, action, *spec);
  add_simulate_command(app, action, *spec);
  add_slice_command(app, action, *spec);
  add_design_command(app, action, *spec);
  add_require_command(app, action, *spec);
  add_run_command(app, action);
  add_info_command(app, action);
  add_regress_command(app, action);
  add_merge_command(app, action);
  add_schema_command(app, action, *spec);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "roasweep: error: " << message_line(parse_error_text(e)) << "\n";
    return 2;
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
