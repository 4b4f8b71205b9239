// End to end through the CLI binary: output faults (directory removed, renamed or read-only
// mid-run, a full disk on a small tmpfs, injected write failures), each ending with a clear
// error, the finished work kept and nothing incomplete presented as a results file.
// 
// Expected values: the reference is the uninterrupted run of the same config (bitwise equal
// outside kVolatileRootAttrs / kVolatileDatasets, as in tests/test_sweep_runs.cpp). The
// full-disk test needs mount(2) (root in a container that allows it); elsewhere it is skipped
// and the injected ENOSPC tests (outputs/fault.h) cover the same code.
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

// ---- output faults -------------------------------------------------------------------------

// Checks the state after an output fault: exit 4, one clear message, no OUT, no partial file;
// the journal holds `at_least` finished points; then --resume (fault removed) completes it.
void expect_stopped_and_resumable(const TempDir& t, const fs::path& out, int status, const std::string& err,
                                  std::size_t at_least, const std::vector<std::string>& mentions) {
  EXPECT_EQ(status, 4) << err;
  for (const std::string& m : mentions) EXPECT_NE(err.find(m), std::string::npos) << m << " not in: " << err;
  EXPECT_EQ(err.find("internal error"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out)) << "an incomplete results file is presented";
  EXPECT_FALSE(has_partial_files(t)) << ::testing::PrintToString(t.files());
  const fs::path journal = out.string() + ".journal";
  ASSERT_TRUE(fs::exists(journal));
  const JournalContents jc = read_journal(journal.string());
  EXPECT_TRUE(jc.has_header);
  EXPECT_GE(jc.points.size(), at_least);
}

// Starts a run into dir/out.h5 and calls `fault` once `points` points are journaled; returns
// the exit status (-1 if the run did not exit normally) and stderr.
std::pair<int, std::string> run_with_fault_after(const fs::path& config, const fs::path& out, std::size_t points,
                                                 const std::function<void()>& fault, const fs::path& errfile,
                                                 const SpawnOptions& so = {}) {
  const pid_t pid = spawn({"run", config.string(), "--quiet", "--threads", "1", "-o", out.string()}, errfile, so);
  const fs::path journal = out.string() + ".journal";
  int st = 0;
  bool exited = false;
  for (long i = 0; i < 200000; ++i) {
    if (::waitpid(pid, &st, WNOHANG) == pid) {
      exited = true;
      break;
    }
    if (fs::exists(journal) && lines_in(journal) >= points + 1) break;
    ::usleep(500);
  }
  if (!exited) {
    fault();
    ::waitpid(pid, &st, 0);
  }
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(errfile)};
}

// A tmpfs of `bytes` at `dir`; false if mounting is not allowed here.
bool mount_small_tmpfs(const fs::path& dir, std::size_t bytes) {
  const std::string opts = "size=" + std::to_string(bytes) + ",mode=0755";
  return ::mount("tmpfs", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, opts.c_str()) == 0;
}

struct Unmount {
  fs::path dir;
  ~Unmount() { ::umount2(dir.c_str(), MNT_DETACH); }
};

TEST_F(Reliability, InjectedWriteFailuresOfTheJournalStopTheRunAndKeepTheFinishedPoints) {
  for (const char* e : {"ENOSPC", "EROFS", "EIO"}) {
    SCOPED_TRACE(e);
    TempDir t;
    const fs::path out = t.path / "j.h5";
    const pid_t pid = spawn({"run", config().string(), "--quiet", "--threads", "1", "-o", out.string()},
                            dir_->path / "inj-err", {{"ROASWEEP_FAULT=journal_append:6:" + std::string(e)}});
    int st = 0;
    ::waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFEXITED(st));
    const std::string err = slurp(dir_->path / "inj-err");
    const std::string text = std::strerror(std::string(e) == "ENOSPC" ? ENOSPC : std::string(e) == "EROFS" ? EROFS : EIO);
    expect_stopped_and_resumable(t, out, WEXITSTATUS(st), err, 5,
                                 {"output error: journal write failed, run stopped", text + " (injected)",
                                  "5 of 40 points were finished and journaled", "--resume"});
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    // The half-written record is detected and redone.
    EXPECT_TRUE(read_journal(out.string() + ".journal").truncated_tail);
    const CliResult r = run_cli(run_args(out, "--resume"), dir_->path / "inj-err2");
    ASSERT_EQ(r.status, 0) << r.err;
    expect_equal_to_reference(out);
  }
}

TEST_F(Reliability, InjectedFailureOfTheFinalWriteKeepsTheJournalAndNoPartialFile) {
  TempDir t;
  const fs::path out = t.path / "w.h5";
  const pid_t pid = spawn({"run", config().string(), "--quiet", "--threads", "2", "-o", out.string()},
                          dir_->path / "fw-err", {{"ROASWEEP_FAULT=results_write:ENOSPC"}});
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  const std::string err = slurp(dir_->path / "fw-err");
  expect_stopped_and_resumable(t, out, WEXITSTATUS(st), err, kPoints,
                               {"cannot write the results file", "No space left on device (injected)",
                                "all 40 points are kept in", "--resume"});
  const CliResult r = run_cli(run_args(out, "--resume"), dir_->path / "fw-err2");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_equal_to_reference(out);
  EXPECT_EQ(t.files(), std::vector<std::string>{"w.h5"});
}

TEST_F(Reliability, OutputDirectoryRemovedMidRunStopsWithAClearError) {
  TempDir t;
  const fs::path d = t.path / "out", out = d / "r.h5";
  fs::create_directory(d);
  const auto [status, err] =
      run_with_fault_after(config(), out, 3, [&] { fs::remove_all(d); }, dir_->path / "rm-err");
  EXPECT_EQ(status, 4) << err;
  EXPECT_NE(err.find("the journal is gone"), std::string::npos) << err;
  EXPECT_NE(err.find("output directory was removed"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d)) << "the run must not recreate the directory";
}

TEST_F(Reliability, OutputDirectoryMovedMidRunKeepsTheFinishedPointsReadable) {
  TempDir t;
  const fs::path d = t.path / "out", moved = t.path / "moved", out = d / "m.h5";
  fs::create_directory(d);
  const auto [status, err] =
      run_with_fault_after(config(), out, 3, [&] { fs::rename(d, moved); }, dir_->path / "mv-err");
  EXPECT_EQ(status, 4) << err;
  EXPECT_NE(err.find("journal write failed, run stopped"), std::string::npos) << err;
  // What was finished is in the moved journal, readable and resumable there.
  const JournalContents jc = read_journal((moved / "m.h5.journal").string());
  EXPECT_TRUE(jc.has_header);
  EXPECT_GE(jc.points.size(), 3u);
  EXPECT_FALSE(fs::exists(moved / "m.h5"));
  const CliResult r = run_cli(run_args(moved / "m.h5", "--resume"), dir_->path / "mv-err2");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_equal_to_reference(moved / "m.h5");
}

TEST_F(Reliability, OutputDirectoryMadeReadOnlyMidRunStopsBeforePresentingAFile) {
  // Root ignores file modes, so the child drops CAP_DAC_OVERRIDE (and friends) from its
  // bounding set before exec; where even that is impossible the test is skipped (the
  // injected EROFS/ENOSPC tests above take the same code path).
  if (!can_drop_dac_override()) GTEST_SKIP() << "cannot make the child subject to file modes";
  TempDir t;
  const fs::path d = t.path / "ro", out = d / "ro.h5";
  fs::create_directory(d);
  // The child must be able to read the config and its own test directory without the override.
  fs::permissions(t.path, fs::perms::all, fs::perm_options::add);
  SpawnOptions so;
  so.drop_dac_override = true;
  const auto [status, err] = run_with_fault_after(
      config(), out, 3, [&] { fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec |
                                                     fs::perms::group_read | fs::perms::group_exec |
                                                     fs::perms::others_read | fs::perms::others_exec); },
      dir_->path / "ro-err", so);
  // The open journal still takes appends (modes are checked at open); the final write cannot
  // create its temporary file.
  EXPECT_EQ(status, 4) << err;
  EXPECT_NE(err.find("cannot write the results file"), std::string::npos) << err;
  EXPECT_NE(err.find("Permission denied"), std::string::npos) << err;
  EXPECT_NE(err.find("all 40 points are kept in"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
  const JournalContents jc = read_journal(out.string() + ".journal");
  EXPECT_EQ(jc.points.size(), kPoints);
  fs::permissions(d, fs::perms::owner_all, fs::perm_options::add);
  const CliResult r = run_cli(run_args(out, "--resume"), dir_->path / "ro-err2");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_equal_to_reference(out);
}

TEST_F(Reliability, FullDiskOnASmallFileSystem) {
  TempDir probe;
  const fs::path m = probe.path / "m";
  fs::create_directory(m);
  if (!mount_small_tmpfs(m, 1 << 20)) GTEST_SKIP() << "mount(2) not permitted: " << std::strerror(errno);
  ::umount2(m.c_str(), MNT_DETACH);
  // Sizes measured here: the journal of the 40 points (from a run whose final write is made
  // to fail) and the results file (the reference).
  const fs::path jprobe = probe.path / "j.h5";
  const pid_t pp = spawn({"run", config().string(), "--quiet", "--threads", "2", "-o", jprobe.string()},
                         dir_->path / "probe-err", {{"ROASWEEP_FAULT=results_write:ENOSPC"}});
  int pst = 0;
  ::waitpid(pp, &pst, 0);
  const std::uintmax_t journal_size = fs::file_size(jprobe.string() + ".journal");
  const std::uintmax_t h5_size = fs::file_size(ref());
  const std::size_t page = 4096;
  const std::size_t journal_pages = (journal_size + page - 1) / page;
  struct Case {
    const char* name;
    std::size_t fs_bytes;   // tmpfs size
    const char* expected;   // which write fails
  };
  // Half the journal's pages: it fills up mid-run. The journal's pages + 2: it fits, the
  // results file (several pages) does not fit beside it.
  ASSERT_GT(h5_size, 3 * page) << "results file smaller than assumed; adjust the sizes";
  const std::size_t mid = std::max<std::size_t>(1, journal_pages / 2) * page;
  const std::size_t end = (journal_pages + 2) * page;
  std::printf("[full disk] journal %ju bytes, results file %ju bytes; tmpfs of %zu and %zu bytes\n",
              journal_size, h5_size, mid, end);
  for (const Case c : {Case{"journal fills the disk", mid, "journal write failed, run stopped"},
                       Case{"results file does not fit", end, "cannot write the results file"}}) {
    SCOPED_TRACE(c.name);
    TempDir t;
    const fs::path d = t.path / "small";
    fs::create_directory(d);
    ASSERT_TRUE(mount_small_tmpfs(d, c.fs_bytes)) << std::strerror(errno);
    Unmount um{d};
    const fs::path out = d / "full.h5";
    const pid_t pid = spawn({"run", config().string(), "--quiet", "--threads", "2", "-o", out.string()},
                            dir_->path / "full-err");
    int st = 0;
    ::waitpid(pid, &st, 0);
    const std::string err = slurp(dir_->path / "full-err");
    ASSERT_TRUE(WIFEXITED(st)) << err;
    EXPECT_EQ(WEXITSTATUS(st), 4) << err;
    EXPECT_NE(err.find(c.expected), std::string::npos) << err;
    EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out)) << "an incomplete results file is presented";
    for (const auto& e : fs::directory_iterator(d))
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    const JournalContents jc = read_journal(out.string() + ".journal");
    EXPECT_TRUE(jc.has_header);
    EXPECT_GT(jc.points.size(), 0u);
    // Space freed (the journal copied to a roomy disk): --resume completes the run there.
    const fs::path roomy = t.path / "roomy.h5";
    fs::copy_file(out.string() + ".journal", roomy.string() + ".journal");
    const CliResult r = run_cli(run_args(roomy, "--resume"), dir_->path / "full-err2");
    ASSERT_EQ(r.status, 0) << r.err;
    expect_equal_to_reference(roomy);
  }
}

}  // namespace
}  // namespace roasweep
