// End-to-end tests of `roasweep run` / `roasweep info` (the CLI binary, ROASWEEP_BINARY):
// exit status 2 and no file for bad configs, bit-identical datasets for 1 and 2 threads,
// SIGKILL / SIGINT part-way + --resume equal to the uninterrupted run, a truncated journal
// record redone, and the paper's trends on small sweeps.
//
// Sources: the trends are those of seed 000 Figs. 5 and 6
// (ROA' widens with the slew rate S, with the viscosity, and with a smaller ball radius r),
// also visible in our full-resolution runs of sweeps/configs/fig5.toml and fig6.toml.
// Equality is exact (bitwise for doubles, NaN included); only the measured wall time per
// point and the provenance attributes in kVolatileRootAttrs may differ between runs.
// Sweeps here are small (fixed beta or tol_mm = 0.05) to keep the suite fast; no assertion
// depends on timing (kills are triggered by journal contents, not by clocks).
#include "outputs/h5.h"
#include "outputs/journal.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/run_results.h"
#include "sweeps/run/runner.h"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "results_diff.h"
#include "sweep_support.h"


namespace fs = std::filesystem;

namespace roasweep {
namespace {

using namespace sweeptest;

// The shared small sweep (40 points, fixed beta, coarse tolerance).
const std::string kSmallSweep = slurp(std::string(ROASWEEP_SOURCE_DIR) + "/tests/fixtures/small_sweep.toml");

class SweepRuns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    write(dir_->path / "small.toml", kSmallSweep);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  // The runs of the sweep with 1 and 2 threads, made on first use (sweep_support.h).
  static fs::path ref1() { return reference_run(dir_->path, config(), "1"); }
  static fs::path ref2() { return reference_run(dir_->path, config(), "2"); }
  static fs::path config() { return dir_->path / "small.toml"; }
  static TempDir* dir_;
};
TempDir* SweepRuns::dir_ = nullptr;

TEST_F(SweepRuns, OneAndTwoThreadsGiveIdenticalDatasets) {
  ASSERT_TRUE(fs::exists(ref1()) && fs::exists(ref2()));
  const auto d = differences(ref1(), ref2());
  EXPECT_TRUE(d.empty()) << d.front();
  // The journal is removed after a successful run.
  EXPECT_FALSE(fs::exists(ref1().string() + ".journal"));
  // Every point of this sweep is ok (fixed beta 1e-6 stabilises all of them).
  for (double s : dataset(ref2(), "results/status")) EXPECT_EQ(s, 0);
}

TEST_F(SweepRuns, SigkillPartWayThenResumeEqualsTheUninterruptedRun) {
  TempDir t;
  const fs::path out = t.path / "killed.h5", journal = out.string() + ".journal";
  const pid_t pid = spawn({"run", config().string(), "--quiet", "--threads", "1", "-o", out.string()},
                          t.path / "err1");
  int st = 0;
  ASSERT_TRUE(signal_after(pid, journal, 4, SIGKILL, &st)) << "the run finished before the kill";
  ASSERT_TRUE(WIFSIGNALED(st));
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(journal));
  const std::size_t kept = lines_in(journal) - 1;  // header line
  ASSERT_LT(kept, 40u);
  const CliResult r = run_cli("run " + quote(config().string()) + " --threads 2 --resume -o " + quote(out.string()),
                              t.path / "err2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find(std::to_string(kept) + " already done (resumed)"), std::string::npos) << r.err;
  const auto d = differences(ref2(), out);
  EXPECT_TRUE(d.empty()) << d.front();
  h5::Handle f = h5::open_file_read(out.string());
  EXPECT_EQ(h5::read_attr_number(f, "resumed_points"), static_cast<double>(kept));
}

TEST_F(SweepRuns, TruncatedLastJournalRecordIsDetectedAndRedone) {
  TempDir t;
  const fs::path out = t.path / "trunc.h5", journal = out.string() + ".journal";
  const pid_t pid = spawn({"run", config().string(), "--quiet", "--threads", "1", "-o", out.string()},
                          t.path / "err1");
  int st = 0;
  ASSERT_TRUE(signal_after(pid, journal, 5, SIGKILL, &st)) << "the run finished before the kill";
  // Simulate a crash in the middle of an append: cut the last record in half.
  std::string j = slurp(journal);
  const std::size_t last_start = j.rfind('\n', j.size() - 2) + 1;
  j.resize(last_start + (j.size() - last_start) / 2);
  write(journal, j);
  const CliResult r = run_cli("run " + quote(config().string()) + " --threads 2 --resume -o " + quote(out.string()),
                              t.path / "err2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("truncated last record"), std::string::npos) << r.err;
  const auto d = differences(ref2(), out);
  EXPECT_TRUE(d.empty()) << d.front();
}

TEST_F(SweepRuns, SigintStopsWithAMessageAndTheRunCanBeResumed) {
  TempDir t;
  const fs::path out = t.path / "int.h5", journal = out.string() + ".journal";
  const pid_t pid = spawn({"run", config().string(), "--quiet", "--threads", "2", "-o", out.string()},
                          t.path / "err1");
  int st = 0;
  ASSERT_TRUE(signal_after(pid, journal, 3, SIGINT, &st)) << "the run finished before SIGINT";
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), kExitInterrupted);
  const std::string err = slurp(t.path / "err1");
  EXPECT_NE(err.find("interrupted by SIGINT"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
  // Without --resume or --force the journal is not silently discarded.
  CliResult r = run_cli("run " + quote(config().string()) + " -o " + quote(out.string()), t.path / "err2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("use --resume"), std::string::npos) << r.err;
  r = run_cli("run " + quote(config().string()) + " --quiet --resume -o " + quote(out.string()), t.path / "err3");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto d = differences(ref2(), out);
  EXPECT_TRUE(d.empty()) << d.front();
}

TEST_F(SweepRuns, ExistingOutputIsNotOverwrittenWithoutForce) {
  TempDir t;
  const fs::path out = t.path / "x.h5";
  fs::copy_file(ref2(), out);
  const auto before = fs::last_write_time(out);
  CliResult r = run_cli("run " + quote(config().string()) + " -o " + quote(out.string()), t.path / "e");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("exists; use --force"), std::string::npos) << r.err;
  EXPECT_EQ(fs::last_write_time(out), before);
  EXPECT_EQ(t.files(), std::vector<std::string>{"x.h5"});
}

TEST_F(SweepRuns, InfoSummarisesAResultsFile) {
  std::string out;
  const CliResult r = run_cli("info " + quote(ref2().string()), dir_->path / "einfo", &out);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* s : {"roasweep-results version 2", "dimensions: medium x slew_rate\n", "slew_rate: 20 values from 0.03 to 0.16 m/s",
                        "medium: 2 values {vacuum, soybean_oil}", "x_L", "float64 (2, 20)",
                        "status: 40 of 40 points ok"})
    EXPECT_NE(out.find(s), std::string::npos) << s << " not in:\n" << out;
  const CliResult bad = run_cli("info " + quote(config().string()), dir_->path / "einfo2");
  EXPECT_EQ(bad.status, 2);
}

TEST_F(SweepRuns, ResumeRefusesAJournalOfAnotherConfig) {
  TempDir t;
  const fs::path out = t.path / "other.h5";
  JournalRecord header;
  header.texts["fingerprint"] = "00000000";  // not this config's
  header.numbers["points"] = 40;
  { JournalWriter w(out.string() + ".journal", header); }
  const CliResult r = run_cli("run " + quote(config().string()) + " --resume -o " + quote(out.string()),
                              t.path / "e");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("was written for a different config or program"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// ---- bad configs: exit status 2, a message naming the problem, no file written --------

struct BadCase {
  const char* name;
  std::string body;       // config text
  std::string extra;      // extra CLI args ({DIR} = the temp dir)
  std::string expected;   // part of the message
};

// A run solves each point from the System its build check kept (one build per point): the
// same records, to the bit, as a point built by its own job (the straightforward path).
TEST(SweepPointsBuiltOnce, SolvingFromTheCheckedSystemGivesTheSameRecord) {
  const SweepConfig cfg = parse_config(kSmallSweep, "small_sweep.toml");
  FileDataSource data;
  std::vector<std::shared_ptr<const System>> built;
  check_points_buildable(cfg, data, &built);
  ASSERT_EQ(built.size(), cfg.points.size());
  const ResultSchema schema = sweep_schema(cfg);
  Integrator integ;
  for (std::size_t i : {std::size_t{0}, std::size_t{19}, std::size_t{20}, cfg.points.size() - 1}) {
    SCOPED_TRACE(i);
    ASSERT_NE(built[i], nullptr);
    JournalRecord a = solve_sweep_point(cfg, schema, i, data, integ, built[i].get());
    JournalRecord b = solve_sweep_point(cfg, schema, i, data, integ);
    ASSERT_EQ(a.number("status", -1), kStatusOk) << a.text("error");
    a.numbers.erase("wall_time");
    b.numbers.erase("wall_time");
    ASSERT_EQ(a.numbers.size(), b.numbers.size());
    for (const auto& [key, value] : a.numbers) {
      ASSERT_EQ(b.numbers.count(key), 1u) << key;
      const double other = b.numbers.at(key);
      EXPECT_TRUE(value == other || (std::isnan(value) && std::isnan(other))) << key << ": " << value << " vs " << other;
    }
    EXPECT_EQ(a.texts, b.texts);
  }
  // A point the model rejects (no equilibrium for so weak a magnet): an error, nothing kept.
  const SweepConfig bad = parse_config(
      "[sweep]\n[[sweep.axis]]\nkey = \"magnet_scale\"\nvalues = [1, 1e-6]\n", "bad.toml");
  EXPECT_THROW(check_points_buildable(bad, data, &built), InputError);
  EXPECT_TRUE(built.empty());
}

TEST(BadConfigs, ExitTwoWithAClearMessageAndTouchNoFile) {
  const std::string axis = "[sweep]\n[[sweep.axis]]\nkey = \"slew_rate_mm_per_s\"\nvalues = [50, 100]\n";
  const std::vector<BadCase> cases = {
      {"unknown key", "[model]\nradius_mm = 0.5\nmagnet_strength = 2\n" + axis, "",
       "bad.toml:3: [model] magnet_strength: unknown key"},
      {"wrong type", "[model]\nradius_mm = [0.5]\n" + axis, "",
       "bad.toml:2: [model] radius_mm: wrong type: expected a number, got an array"},
      {"negative radius", "[model]\nradius_mm = -1\n" + axis, "",
       "bad.toml:2: [model] radius_mm = -1 is out of range; allowed (0, 100] mm"},
      {"empty axis", "[sweep]\n[[sweep.axis]]\nkey = \"radius_mm\"\nvalues = []\n", "",
       "bad.toml:4: [[sweep.axis]] #1 (radius_mm) values: empty axis"},
      {"unknown medium", "[sweep]\n[[sweep.axis]]\nkey = \"medium\"\nvalues = [\"vacuum\", \"ketchup\"]\n",
       "", "unknown medium 'ketchup'"},
      {"unwritable output (missing directory)", axis, "-o {DIR}/no/such/dir/out.h5",
       "directory '{DIR}/no/such/dir' does not exist"},
      {"unwritable output (a file as directory)", axis, "-o {DIR}/bad.toml/out.h5", "does not exist"},
      {"output is a directory", axis, "-o {DIR}", "is a directory"},
  };
  for (const BadCase& c : cases) {
    TempDir t;
    const std::string dir = t.path.string();
    auto subst = [&](std::string s) {
      for (std::size_t p; (p = s.find("{DIR}")) != std::string::npos;) s.replace(p, 5, dir);
      return s;
    };
    write(t.path / "bad.toml", c.body + "[output]\npath = \"" + dir + "/out.h5\"\n");
    const CliResult r = run_cli("run " + quote((t.path / "bad.toml").string()) + " " + subst(c.extra),
                                fs::temp_directory_path() / ("roasweep-bad-" + std::to_string(::getpid())));
    EXPECT_EQ(r.status, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(subst(c.expected)), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << c.name;
    EXPECT_EQ(t.files(), std::vector<std::string>{"bad.toml"}) << c.name << ": a file was written";
  }
}

// ---- trends of seed 000 on small sweeps -------------------------------------------------

class Trends : public ::testing::Test {
 protected:
  // Runs `body` (beta optimised, tol_mm = 0.05) and returns the output path.
  fs::path run(const std::string& name, const std::string& body, const std::string& args = "") {
    write(dir_.path / (name + ".toml"), "[roa]\ntol_mm = 0.05\n" + body);
    const fs::path out = dir_.path / (name + ".h5");
    const CliResult r = run_cli("run " + quote((dir_.path / (name + ".toml")).string()) + " --quiet -o " +
                                    quote(out.string()) + " " + args,
                                dir_.path / "err");
    // 0, or 1 when points carry status flags (e.g. corn syrup: extrapolated); the file is written.
    EXPECT_TRUE(r.status == 0 || r.status == 1) << r.err;
    EXPECT_TRUE(fs::exists(out)) << r.err;
    return out;
  }
  TempDir dir_;
  static constexpr double kMargin = 0.1e-3;  // 2 x tol_mm: a step must exceed the tolerance
};

TEST_F(Trends, RoaWidensWithTheSlewRate) {
  // Seed 000 Fig. 5: both sides grow with S for vacuum and soybean oil.
  const fs::path f = run("slew", "[sweep]\n[[sweep.axis]]\nkey = \"medium\"\nvalues = [\"vacuum\", \"soybean_oil\"]\n"
                                 "[[sweep.axis]]\nkey = \"slew_rate_mm_per_s\"\nvalues = [40, 80, 160]\n");
  const auto xL = dataset(f, "results/x_L"), xH = dataset(f, "results/x_H");
  for (int m = 0; m < 2; ++m)
    for (int i = 0; i + 1 < 3; ++i) {
      EXPECT_GT(xL[m * 3 + i + 1], xL[m * 3 + i] + kMargin) << "medium " << m << " S index " << i;
      EXPECT_GT(xH[m * 3 + i + 1], xH[m * 3 + i] + kMargin) << "medium " << m << " S index " << i;
    }
}

TEST_F(Trends, RoaWidensWithTheViscosity) {
  // Seed 000 Fig. 5 at S = 81.62 mm/s: the width x_L + x_H grows from vacuum to corn syrup
  // (media in order of viscosity, data/media.csv).
  const fs::path f = run("visc", "[sweep]\n[[sweep.axis]]\nkey = \"medium\"\n"
                                 "values = [\"vacuum\", \"blood\", \"soybean_oil\", \"olive_oil\", \"corn_syrup\"]\n");
  const auto xL = dataset(f, "results/x_L"), xH = dataset(f, "results/x_H");
  const auto eta = dataset(f, "derived/viscosity");
  for (int i = 0; i + 1 < 5; ++i) {
    EXPECT_LT(eta[i], eta[i + 1]);
    EXPECT_GT(xL[i + 1] + xH[i + 1], xL[i] + xH[i] + kMargin) << "medium index " << i;
  }
}

TEST_F(Trends, OptimisedBetaResultsAreThreadIndependentToo) {
  // Identical to the last bit for --threads 1 and 2, here on the beta optimiser's
  // path (warm-started ROA' searches), over media of very different cost.
  const std::string body = "[sweep]\n[[sweep.axis]]\nkey = \"medium\"\n"
                           "values = [\"corn_syrup\", \"vacuum\", \"olive_oil\"]\n";
  const fs::path a = dir_.path / "opt-1thread.h5";
  fs::rename(run("opt", body, "--threads 1"), a);  // same config file: same config_path
  const fs::path b = run("opt", body, "--threads 2");
  const auto d = differences(a, b);
  EXPECT_TRUE(d.empty()) << d.front();
}

TEST_F(Trends, RoaWidensWithASmallerBall) {
  // Seed 000 Fig. 6 (olive oil): both sides shrink as r grows over 0.5-1.5 mm.
  const fs::path f = run("radius", "[model]\nmedium = \"olive_oil\"\n[sweep]\n[[sweep.axis]]\n"
                                   "key = \"radius_mm\"\nvalues = [0.5, 1.0, 1.5]\n");
  const auto xL = dataset(f, "results/x_L"), xH = dataset(f, "results/x_H");
  for (int i = 0; i + 1 < 3; ++i) {
    EXPECT_LT(xL[i + 1] + kMargin, xL[i]) << "radius index " << i;
    EXPECT_LT(xH[i + 1] + kMargin, xH[i]) << "radius index " << i;
  }
}

}  // namespace
}  // namespace roasweep
