// `roasweep merge OUT.h5 SHARD...`: the shard files of `roasweep run --shard I/N` combined
// into the results file of the whole sweep (the checks and the layout: outputs/merge.h).
#include <sys/stat.h>

#include <iostream>
#include <stdexcept>

#include "engine/error.h"
#include "outputs/merge.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/isolate.h"
#include "sweeps/run/run_files.h"

namespace roasweep {

void add_merge_command(cli::App& app, std::function<int()>& action) {
  struct MergeCmd {
    std::string output;
    std::vector<std::string> shards;
    bool force = false;
    bool quiet = false;
  };
  auto cmd = std::make_shared<MergeCmd>();
  cli::App* sub = app.add_subcommand(
      "merge", "combine the N shard files of 'roasweep run CONFIG --shard I/N' into one results "
               "file equal to a single-machine run of CONFIG");
  sub->add_option("OUT", cmd->output, "merged results file to write (HDF5)")->required();
  sub->add_option("SHARD", cmd->shards,
                  "the shard files, in any order: every shard 0..N-1 of one sweep exactly once")
      ->required();
  sub->add_flag("--force", cmd->force, "overwrite an existing OUT");
  sub->add_flag("-q,--quiet", cmd->quiet, "no summary line on stderr");
  sub->footer(
      "The merged file equals the single-machine run in every dataset and attribute except the "
      "provenance of the run (date_utc: the latest shard's; host: the shards' hosts; threads, "
      "elapsed_s: the largest shard's; resumed_points: the sum) and the attribute "
      "merged_shards = N.\nErrors (exit 2, nothing written): a missing or duplicated shard, "
      "shards of different configs, program versions or slicings, a file that is not a shard, "
      "an existing OUT without --force, an OUT that is not a regular file or is one of the shards."
      "\nExit status: 0 merged, 2 bad input, 3 internal error, 4 the merged file could not be written "
      "(nothing partial is left).");
  sub->callback([cmd, &action] {
    action = [cmd]() -> int {
      return run_isolated(cmd->shards, [&] {
      std::vector<InputFile> inputs;
      for (const std::string& p : cmd->shards) inputs.push_back({"a shard being merged", p});
      check_output_path(cmd->output, inputs, "");
      struct stat st {};
      if (::stat(cmd->output.c_str(), &st) == 0 && !cmd->force)
        throw InputError("output " + cmd->output + " exists; use --force to overwrite it");
      remove_dead_temporaries(cmd->output);
      std::vector<std::pair<std::string, ResultsFile>> shards;
      for (const std::string& p : cmd->shards) {
        if (p == cmd->output) throw InputError("output " + p + " is also given as a shard");
        try {
          shards.emplace_back(p, read_results(p));
        } catch (const std::runtime_error& e) {
          throw InputError(naming_file(p, e.what()));
        }
      }
      ResultsFile merged;
      try {
        merged = merge_shards(shards);
      } catch (const MergeError& e) {
        throw InputError(std::string("merge: ") + e.what());
      }
      try {
        write_results_atomically(cmd->output, merged);
      } catch (const std::runtime_error& e) {
        throw OutputError("cannot write " + cmd->output + ": " + e.what() + " (no partial file is left)");
      }
      if (!cmd->quiet) {
        std::size_t points = 1;
        for (hsize_t d : merged.shape) points *= static_cast<std::size_t>(d);
        std::cerr << "roasweep: wrote " << cmd->output << ": " << points << " points from "
                  << shards.size() << " shards\n";
      }
      return 0;
      });
    };
  });
}

}  // namespace roasweep
