// `mpirun -np K roasweep run CONFIG` (built with -DROASWEEP_MPI=ON only; sweeps/run/mpi_run.h).
//
// Source: the MPI run equals the threaded run. Equality is
// exact outside the provenance of the run (tests/results_diff.h), as for threads, resume
// and shard + merge. K = 2 (one worker rank) and K = 3 (two workers taking points
// dynamically), oversubscribed so that it runs on a 2-core machine. The sweep has 12 cheap
// points (fixed beta, tol_mm = 0.05) of unequal cost (vacuum and soybean oil).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "outputs/results_file.h"
#include "outputs/regress.h"
#include "results_diff.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace roasweep {
namespace {

using testing::roasweep_cmd;
using testing::run_command;

const std::string kSweep = testing::source_text("tests/baselines/ctest_small.toml");  // 2 media x 3 slew rates

std::string mpirun(int ranks, const std::string& args) {
  return std::string(ROASWEEP_MPIEXEC) + " --oversubscribe --allow-run-as-root -np " + std::to_string(ranks) +
         " " + roasweep_cmd(args);
}

TEST(Mpi, MpirunResultEqualsTheThreadedRun) {
  const fs::path dir = fs::temp_directory_path() / ("roasweep-mpi-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string cfg = (dir / "sweep.toml").string();
  std::ofstream(cfg) << kSweep;
  const std::string threaded = (dir / "threads.h5").string();
  auto r = run_command(roasweep_cmd("run " + cfg + " --quiet --threads 2 -o " + threaded));
  ASSERT_EQ(r.status, 0) << r.err;
  for (int ranks : {2, 3}) {
    const std::string out = (dir / ("mpi" + std::to_string(ranks) + ".h5")).string();
    r = run_command(mpirun(ranks, "run " + cfg + " -o " + out));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("on " + std::to_string(ranks - 1) + " MPI worker rank"), std::string::npos) << r.err;
    const auto d = differences(threaded, out);
    EXPECT_TRUE(d.empty()) << ranks << " ranks: " << d.size() << " differences, first: " << d.front();
    EXPECT_EQ(root_attr_text(read_results(out), "threads"), std::to_string(ranks - 1));
    EXPECT_FALSE(fs::exists(out + ".journal"));
  }
  // A bad output path is reported once, by rank 0, and every rank exits (no hang).
  r = run_command(mpirun(3, "run " + cfg + " -o " + (dir / "no/such/dir/x.h5").string()));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace roasweep
