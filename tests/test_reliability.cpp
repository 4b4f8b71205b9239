// End to end through the CLI binary: solver faults recorded per point with CVODE's
// message, SIGKILL at many moments of one run + --resume, and output faults (directory
// removed, renamed or read-only mid-run, a full disk on a small tmpfs, injected write
// failures) — each ending with a clear error, the finished work kept and nothing incomplete
// presented as a results file.
//
// Expected values: the reference is the uninterrupted run of the same config (bitwise equal
// outside kVolatileRootAttrs / kVolatileDatasets, as in tests/test_sweep_runs.cpp). Kill
// moments come from a fixed-seed LCG, triggered by journal contents plus a random delay, not
// by absolute clocks. The full-disk test needs mount(2) (root in a container that allows it);
// elsewhere it is skipped and the injected ENOSPC tests (outputs/fault.h) cover the same code.
#include "results_diff.h"
#include "sweep_support.h"

#include <sys/mount.h>
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <utility>

namespace roasweep {
namespace {

using namespace sweeptest;

// 40 points, fixed beta, coarse tolerance: ~0.05 s of CPU each (as tests/test_sweep_runs.cpp).
// The shared small sweep (40 points, fixed beta, coarse tolerance).
const std::string kSweep = slurp(std::string(ROASWEEP_SOURCE_DIR) + "/tests/fixtures/small_sweep.toml");
constexpr std::size_t kPoints = 40;

class Reliability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    write(config(), kSweep);
    const CliResult r = run_cli("run " + quote(config().string()) + " --quiet --threads 2 -o " + quote(ref().string()),
                                dir_->path / "err");
    if (r.status != 0) setup_error_ = "reference run: exit " + std::to_string(r.status) + ": " + r.err;
  }
  // A failure of the shared setup fails every test of the suite (an ASSERT in
  // SetUpTestSuite would make gtest skip them, and ctest would count them as skipped).
  void SetUp() override { ASSERT_TRUE(setup_error_.empty()) << "suite setup failed: " << setup_error_; }
  static inline std::string setup_error_;
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path config() { return dir_->path / "sweep.toml"; }
  static fs::path ref() { return dir_->path / "ref.h5"; }
  static std::string run_args(const fs::path& out, const std::string& extra = "") {
    return "run " + quote(config().string()) + " --quiet --threads 2 -o " + quote(out.string()) + " " + extra;
  }
  static void expect_equal_to_reference(const fs::path& out) {
    const auto d = differences(ref(), out);
    EXPECT_TRUE(d.empty()) << d.size() << " differences, first: " << d.front();
  }
  static TempDir* dir_;
};
TempDir* Reliability::dir_ = nullptr;

bool has_partial_files(const TempDir& t) {
  for (const auto& f : t.files())
    if (f.find(".tmp-") != std::string::npos || f.find(".rewrite") != std::string::npos) return true;
  return false;
}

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

// A tmpfs of `bytes` at `dir`; false if mounting is not allowed here.
bool mount_small_tmpfs(const fs::path& dir, std::size_t bytes) {
  const std::string opts = "size=" + std::to_string(bytes) + ",mode=0755";
  return ::mount("tmpfs", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, opts.c_str()) == 0;
}

struct Unmount {
  fs::path dir;
  ~Unmount() { ::umount2(dir.c_str(), MNT_DETACH); }
};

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
