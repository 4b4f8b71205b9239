// The schema's command-line views: bad values, typos, per-model help and the information flags'
// exit codes, and a run's paths (config, output, lock, relative data paths). Sources of the
// expected values: the schema tables themselves and constructed cases.
#include "engine/error.h"
#include "engine/region.h"
#include "engine/text.h"
#include "models/pm_levitation.h"
#include "models/registry.h"
#include "outputs/regress.h"
#include "outputs/results_file.h"
#include "outputs/results_report.h"
#include "sweeps/cli/cli_common.h"
#include "sweeps/run/analysis.h"
#include "sweeps/schema/config.h"
#include "sweeps/run/data_files.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/run/run_files.h"
#include "sweeps/schema/settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.h"

namespace roasweep {

namespace {

namespace fs = std::filesystem;

using testing::roasweep_cmd;

using testing::run_command;

// ---- the CLI: bad input and what a new user meets ---------------------------------------
void expect_exit2(const std::string& args, const std::string& mention) {
  const auto r = run_command(roasweep_cmd(args));
  EXPECT_EQ(r.status, 2) << args << "\n" << r.out << r.err;
  EXPECT_NE(r.err.find(mention), std::string::npos) << args << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
}

class RunPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("roasweep-schema-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST(CliSchema, BadValuesAreExitTwoNamingTheValue) {
  expect_exit2("roa --beta 1e300", "--beta = 1e+300 is out of range; allowed (0, 1e+08]");
  expect_exit2("simulate --x0 nan", "--x0 = 'nan' is not a finite number");
  expect_exit2("roa --scan-step 1e-9 --scan-max 10000 --beta 1e-6", "at most 1000000");
  expect_exit2("roa --model em1d --beta 1e-6", "--beta is not a setting of model 'em1d'");
  expect_exit2("roa --model em1d --medium vacuum", "--medium is not a setting of model 'em1d'");
}

TEST(CliSchema, TyposGetDidYouMean) {
  expect_exit2("simualte --x0 1", "did you mean 'simulate'?");
  expect_exit2("roa --slewrate 100", "did you mean '--slew-rate'?");
  expect_exit2("roa --medium soybean --beta 1e-6", "did you mean 'soybean_oil'?");
  expect_exit2("roa --model em1 --help", "did you mean 'em1d'?");
  expect_exit2("roa --method bfd", "did you mean 'bdf'?");
  // Flags typed before the subcommand: the message names the flag and the order.
  expect_exit2("--model em1d roa", "'--model' comes before the subcommand 'roa': flags go after it");
  expect_exit2("--model=em1d roa", "'--model=em1d' comes before the subcommand 'roa'");
  expect_exit2("--threads 2 run x.toml", "'--threads' comes before the subcommand 'run'");
  expect_exit2("nosuch --model em1d", "'nosuch' is not a subcommand");
}

TEST(CliSchema, HelpIsPerModelAndInOneFormat) {
  const auto pm = run_command(roasweep_cmd("roa --help"));
  const auto em = run_command(roasweep_cmd("roa --model em1d --help"));
  ASSERT_EQ(pm.status, 0);
  ASSERT_EQ(em.status, 0);
  EXPECT_NE(pm.out.find("--slew-rate mm/s"), std::string::npos) << pm.out;
  EXPECT_NE(pm.out.find("[mm/s; (0, 100000]; default 81.62]"), std::string::npos) << pm.out;
  EXPECT_EQ(em.out.find("--slew-rate"), std::string::npos);  // not em1d's
  EXPECT_EQ(em.out.find("--beta"), std::string::npos);
  EXPECT_NE(em.out.find("--set-point"), std::string::npos);
  // No CLI11-formatted defaults or ranges ("FLOAT:FLOAT in [...]=").
  EXPECT_EQ(pm.out.find(" in ["), std::string::npos) << pm.out;
  // The tuning of ce152 is rho in flags, as in JSON and text.
  const auto ce = run_command(roasweep_cmd("roa --model ce152 --help"));
  EXPECT_NE(ce.out.find("--rho NUMBER|optimize"), std::string::npos) << ce.out;
  EXPECT_NE(ce.out.find("--optimize-rho"), std::string::npos);
}

TEST(CliSchema, InformationFlagsExitZeroFailOnMakesThemExitOne) {
  // Olive oil, r = 0.05 mm: no beta meets T_s = 1 s (README, Fig. 6): flagged, but the ROA'
  // at the best-settling beta is a valid result: exit 0; --fail-on names it: exit 1.
  const auto r = run_command(roasweep_cmd("roa --radius 0.05 --medium olive_oil --json"));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  const std::string status = nlohmann::json::parse(r.out)["status"];
  EXPECT_NE(status.find("settling_infeasible"), std::string::npos) << status;
  EXPECT_EQ(run_command(roasweep_cmd("roa --radius 0.05 --medium olive_oil --fail-on settling_infeasible")).status, 1);
  EXPECT_EQ(run_command(roasweep_cmd("roa --radius 0.05 --medium olive_oil --fail-on extrapolated,any")).status, 1);
  EXPECT_EQ(run_command(roasweep_cmd("roa --radius 0.05 --medium olive_oil --fail-on scan_limit")).status, 0);
  const auto bad = run_command(roasweep_cmd("roa --fail-on extrapolate"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("'extrapolate' is not a status flag (did you mean 'extrapolated'?)"), std::string::npos)
      << bad.err;
}

TEST(CliSchema, HelpOfEveryPointCommandListsEveryFlagAndTheExitRuleOfTheTable) {
  // The one table (status_bits) says which flags fail; every --help shows it.
  for (const char* cmd : {"roa", "slice", "run"}) {
    const auto h = run_command(roasweep_cmd(std::string(cmd) + " --help"));
    ASSERT_EQ(h.status, 0) << cmd;
    EXPECT_NE(h.out.find("--fail-on"), std::string::npos) << cmd;
    for (const StatusBitInfo& b : status_bits()) {
      const std::string entry = "  " + std::string(b.name) + (b.fails ? " (exit 1): " : ": ");
      EXPECT_NE(h.out.find(entry), std::string::npos) << cmd << " --help lacks " << entry << "\n" << h.out;
    }
  }
  EXPECT_EQ(failing_status_bits(), kStatusSolverFailure | kStatusError);
}

TEST_F(RunPaths, TheConfigIsNeverTheOutput) {
  const fs::path cfg = write("x.toml", "[controller]\nbeta = 1e-6\n[sweep]\n[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n");
  const std::string before = [&] { std::ifstream in(cfg); return std::string(std::istreambuf_iterator<char>(in), {}); }();
  expect_exit2("run " + cfg.string() + " -o " + cfg.string() + " --force --quiet", "is the config file being read");
  std::ifstream in(cfg);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), before);
}

TEST_F(RunPaths, ALiveRunHoldsItsOutputAndASecondRunNamesThePid) {
  const fs::path cfg = write("x.toml", "[controller]\nbeta = 1e-6\n[sweep]\n[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n");
  const fs::path out = dir_ / "out.h5";
  {
    const RunLock held(out.string(), "");  // what a live run holds
    expect_exit2("run " + cfg.string() + " -o " + out.string() + " --quiet",
                 "is being written by pid " + std::to_string(::getpid()));
  }
  // Released: the run goes ahead and leaves no lock file behind.
  const auto r = run_command(roasweep_cmd("run " + cfg.string() + " -o " + out.string() + " --quiet"));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".lock"));
}

TEST_F(RunPaths, RelativeDataPathsAreTheConfigsAndABadOneIsReportedAtItsLine) {
  fs::create_directories(dir_ / "sub");
  fs::copy_file(resolve_data_path("data:magnet_axial_field.csv"), dir_ / "sub" / "field.csv");
  const fs::path cfg = write("sub/x.toml", "[model]\nfield_data = \"field.csv\"\n[controller]\nbeta = 1e-6\n[sweep]\n"
                                           "[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n");
  // Run from another directory: field.csv is found beside the config.
  const auto ok = run_command("cd / && " + roasweep_cmd("run " + cfg.string() + " --dry-run -o " + (dir_ / "o.h5").string()));
  EXPECT_EQ(ok.status, 0) << ok.err;
  write("sub/bad.csv", "distance_mm,field_T\n15,0.1\n16,-1\n");
  const fs::path bad = write("sub/y.toml", "[model]\nfield_data = \"bad.csv\"\n[controller]\nbeta = 1e-6\n[sweep]\n"
                                           "[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n");
  expect_exit2("run " + bad.string() + " --dry-run -o " + (dir_ / "o.h5").string(), bad.string() + ":2: [model] field_data");
}

TEST_F(RunPaths, RunExitsZeroForInformationFlagsOneWithFailOnAndInfoOnAMissingFileSaysSo) {
  const fs::path cfg = write("f.toml", "[model]\nmedium = \"olive_oil\"\n[sweep]\n[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.05]\n");
  const auto r = run_command(roasweep_cmd("run " + cfg.string() + " -o " + (dir_ / "f.h5").string() + " --quiet"));
  EXPECT_EQ(r.status, 0) << r.err;
  const auto f = run_command(roasweep_cmd("run " + cfg.string() + " -o " + (dir_ / "f.h5").string() +
                                          " --quiet --force --fail-on settling_infeasible"));
  EXPECT_EQ(f.status, 1) << f.err;
  const auto info = run_command(roasweep_cmd("info " + (dir_ / "f.h5").string()));
  EXPECT_NE(info.out.find("settling_infeasible 1"), std::string::npos) << info.out;
  expect_exit2("info " + (dir_ / "missing.h5").string(), "No such file or directory");
}

}  // namespace
}  // namespace roasweep
