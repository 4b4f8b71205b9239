// `roasweep run CONFIG`: a sweep from a TOML config into an HDF5 results file.
#include <iostream>
#include <string>

#include "engine/error.h"
#include "sweeps/cli/commands.h"
#include "sweeps/schema/config.h"
#include "sweeps/run/runner.h"
#ifdef ROASWEEP_WITH_MPI
#include "sweeps/run/mpi_run.h"
#endif

namespace roasweep {

namespace {

// "I/N" with 0 <= I < N; throws InputError naming the flag and the value.
void parse_shard(const std::string& text, RunOptions& opt) {
  const auto slash = text.find('/');
  auto whole = [](const std::string& s) {
    return !s.empty() && s.size() < 10 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (slash == std::string::npos || !whole(text.substr(0, slash)) || !whole(text.substr(slash + 1)))
    throw InputError("--shard '" + text + "': expected I/N with whole numbers, e.g. 0/4");
  opt.shard_index = std::stoul(text.substr(0, slash));
  opt.shard_count = std::stoul(text.substr(slash + 1));
  if (opt.shard_count < 1 || opt.shard_index >= opt.shard_count)
    throw InputError("--shard '" + text + "': allowed 0 <= I < N, N >= 1");
}

// "sweep.h5" -> "sweep.shard2-of-8.h5"
std::string shard_output_name(const std::string& output, const RunOptions& opt) {
  const std::string tag = ".shard" + std::to_string(opt.shard_index) + "-of-" + std::to_string(opt.shard_count);
  const auto slash = output.find_last_of('/');
  const auto dot = output.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return output + tag + ".h5";
  return output.substr(0, dot) + tag + output.substr(dot);
}

#ifdef ROASWEEP_WITH_MPI
// Under mpirun with K > 1 ranks: rank 0 runs the sweep and writes the file, the others
// compute points (sweeps/run/mpi_run.h). A config error makes every rank exit 2 (each loads
// the same file); only rank 0 prints it.
int run_over_mpi(const SweepConfig& cfg, RunOptions opt) {
  if (mpi_rank() != 0) {
    mpi_worker(cfg);
    return 0;
  }
  MpiDistributor distributor;  // stops the workers on every exit path
  opt.distributor = &distributor;
  const int rc = run_sweep(cfg, opt, std::cerr);
  distributor.release_workers();
  return rc;
}
#endif

// The command's flags as given.
struct RunCmd {
  std::string config;
  std::string shard;
  std::string fail_on;
  RunOptions opt;
};

// `roasweep run`: the config loaded and checked, the sweep run (over MPI ranks when started
// by mpirun).
int execute_run(const RunCmd& cmd) {
#ifdef ROASWEEP_WITH_MPI
  if (mpi_enabled() && mpi_rank() != 0) {  // a worker: rank 0 reports config errors
    SweepConfig worker_cfg;
    try {
      worker_cfg = load_config(cmd.config);
    } catch (const InputError&) {
      return 2;
    }
    RunOptions wopt = cmd.opt;
    wopt.fail_on = parse_fail_on(cmd.fail_on);
    return run_over_mpi(worker_cfg, wopt);
  }
#endif
  RunOptions opt = cmd.opt;
  opt.fail_on = parse_fail_on(cmd.fail_on);
  const SweepConfig cfg = load_config(cmd.config);
  if (!cmd.shard.empty()) {
    parse_shard(cmd.shard, opt);
    if (opt.output.empty()) opt.output = shard_output_name(cfg.output, opt);
  }
#ifdef ROASWEEP_WITH_MPI
  if (mpi_enabled()) return run_over_mpi(cfg, opt);
#endif
  return run_sweep(cfg, opt, std::cerr);
}

}  // namespace

void add_run_command(cli::App& app, std::function<int()>& action) {
  auto cmd = std::make_shared<RunCmd>();
  cli::App* sub = app.add_subcommand(
      "run", "run a parameter sweep described by a TOML config file (schema: docs/sweeps.md) "
             "and write its results to an HDF5 file");
  sub->add_option("CONFIG", cmd->config, "sweep configuration file (TOML)")->required();
  sub->add_option("--threads", cmd->opt.threads,
                  "number of worker threads (OpenMP), one sweep point per job; results do not "
                  "depend on it [default: all cores, OMP_NUM_THREADS if set]")
      ->check(number_in(1, 4096, true));
  sub->add_option("-o,--output", cmd->opt.output,
                  "results file (HDF5) [default: [output] path of the config, else CONFIG's "
                  "name with .h5, in the current directory]")
      ->each([](const std::string& v) {
        if (v.empty()) throw InputError("-o: output '': the output path is empty");
      });
  sub->add_flag("--force", cmd->opt.force,
                "overwrite an existing results file, or discard the journal of an interrupted "
                "run and start over");
  sub->add_flag("--resume", cmd->opt.resume,
                "complete an interrupted run: keep the points in OUTPUT.journal, run only the "
                "missing ones (the config must be unchanged)");
  sub->add_option("--shard", cmd->shard,
                  "I/N: compute only the I-th of N deterministic slices of the points (the "
                  "points whose flat index k has k mod N == I, 0 <= I < N) and write a shard "
                  "file that records its shard and the whole grid; combine the N shard files "
                  "with 'roasweep merge' [default output: the config's output name with "
                  ".shardI-of-N before .h5]")
      ->type_name("I/N");
  add_fail_on_option(*sub, cmd->fail_on);
  sub->add_flag("-q,--quiet", cmd->opt.quiet, "no progress output on stderr");
  sub->add_flag("--dry-run", cmd->opt.dry_run,
                "check the config, the models of every point and the output path as a run "
                "would, then stop: nothing simulated, no file written");
  sub->add_option("--progress-every", cmd->opt.progress_every_s,
                  "seconds between plain progress lines when stderr is not a terminal "
                  "(a terminal gets a live bar)")
      ->capture_default_str()
      ->check(number_in(0.0, 1e6, false));
  sub->footer(
      "Every finished point is appended to OUTPUT.journal (fsync'd) so that a crash or kill "
      "loses only the points in flight; the HDF5 file is written atomically at the end and "
      "the journal removed.\nSIGINT/SIGTERM: finish the points in flight, keep the journal, "
      "exit 130 (SIGINT) or 143 (SIGTERM).\n" + status_exit_help() +
      " For run: 1 means the file was still written; 2 a bad config or output path (nothing "
      "written, no simulation), 4 output failure during the run (disk full, directory removed or "
      "read-only: OUTPUT not written, finished points kept in OUTPUT.journal), 130/143 "
      "interrupted.");
  sub->callback([cmd, &action] { action = [cmd]() -> int { return execute_run(*cmd); }; });
}

}  // namespace roasweep
