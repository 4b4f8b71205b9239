// `roasweep run --shard I/N` and `roasweep merge` (outputs/merge.h).
//
// Source: shard + merge equals the single run. Equality is
// exact (bitwise for doubles, NaN included) in every dataset and root attribute except the
// provenance of the run itself (kVolatileRootAttrs, kVolatileDatasets in sweeps/run/runner.h),
// as for the thread-count and resume tests in test_sweep_runs.cpp. The sweep is small
// (10 points, fixed beta, tol_mm = 0.05: about 0.5 s of CPU in all) and split 3 ways so
// that the shards have unequal sizes (4, 3, 3). Missing / duplicated shards, shards of
// another config and bad --shard values must be refused with exit status 2.
#include "outputs/h5.h"
#include "outputs/merge.h"
#include "outputs/regress.h"
#include "outputs/results_file.h"
#include "sweeps/run/runner.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "results_diff.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace roasweep {
namespace {

using testing::roasweep_cmd;
using testing::run_command;

const std::string kSweep = testing::source_text("tests/baselines/ctest_small.toml");  // 2 media x 3 slew rates

class Shards : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("roasweep-shard-" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    std::ofstream(cfg()) << kSweep;
    std::ofstream(other_cfg()) << kSweep << "# another config text\n";
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
  }
  static std::string p(const std::string& name) { return (*dir_ / name).string(); }
  static std::string cfg() { return p("sweep.toml"); }
  static std::string other_cfg() { return p("other.toml"); }
  // The whole run (2 threads) and the shards i/3 (1 thread), each made when a test first
  // asks for it (ctest runs each test in a process of its own, and most need a few of them).
  static std::string single() { return made(p("single.h5"), "--threads 2"); }
  static std::string shard(int i) {
    return made(p("s" + std::to_string(i) + ".h5"), "--threads 1 --shard " + std::to_string(i) + "/3");
  }
  static fs::path* dir_;

 private:
  static std::string made(const std::string& out, const std::string& flags) {
    if (!fs::exists(out)) {
      const auto r = run_command(roasweep_cmd("run " + cfg() + " --quiet " + flags + " -o " + out));
      EXPECT_EQ(r.status, 0) << "run " << flags << ": " << r.err;
    }
    return out;
  }
};
fs::path* Shards::dir_ = nullptr;

TEST_F(Shards, MergedShardsEqualTheSingleRun) {
  const std::string out = p("merged.h5");
  // Shards given out of order on purpose.
  const auto r = run_command(roasweep_cmd("merge " + out + " " + shard(2) + " " + shard(0) + " " + shard(1)));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("6 points from 3 shards"), std::string::npos) << r.err;
  const auto d = differences(single(), out);
  EXPECT_TRUE(d.empty()) << d.size() << " differences, first: " << d.front();
  // And regress agrees, with the tightest tolerances (exact) on every quantity.
  const auto g = run_command(roasweep_cmd("regress " + single() + " " + out + " --tol x_L=0 --tol x_H=0 --tol P=0"));
  EXPECT_EQ(g.status, 0) << g.out;
  const ResultsFile m = read_results(out);
  EXPECT_EQ(root_attr_text(m, "merged_shards"), "3");
  EXPECT_EQ(root_attr_text(m, "points"), "6");
}

TEST_F(Shards, AShardFileRecordsItsShardAndTheWholeGrid) {
  const ResultsFile f = read_results(shard(1));
  EXPECT_EQ(root_attr_text(f, "shard_index"), "1");
  EXPECT_EQ(root_attr_text(f, "shard_count"), "3");
  EXPECT_EQ(root_attr_text(f, "grid_shape"), "2,3");
  EXPECT_EQ(root_attr_text(f, "grid_points"), "6");
  EXPECT_EQ(f.shape, std::vector<hsize_t>{2});
  ASSERT_EQ(f.shard.size(), 1u);
  EXPECT_EQ(f.shard[0].values, (std::vector<double>{1, 4}));  // k mod 3 == 1
  ASSERT_EQ(f.axes.size(), 2u);
  EXPECT_EQ(f.axes[1].values.size(), 3u);  // the whole axis, not the shard's part
}

TEST_F(Shards, MissingDuplicatedOrForeignShardsAreRefused) {
  auto r = run_command(roasweep_cmd("merge " + p("m1.h5") + " " + shard(0) + " " + shard(2)));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing shard 1 of 3"), std::string::npos) << r.err;
  r = run_command(roasweep_cmd("merge " + p("m2.h5") + " " + shard(0) + " " + shard(1) + " " + shard(1) + " " + shard(2)));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("shard 1 of 3 given twice"), std::string::npos) << r.err;
  // A shard of another config (same points, another config text).
  ASSERT_EQ(run_command(roasweep_cmd("run " + other_cfg() + " --quiet --shard 1/3 -o " + p("o1.h5"))).status, 0);
  r = run_command(roasweep_cmd("merge " + p("m3.h5") + " " + shard(0) + " " + p("o1.h5") + " " + shard(2)));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("are shards of different sweeps: root attribute config differs"), std::string::npos) << r.err;
  // A whole-run file is not a shard.
  r = run_command(roasweep_cmd("merge " + p("m4.h5") + " " + single()));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not a shard file"), std::string::npos) << r.err;
  // An output that cannot be written is bad input too, not an internal error.
  r = run_command(roasweep_cmd("merge " + p("no/dir/m5.h5") + " " + shard(0) + " " + shard(1) + " " + shard(2)));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("output " + p("no/dir/m5.h5") + ": directory"), std::string::npos) << r.err;
  for (const char* f : {"m1.h5", "m2.h5", "m3.h5", "m4.h5"}) EXPECT_FALSE(fs::exists(p(f))) << f;
}

TEST_F(Shards, BadShardFlagsAreErrors) {
  for (const char* bad : {"3/3", "a/b", "1", "-1/3", "0/0"}) {
    const auto r = run_command(roasweep_cmd("run " + cfg() + " --quiet --shard " + bad + " -o " + p("bad.h5")));
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_NE(r.err.find("--shard"), std::string::npos) << bad << ": " << r.err;
  }
  const auto r = run_command(roasweep_cmd("run " + cfg() + " --quiet --shard 0/7 -o " + p("bad.h5")));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("has only 6 points"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(p("bad.h5")));
}

}  // namespace
}  // namespace roasweep
