// `roasweep regress` (outputs/regress.h) and the reduced nightly comparison.
//
// Sources: regress detects an injected drift in one point and
// one quantity, passes on identical files, refuses incomparable files — and the reduced
// form of scripts/nightly.sh: tests/baselines/ctest_small.toml run now and compared with
// the blessed tests/baselines/ctest_small.h5 under the default tolerances (x_L, x_H, P
// within the file's bisection tolerance roa_tol_m = 0.05 mm; counts and flags exact).
// Drifts are injected into copies of the blessed file (read_results / write_results_atomically),
// so every case but the reduced nightly run costs no simulation.
#include "outputs/regress.h"
#include "outputs/results_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <string>

#include "test_support.h"

namespace fs = std::filesystem;

namespace roasweep {
namespace {

using testing::roasweep_cmd;
using testing::run_command;

const std::string kBaseline = std::string(ROASWEEP_SOURCE_DIR) + "/tests/baselines/ctest_small.h5";
const std::string kConfig = std::string(ROASWEEP_SOURCE_DIR) + "/tests/baselines/ctest_small.toml";

struct RegressDir {
  fs::path path;
  RegressDir() {
    std::string tmpl = (fs::temp_directory_path() / "roasweep-regress-XXXXXX").string();
    path = ::mkdtemp(tmpl.data());
  }
  ~RegressDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

ResultDataset& result_dataset(ResultsFile& f, const std::string& name) {
  for (auto* g : {&f.results, &f.derived})
    for (ResultDataset& d : *g)
      if (d.name == name) return d;
  throw std::runtime_error("no dataset " + name);
}

double roa_tol(const ResultsFile& f) { return find_attr(f.root, "roa_tol_m")->number; }

std::string write_copy(const ResultsFile& f, const std::string& path) {
  write_results_atomically(path, f);
  return path;
}

testing::CommandResult regress_cli(const std::string& b, const std::string& c, const std::string& extra = "") {
  return run_command(roasweep_cmd("regress '" + b + "' '" + c + "' " + extra));
}

TEST(Regress, PassesOnIdenticalFiles) {
  const auto r = regress_cli(kBaseline, kBaseline);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("within tolerance (exit 0)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("changes"), std::string::npos) << "no changes to report:\n" << r.out;
}

TEST(Regress, DetectsAnInjectedDriftInOnePointAndOneQuantity) {
  RegressDir t;
  ResultsFile f = read_results(kBaseline);
  const double tol = roa_tol(f);
  ASSERT_GT(tol, 0);
  ResultDataset& xh = result_dataset(f, "x_H");
  ASSERT_GT(xh.values.size(), 4u);
  xh.values[4] += 2 * tol;  // twice the bisection tolerance: drift
  const auto r = regress_cli(kBaseline, write_copy(f, t / "drift.h5"));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("DRIFT: 1 value out of tolerance at 1 of"), std::string::npos) << r.out;
  // The row names the point (index and axis values) and the quantity.
  const auto row = r.out.find("\n      4  medium=soybean_oil, slew_rate=81.62");
  ASSERT_NE(row, std::string::npos) << r.out;
  EXPECT_NE(r.out.find("results/x_H", row), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("results/x_L ", row), std::string::npos) << r.out;

  // JSON carries the same single deviation.
  const auto j = regress_cli(kBaseline, t / "drift.h5", "--json");
  EXPECT_EQ(j.status, 1);
  const auto report = nlohmann::json::parse(j.out);
  ASSERT_EQ(report["deviations"].size(), 1u) << j.out;
  EXPECT_EQ(report["deviations"][0]["point"], 4) << j.out;
  EXPECT_EQ(report["deviations"][0]["quantity"], "results/x_H") << j.out;
}

TEST(Regress, ADeviationWithinTheBisectionToleranceIsNotDrift) {
  RegressDir t;
  ResultsFile f = read_results(kBaseline);
  result_dataset(f, "x_L").values[0] -= 0.5 * roa_tol(f);
  const auto r = regress_cli(kBaseline, write_copy(f, t / "ok.h5"));
  EXPECT_EQ(r.status, 0) << r.out;
}

TEST(Regress, CountsAreExactByDefaultAndOverridable) {
  RegressDir t;
  ResultsFile f = read_results(kBaseline);
  result_dataset(f, "simulations").values[2] += 1;
  const std::string c = write_copy(f, t / "count.h5");
  EXPECT_EQ(regress_cli(kBaseline, c).status, 1);
  const auto r = regress_cli(kBaseline, c, "--tol simulations=0,0.5");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(regress_cli(kBaseline, c, "--tol 'count_*=ignore' --tol simulations=ignore").status, 0);
}

TEST(Regress, NanAgainstANumberIsDriftAndNanEqualsNan) {
  RegressDir t;
  ResultsFile f = read_results(kBaseline);
  result_dataset(f, "P").values[1] = NAN;
  EXPECT_EQ(regress_cli(kBaseline, write_copy(f, t / "nan.h5")).status, 1);
  // paper_x_L is NaN at points the paper does not quote: identical files pass (above).
}

TEST(Regress, RefusesIncomparableFiles) {
  RegressDir t;
  const ResultsFile base = read_results(kBaseline);
  {
    ResultsFile f = base;
    f.axes[1].values[0] *= 1.5;  // another slew rate
    const auto r = regress_cli(kBaseline, write_copy(f, t / "axis.h5"));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("axis slew_rate value 0"), std::string::npos) << r.out;
  }
  {
    ResultsFile f = base;
    for (ResultAttr& a : f.root)
      if (a.name == "model") a.text = "em1d";
    const auto r = regress_cli(kBaseline, write_copy(f, t / "model.h5"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("model: 'pm_levitation' in the baseline, 'em1d' in the candidate"), std::string::npos) << r.err;
  }
  {
    // Another shape: the first 3 points only, as a 1-D sweep over one axis.
    ResultsFile f = base;
    f.shape = {3};
    f.axes.resize(1);
    f.axes[0].texts.resize(3, "vacuum");
    for (auto* g : {&f.results, &f.derived})
      for (ResultDataset& d : *g) {
        if (d.type == h5::DType::str) d.texts.resize(3); else d.values.resize(3);
      }
    EXPECT_EQ(regress_cli(kBaseline, write_copy(f, t / "shape.h5")).status, 2);
  }
  {
    ResultsFile f = base;  // marked as shard 0 of 2 (outputs/merge.h)
    f.root.push_back(ResultAttr::integer("shard_index", 0));
    f.root.push_back(ResultAttr::integer("shard_count", 2));
    const auto r = regress_cli(write_copy(f, t / "shard.h5"), kBaseline);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.out.find("merge the shards first"), std::string::npos) << r.out;
  }
  const auto r = regress_cli(kBaseline, kConfig);  // not an HDF5 file
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(kConfig), std::string::npos) << r.err;
}

TEST(Regress, AChangedConfigOrProgramVersionIsReportedNotHidden) {
  RegressDir t;
  ResultsFile f = read_results(kBaseline);
  for (ResultAttr& a : f.root) {
    if (a.name == "config") a.text += "# an added comment\n";
    if (a.name == "program_version") a.text = "9.9.9";
  }
  const auto r = regress_cli(kBaseline, write_copy(f, t / "cfg.h5"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("config text changed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  + # an added comment"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("program_version changed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'9.9.9' (candidate)"), std::string::npos) << r.out;
}

TEST(Regress, AQuantityMissingFromTheCandidateIsDrift) {
  RegressDir t;
  ResultsFile f = read_results(kBaseline);
  f.derived.pop_back();
  const auto r = regress_cli(kBaseline, write_copy(f, t / "missing.h5"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("MISSING from the candidate"), std::string::npos) << r.out;
}

TEST(Regress, BadToleranceFlagsAreErrorsNamingTheFlag) {
  auto r = regress_cli(kBaseline, kBaseline, "--tol x_L");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--tol 'x_L': expected QUANTITY=ABS[,REL]"), std::string::npos) << r.err;
  r = regress_cli(kBaseline, kBaseline, "--tol no_such_thing=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--tol no_such_thing: no such quantity"), std::string::npos) << r.err;
  r = regress_cli(kBaseline, kBaseline, "--tol x_L=-1");
  EXPECT_EQ(r.status, 2);
}

// The reduced nightly: the committed small sweep, run now, against its blessed baseline.
TEST(ReducedNightly, SmallSweepMatchesTheBlessedBaseline) {
  RegressDir t;
  const auto run = run_command(roasweep_cmd("run '" + kConfig + "' --quiet --threads 2 -o '" + t / "now.h5" + "'"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto r = regress_cli(kBaseline, t / "now.h5");
  EXPECT_EQ(r.status, 0) << r.out;
}

}  // namespace
}  // namespace roasweep
