// `mpirun -np K roasweep run CONFIG` (optional build: cmake -DROASWEEP_MPI=ON, OpenMPI).
//
// Rank 0 is the master: it runs run_sweep as usual (validation, output checks, journal,
// progress, the one HDF5 file) with an MpiDistributor instead of its OpenMP threads. Ranks
// 1..K-1 are workers: each loads the same config, asks the master for a point, computes it
// (solve_sweep_point, one point at a time on one core), sends back its journal record (the
// exact text encoding of outputs/journal.h: hexadecimal floats) and asks again — dynamic
// distribution, so cheap and expensive points balance. Results do not depend on K, nor on
// which rank computed which point: a point's result depends only on the point.
//
// Messages (MPI_COMM_WORLD): worker -> master tag kReady (empty, first request) or
// kResult (one encoded journal line, which also asks for the next point); master ->
// worker tag kWork (a uint64 point index) or kStop. release_workers() stops every worker
// still waiting, on every exit path of the master (errors included).
#pragma once
#include <cstddef>

#include "sweeps/run/runner.h"

namespace roasweep {

bool mpi_enabled();  // built with MPI and running under mpirun with more than one rank
int mpi_rank();
int mpi_size();

class MpiDistributor : public PointDistributor {
 public:
  MpiDistributor();
  ~MpiDistributor() override;  // release_workers()
  int workers() const override;
  void run(const std::vector<std::size_t>& todo,
           const std::function<void(std::size_t, JournalRecord)>& done,
           const std::function<bool()>& stop) override;
  void release_workers();

 private:
  std::vector<char> stopped_;  // per rank
};

// The loop of a worker rank; returns when the master sends kStop.
void mpi_worker(const SweepConfig& cfg);

}  // namespace roasweep
