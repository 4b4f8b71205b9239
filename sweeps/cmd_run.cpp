// `roasweep run CONFIG`: a sweep from a TOML config into an HDF5 results file.
#include <iostream>

#include "engine/error.h"
#include "sweeps/commands.h"
#include "sweeps/config.h"
#include "sweeps/runner.h"

namespace roasweep {

void add_run_command(CLI::App& app, std::function<int()>& action) {
  struct RunCmd {
    std::string config;
    RunOptions opt;
  };
  auto cmd = std::make_shared<RunCmd>();
  CLI::App* sub = app.add_subcommand(
      "run", "run a parameter sweep described by a TOML config file (schema: docs/sweeps.md) "
             "and write its results to an HDF5 file");
  sub->add_option("CONFIG", cmd->config, "sweep configuration file (TOML)")->required();
  sub->add_option("--threads", cmd->opt.threads,
                  "number of worker threads (OpenMP), one sweep point per job; results do not "
                  "depend on it [default: all cores, OMP_NUM_THREADS if set]")
      ->check(CLI::Range(1, 4096));
  sub->add_option("-o,--output", cmd->opt.output,
                  "results file (HDF5) [default: [output] path of the config, else CONFIG's "
                  "name with .h5, in the current directory]");
  sub->add_flag("--force", cmd->opt.force,
                "overwrite an existing results file, or discard the journal of an interrupted "
                "run and start over");
  sub->add_flag("--resume", cmd->opt.resume,
                "complete an interrupted run: keep the points in OUTPUT.journal, run only the "
                "missing ones (the config must be unchanged)");
  sub->add_flag("-q,--quiet", cmd->opt.quiet, "no progress output on stderr");
  sub->add_flag("--dry-run", cmd->opt.dry_run,
                "check the config, the models of every point and the output path as a run "
                "would, then stop: nothing simulated, no file written");
  sub->add_option("--progress-every", cmd->opt.progress_every_s,
                  "seconds between plain progress lines when stderr is not a terminal "
                  "(a terminal gets a live bar)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  sub->footer(
      "Every finished point is appended to OUTPUT.journal (fsync'd) so that a crash or kill "
      "loses only the points in flight; the HDF5 file is written atomically at the end and "
      "the journal removed.\nSIGINT/SIGTERM: finish the points in flight, keep the journal, "
      "exit 130 (SIGINT) or 143 (SIGTERM).\nExit status: 0 all points ok, 1 some points with solver failures or errors "
      "(file still written), 2 bad config or output path (nothing written, no simulation), "
      "3 internal error, 4 output failure during the run (disk full, directory removed or "
      "read-only: OUTPUT not written, finished points kept in OUTPUT.journal), 130/143 "
      "interrupted.");
  sub->callback([cmd, &action] {
    action = [cmd]() -> int {
      const SweepConfig cfg = load_config(cmd->config);
      return run_sweep(cfg, cmd->opt, std::cerr);
    };
  });
}

}  // namespace roasweep
