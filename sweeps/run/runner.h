// The sweep runner behind `roasweep run`: validates a SweepConfig completely, checks the
// output path, then solves one job per point (solve_point) with engine/scheduler.h (OpenMP
// threads, dynamic schedule, one Integrator per thread), journals every finished point durably
// (outputs/journal.h), reports progress on stderr and finally writes the HDF5 results
// file atomically (outputs/results_file.h).
//
// Determinism: a point's result is a function of the point alone (its parameters and the
// shared settings; the Integrator is reinitialised per run), so the datasets do not depend
// on the thread count or on the order in which points finish. Everything except the
// provenance fields listed in kVolatileRootAttrs and the per-point wall time is identical
// between runs, including between an uninterrupted run and an interrupted + resumed one.
//
// Signals: SIGINT or SIGTERM stops taking new points; the points in flight finish and are
// journaled; the run then returns 128 + the signal number (kExitInterrupted = 130 for
// SIGINT, 143 for SIGTERM) without writing the .h5 (a second signal kills the process at
// once, which the journal also survives).
#pragma once
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "engine/integrator.h"
#include "outputs/journal.h"
#include "sweeps/schema/config.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/run/run_files.h"

namespace roasweep {

// Computes the points of a run somewhere else than on this process's OpenMP threads (the
// MPI ranks of sweeps/run/mpi_run.h). run() must compute every point index of `todo` (with
// solve_sweep_point), call done(k, record) serially on the calling thread for todo[k], and
// hand out no new point once stop() returns true (the points in flight still reach done).
class PointDistributor {
 public:
  virtual ~PointDistributor() = default;
  virtual int workers() const = 0;  // recorded as the run's `threads`
  virtual void run(const std::vector<std::size_t>& todo,
                   const std::function<void(std::size_t, JournalRecord)>& done,
                   const std::function<bool()>& stop) = 0;
};

struct RunOptions {
  int threads = 0;               // 0: all (omp_get_max_threads)
  bool quiet = false;            // no progress output
  bool resume = false;           // complete an interrupted run from its journal
  bool force = false;            // overwrite an existing output / discard a journal
  std::string output;            // overrides [output] path when non-empty
  double progress_every_s = 5.0; // plain progress line interval when stderr is not a TTY
  int fail_on = 0;               // status bits that exit 1 besides the failing ones (--fail-on)
  bool dry_run = false;          // every check of a real run (config, models, output path,
                                 // journal), then return 0 before anything is written
  // --shard I/N: compute only the points k with k mod N == I and write a shard file
  // (outputs/merge.h). shard_count 0: the whole sweep.
  std::size_t shard_index = 0, shard_count = 0;
  // Not null: the points are computed by it instead of the local threads (`threads` unused).
  PointDistributor* distributor = nullptr;
};

inline constexpr int kExitInterrupted = 130;

// Root attributes that legitimately differ between two runs of the same config.
inline const std::vector<std::string> kVolatileRootAttrs = {
    "date_utc", "host", "threads", "elapsed_s", "resumed_points",
    "merged_shards"};  // only in files written by `roasweep merge` (outputs/merge.h)
// Per-point datasets that are measurements of this run, not results.
inline const std::vector<std::string> kVolatileDatasets = {"results/wall_time", "results/cell_wall_time"};

// Returns the exit status: 0 all points ok, 1 some points carry a status flag (still
// written; /results/status says which), 128 + signal number after SIGINT (130) or SIGTERM (143). Throws InputError for bad
// configs or output paths, before any simulation; OutputError when the journal or the results
// file cannot be written during the run (the run stops; the journal keeps the finished points;
// OUT is not written). Before the journal is created, partial files of an interrupted final
// write (OUT.tmp-PID of a dead process, OUT.journal.rewrite) are removed.
int run_sweep(const SweepConfig& cfg, const RunOptions& opt, std::ostream& log);

// The journal record of point `index` of cfg (what run_sweep journals and writes), through
// the run's result schema (sweeps/run/run_results.h sweep_schema): a point the model cannot
// evaluate is recorded with status 16 and its message, never thrown. `system`: the point's
// System as check_points_buildable built it (null: built here).
JournalRecord solve_sweep_point(const SweepConfig& cfg, const ResultSchema& schema, std::size_t index,
                                const DataSource& data, Integrator& integ, const System* system = nullptr);

}  // namespace roasweep
