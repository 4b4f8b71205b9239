// The fixture of the end-to-end reliability tests (tests/test_reliability_*.cpp): a scratch
// directory, the CLI runs and their comparison with the uninterrupted result.
#pragma once
#include "results_diff.h"
#include "sweep_support.h"

#include <sys/mount.h>
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <utility>

// Named, not file-local: the suite Reliability spans the three files, and GoogleTest needs one
// fixture class for a suite.
namespace roasweep {

using namespace sweeptest;

// The shared small sweep: 40 points, fixed beta, coarse tolerance, ~0.05 s of CPU each (as
// tests/test_sweep_runs.cpp).
inline const std::string kSweep = slurp(std::string(ROASWEEP_SOURCE_DIR) + "/tests/fixtures/small_sweep.toml");

inline constexpr std::size_t kPoints = 40;

class Reliability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    write(config(), kSweep);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path config() { return dir_->path / "sweep.toml"; }
  // The uninterrupted reference run (2 threads), made on first use (sweep_support.h).
  static fs::path ref() { return reference_run(dir_->path, config(), "2"); }
  static std::string run_args(const fs::path& out, const std::string& extra = "") {
    return "run " + quote(config().string()) + " --quiet --threads 2 -o " + quote(out.string()) + " " + extra;
  }
  static void expect_equal_to_reference(const fs::path& out) {
    const auto d = differences(ref(), out);
    EXPECT_TRUE(d.empty()) << d.size() << " differences, first: " << d.front();
  }
  static inline TempDir* dir_ = nullptr;
};

inline bool has_partial_files(const TempDir& t) {
  for (const auto& f : t.files())
    if (f.find(".tmp-") != std::string::npos || f.find(".rewrite") != std::string::npos) return true;
  return false;
}

}  // namespace roasweep
