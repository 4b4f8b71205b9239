// End to end through the CLI binary: SIGKILL at many moments of one run + --resume, a stale
// partial results file, a journal without a complete header.
// 
// Expected values: the reference is the uninterrupted run of the same config (bitwise equal
// outside kVolatileRootAttrs / kVolatileDatasets, as in tests/test_sweep_runs.cpp). Kill
// moments come from a fixed-seed LCG, triggered by journal contents plus a random delay, not
// by absolute clocks.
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

// ---- crashes: SIGKILL at many moments of one run, each followed by --resume ---------------
struct Lcg {
  std::uint64_t s;
  std::uint64_t next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return s >> 17;
  }
};

TEST_F(Reliability, SigkillAtManyMomentsThenResumeAlwaysEndsWithTheUninterruptedResult) {
  TempDir t;
  const fs::path out = t.path / "chain.h5", journal = out.string() + ".journal";
  const fs::path errdir = dir_->path;  // stderr files outside t, so t holds only the run's files
  Lcg rng{424242};
  // Kill moments: after k journaled points, k spread over the whole run (the first at 0:
  // during start-up), plus a random delay of 0-40 ms that lands inside simulations, appends,
  // the journal rewrite of a resume or the final HDF5 write.
  std::vector<std::size_t> targets;
  for (int r = 0; r < 24; ++r) targets.push_back(static_cast<std::size_t>(r) * kPoints / 24 + rng.next() % 2);
  for (int r = 0; r < 4; ++r) targets.push_back(kPoints);  // the end: final write
  int kills = 0, finished_early = 0, truncated_seen = 0, partial_cleaned = 0;
  std::string done_at_kill;  // points in the journal after each kill
  bool complete = false;
  for (std::size_t r = 0; r < targets.size() && !complete; ++r) {
    const bool resume = fs::exists(journal);
    std::vector<std::string> args = {"run", config().string(), "--threads", "2", "-o", out.string()};
    if (resume) args.push_back("--resume");
    const fs::path err = errdir / ("chain-err-" + std::to_string(r));
    const pid_t pid = spawn(args, err);
    int st = 0;
    const std::size_t lines = targets[r] + 1;  // + header
    bool killed = false;
    for (long i = 0; i < 200000; ++i) {
      if (::waitpid(pid, &st, WNOHANG) == pid) break;
      if (fs::exists(journal) && lines_in(journal) >= lines) {
        ::usleep(static_cast<useconds_t>(rng.next() % 40000));
        killed = ::kill(pid, SIGKILL) == 0;
        ::waitpid(pid, &st, 0);
        break;
      }
      ::usleep(500);
    }
    const std::string e = slurp(err);
    truncated_seen += e.find("truncated last record") != std::string::npos;
    partial_cleaned += e.find("partial file left by an interrupted write") != std::string::npos;
    if (killed && WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL) {
      ++kills;
    } else {
      ASSERT_TRUE(WIFEXITED(st)) << "round " << r;
      ASSERT_EQ(WEXITSTATUS(st), 0) << "round " << r << ": " << e;
      ++finished_early;
    }
    // Never a results file that is not complete: if OUT exists it is the full result.
    if (fs::exists(out) && !fs::exists(journal)) complete = true;
    if (fs::exists(out)) expect_equal_to_reference(out);
    // Whatever the moment, the journal (when present) is readable, with a header.
    if (fs::exists(journal)) {
      const JournalContents jc = read_journal(journal.string());
      EXPECT_LE(jc.points.size(), kPoints);
      if (killed) done_at_kill += " " + std::to_string(jc.points.size());
    }
  }
  // The final resume (or nothing, if a round already completed it).
  const CliResult fin = run_cli(run_args(out, "--resume"), errdir / "chain-final");
  ASSERT_EQ(fin.status, 0) << fin.err;
  partial_cleaned += fin.err.find("partial file left by an interrupted write") != std::string::npos;
  ASSERT_TRUE(fs::exists(out));
  expect_equal_to_reference(out);
  EXPECT_FALSE(fs::exists(journal));
  EXPECT_FALSE(has_partial_files(t)) << "left: " << ::testing::PrintToString(t.files());
  EXPECT_EQ(t.files(), std::vector<std::string>{"chain.h5"});
  std::printf("[kill chain] %d SIGKILLs landed, %d rounds finished before the kill, %d resumes "
              "dropped a truncated record, %d removed a partial file\n",
              kills, finished_early, truncated_seen, partial_cleaned);
  std::printf("[kill chain] points journaled at each kill:%s (of %zu)\n", done_at_kill.c_str(), kPoints);
  EXPECT_GE(kills, 20);
}

TEST_F(Reliability, StalePartialResultsFileOfAKilledWriteIsRemovedOnResume) {
  // What kill -9 during write_results_atomically leaves: OUT.tmp-PID of a dead process and the
  // complete journal. PID 2^22 + 1 is above the kernel's pid_max (default 4194304).
  TempDir t;
  const fs::path out = t.path / "p.h5", journal = out.string() + ".journal";
  const pid_t pid = spawn({"run", config().string(), "--quiet", "--threads", "2", "-o", out.string()},
                          dir_->path / "stale-err");
  int st = 0;
  ASSERT_TRUE(signal_after(pid, journal, 3, SIGKILL, &st));
  write(t.path / "p.h5.tmp-4194305", "partial HDF5 bytes");
  write(journal.string() + ".rewrite", "partial journal rewrite");
  const CliResult r = run_cli("run " + quote(config().string()) + " --threads 2 --resume -o " + quote(out.string()),
                              dir_->path / "stale-err2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("removed " + (t.path / "p.h5.tmp-4194305").string()), std::string::npos) << r.err;
  EXPECT_EQ(t.files(), std::vector<std::string>{"p.h5"});
  expect_equal_to_reference(out);
}

TEST_F(Reliability, JournalWithoutACompleteHeaderStartsOver) {
  // A kill between creating the journal and finishing its header line.
  TempDir t;
  const fs::path out = t.path / "h.h5", journal = out.string() + ".journal";
  write(journal, "1a2b3c");  // part of a header record, no LF
  const CliResult r = run_cli(run_args(out, "--resume"), dir_->path / "hdr-err");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_equal_to_reference(out);
  // A journal with complete but foreign content is still refused.
  write(journal, "not a journal\nat all\n");
  const CliResult r2 = run_cli(run_args(t.path / "h2.h5", "--resume"), dir_->path / "hdr-err2");
  EXPECT_EQ(r2.status, 2) << r2.err;
}

}  // namespace
}  // namespace roasweep
