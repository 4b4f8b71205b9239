// End to end through the CLI binary: solver faults recorded per point with CVODE's message (a
// failing solver, an absurd tolerance that exhausts the step budget).
#include "results_diff.h"
#include "sweep_support.h"
#include "test_reliability_support.h"

#include <sys/mount.h>
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <utility>

namespace roasweep {

namespace {

// ---- solver faults ----------------------------------------------------------------------

// Corn syrup is stiff (sigma ~ 3200 1/s: README "Simulation"); with Adams forced and a small
// step budget its simulations use up the budget (CV_TOO_MUCH_WORK), while vacuum's do not.
const std::string kSolverFaultSweep = R"(# one point fails in the solver
[controller]
beta = 1e-6
[roa]
tol_mm = 0.1
[simulation]
method = "adams"
max_steps = 1000
[sweep]
[[sweep.axis]]
key = "medium"
values = ["vacuum", "corn_syrup"]
)";

TEST_F(Reliability, SolverFailuresAreRecordedPerPointWithCvodesMessage) {
  TempDir t;
  write(t.path / "fault.toml", kSolverFaultSweep);
  const fs::path out = t.path / "fault.h5";
  const CliResult r = run_cli("run " + quote((t.path / "fault.toml").string()) + " --quiet -o " + quote(out.string()),
                              t.path / "err");
  EXPECT_EQ(r.status, 1) << "exit status 1: file written, some points failed: " << r.err;
  ASSERT_TRUE(fs::exists(out));
  const auto status = dataset(out, "results/status");
  const auto failures = dataset(out, "results/count_solver_failure");
  const auto converged = dataset(out, "results/count_converged");
  ASSERT_EQ(status.size(), 2u);
  // vacuum: complete, no failure
  EXPECT_EQ(status[0], 0);
  EXPECT_EQ(failures[0], 0);
  EXPECT_GT(converged[0], 0);
  // corn syrup: solver_failure recorded, with CVODE's flag name in the message
  EXPECT_NE(static_cast<int>(status[1]) & kStatusSolverFailure, 0);
  EXPECT_GT(failures[1], 0);
  h5::Handle f = h5::open_file_read(out.string());
  h5::Handle g = h5::open_group(f, "results");
  const auto msg = h5::read_strings(g, "message");
  EXPECT_EQ(msg[0], "");
  EXPECT_NE(msg[1].find("CV_TOO_MUCH_WORK"), std::string::npos) << msg[1];
  EXPECT_NE(msg[1].find("step budget of 1000"), std::string::npos) << msg[1];
  // `roasweep info` says so.
  std::string info;
  const CliResult ri = run_cli("info " + quote(out.string()), t.path / "einfo", &info);
  ASSERT_EQ(ri.status, 0) << ri.err;
  EXPECT_NE(info.find("status: 1 of 2 points ok"), std::string::npos) << info;
  EXPECT_NE(info.find("FAILURES: 1 point with solver failures"), std::string::npos) << info;
  EXPECT_NE(info.find("point 1 solver failure: CV_TOO_MUCH_WORK"), std::string::npos) << info;
}

TEST_F(Reliability, RoaReportsTheSolverFailureMessage) {
  // The same corn-syrup point through `roasweep roa`: exit 1, the message in the JSON.
  std::string out;
  const CliResult r = run_cli("roa --json --beta 1e-6 --medium corn_syrup --method adams --max-steps 1000 "
                              "--tol-mm 0.1",
                              dir_->path / "roa-err", &out);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(out.find("\"solver_message\": \"CV_TOO_MUCH_WORK: step budget of 1000"), std::string::npos) << out;
  EXPECT_NE(out.find("solver_failure"), std::string::npos) << out;
}

TEST_F(Reliability, AbsurdToleranceExhaustsTheStepBudgetAndIsRecorded) {
  // rtol and atol at the bottom of their ranges (1e-14, 1e-20): CVODE's steps shrink until the
  // per-simulation budget (here 20000) is used up — measured: 1 of the point's simulations
  // (the settling run over 5 s) ends as solver_failure. CVODE itself accepts these tolerances
  // (its CV_TOO_MUCH_ACC needs rtol near 1e-16, outside the schema), so the flag is
  // CV_TOO_MUCH_WORK, reported under CVODE's name by engine/integrator.cpp.
  TempDir t;
  write(t.path / "tol.toml", "[controller]\nbeta = 1e-6\n[roa]\ntol_mm = 0.5\nscan_max_mm = 2\n"
                             "[simulation]\nrtol = 1e-14\natol = 1e-20\nmax_steps = 20000\n"
                             "[sweep]\n[[sweep.axis]]\nkey = \"medium\"\nvalues = [\"vacuum\"]\n");
  const fs::path out = t.path / "tol.h5";
  const CliResult r = run_cli("run " + quote((t.path / "tol.toml").string()) + " --quiet -o " + quote(out.string()),
                              t.path / "err");
  ASSERT_EQ(r.status, 1) << r.err;
  EXPECT_GT(dataset(out, "results/count_solver_failure")[0], 0);
  h5::Handle f = h5::open_file_read(out.string());
  h5::Handle g = h5::open_group(f, "results");
  const std::string msg = h5::read_strings(g, "message")[0];
  EXPECT_EQ(msg.rfind("CV_", 0), 0u) << msg;
  std::string info;
  ASSERT_EQ(run_cli("info " + quote(out.string()), t.path / "einfo", &info).status, 0);
  EXPECT_NE(info.find("FAILURES: 1 point with solver failures"), std::string::npos) << info;
  EXPECT_NE(info.find(msg), std::string::npos) << info;
}

}  // namespace
}  // namespace roasweep
