// The MPI master/worker distribution of sweep points (sweeps/run/mpi_run.h). Compiled only with
// -DROASWEEP_MPI=ON.
#include "sweeps/run/mpi_run.h"

#include <mpi.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "sweeps/run/data_files.h"
#include "sweeps/run/run_results.h"

namespace roasweep {

namespace {

enum Tag : int { kReady = 1, kResult = 2, kWork = 3, kStop = 4 };

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

// Receives the next message from `source` (MPI_ANY_SOURCE allowed); returns its text.
std::string receive(int source, MPI_Status& st) {
  check(MPI_Probe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &st), "MPI_Probe");
  int n = 0;
  check(MPI_Get_count(&st, MPI_CHAR, &n), "MPI_Get_count");
  std::string buf(static_cast<std::size_t>(n), '\0');
  check(MPI_Recv(buf.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  return buf;
}

}  // namespace

bool mpi_enabled() { return mpi_size() > 1; }

int mpi_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int mpi_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

MpiDistributor::MpiDistributor() : stopped_(static_cast<std::size_t>(mpi_size()), 0) {
  stopped_[0] = 1;  // the master itself
}

MpiDistributor::~MpiDistributor() {
  try {
    release_workers();
  } catch (...) {
    // MPI failed while stopping: mpirun ends the job.
  }
}

int MpiDistributor::workers() const { return static_cast<int>(stopped_.size()) - 1; }

void MpiDistributor::run(const std::vector<std::size_t>& todo,
                         const std::function<void(std::size_t, JournalRecord)>& done,
                         const std::function<bool()>& stop) {
  std::unordered_map<std::size_t, std::size_t> position;  // point index -> k in todo
  for (std::size_t k = 0; k < todo.size(); ++k) position[todo[k]] = k;
  std::size_t next = 0;
  int active = 0;
  for (char s : stopped_) active += !s;
  while (active > 0) {
    MPI_Status st;
    const std::string msg = receive(MPI_ANY_SOURCE, st);
    const int worker = st.MPI_SOURCE;
    if (st.MPI_TAG == kResult) {
      bool is_header = false;
      JournalPoint p;
      if (!decode_line(msg, is_header, p) || is_header || !position.count(p.index))
        throw std::runtime_error("MPI: rank " + std::to_string(worker) + " sent a malformed result");
      done(position[p.index], std::move(p.data));
    } else if (st.MPI_TAG != kReady) {
      throw std::runtime_error("MPI: unexpected message tag " + std::to_string(st.MPI_TAG));
    }
    if (next < todo.size() && !stop()) {
      const std::uint64_t i = todo[next++];
      check(MPI_Send(&i, 1, MPI_UINT64_T, worker, kWork, MPI_COMM_WORLD), "MPI_Send");
    } else {
      const std::uint64_t none = 0;
      check(MPI_Send(&none, 1, MPI_UINT64_T, worker, kStop, MPI_COMM_WORLD), "MPI_Send");
      stopped_[static_cast<std::size_t>(worker)] = 1;
      --active;
    }
  }
}

void MpiDistributor::release_workers() {
  for (std::size_t w = 1; w < stopped_.size(); ++w) {
    if (stopped_[w]) continue;
    MPI_Status st;
    receive(static_cast<int>(w), st);  // its request (kReady) or a result nobody needs now
    const std::uint64_t none = 0;
    check(MPI_Send(&none, 1, MPI_UINT64_T, static_cast<int>(w), kStop, MPI_COMM_WORLD), "MPI_Send");
    stopped_[w] = 1;
  }
}

void mpi_worker(const SweepConfig& cfg) {
  FileDataSource data;
  Integrator integ;
  const ResultSchema schema = sweep_schema(cfg);
  check(MPI_Send(nullptr, 0, MPI_CHAR, 0, kReady, MPI_COMM_WORLD), "MPI_Send");
  for (;;) {
    std::uint64_t i = 0;
    MPI_Status st;
    check(MPI_Recv(&i, 1, MPI_UINT64_T, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &st), "MPI_Recv");
    if (st.MPI_TAG == kStop) return;
    const std::size_t index = static_cast<std::size_t>(i);
    const std::string line = encode_point(JournalPoint{index, solve_sweep_point(cfg, schema, index, data, integ)});
    check(MPI_Send(line.data(), static_cast<int>(line.size()), MPI_CHAR, 0, kResult, MPI_COMM_WORLD),
          "MPI_Send");
  }
}

}  // namespace roasweep
