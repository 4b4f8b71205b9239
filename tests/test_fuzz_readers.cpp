// Every reader of HDF5 files survives arbitrary bytes (docs/failures.md, "Damaged files"):
// `info`, `regress` and `merge` on mutated copies of real files (bit flips, byte
// overwrites, truncations, splices of the file into itself or with another file) exit 0, 1
// or 2 — never by a signal, never hanging. The mutations are pseudo-random with a fixed
// seed, so a failure is reproducible (the case number and the mutant are kept in the message
// and in the failure folder). ROASWEEP_FUZZ_CASES sets the cases per reader (default 1000; the ctest
// presets run 300 in Release and 200 under the sanitizers, CMakePresets.json).
// Each case is the whole command line, cli::run_program (what main() calls), run in a forked
// child of this test, ten consecutive cases to a child (kBatch), each case's status sent to
// this test: the same code path as the roasweep binary from the parsing of argv on, without
// starting a process per case (the binary itself is run by the other CLI tests). Some mutants
// make the HDF5 library loop: the readers stop their checking child after
// ROASWEEP_READ_TIME_LIMIT_S (set to 1 s here, 2 s under the sanitizers, kReadLimitS; 30 s + 2 s/MiB by default) and exit 2.
#include "sweep_support.h"
#include "sweeps/cli/program.h"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <random>

namespace roasweep::sweeptest {
namespace {

std::string mutate(const std::string& a, const std::string& other, std::mt19937_64& rng) {
  std::string m = a;
  auto pick = [&](std::size_t n) { return n ? static_cast<std::size_t>(rng() % n) : 0; };
  switch (rng() % 6) {
    case 0: {  // 1 to 8 bit flips
      const int flips = 1 + static_cast<int>(rng() % 8);
      for (int i = 0; i < flips; ++i) m[pick(m.size())] ^= static_cast<char>(1u << (rng() % 8));
      break;
    }
    case 1: {  // a few bytes overwritten with 0x00, 0xff or random values
      const int n = 1 + static_cast<int>(rng() % 16);
      const std::size_t at = pick(m.size());
      for (int i = 0; i < n && at + i < m.size(); ++i) {
        const int kind = static_cast<int>(rng() % 3);
        m[at + i] = kind == 0 ? '\0' : kind == 1 ? '\xff' : static_cast<char>(rng());
      }
      break;
    }
    case 2:  // truncation
      m.resize(pick(m.size()));
      break;
    case 3: {  // a block of the file copied over another place of it
      const std::size_t len = 1 + pick(256);
      const std::size_t from = pick(m.size()), to = pick(m.size());
      for (std::size_t i = 0; i < len && from + i < a.size() && to + i < m.size(); ++i) m[to + i] = a[from + i];
      break;
    }
    case 4: {  // spliced with another file: this one's head, the other's tail
      const std::size_t cut = pick(std::min(m.size(), other.size()));
      m = a.substr(0, cut) + other.substr(cut);
      break;
    }
    default: {  // a 64-bit field (an address or size) set to a large or small value
      const std::size_t at = pick(m.size() > 8 ? m.size() - 8 : 1);
      const std::uint64_t v = rng() % 2 ? ~std::uint64_t{0} - (rng() % 4096) : rng() % 65536;
      for (int i = 0; i < 8 && at + i < m.size(); ++i) m[at + i] = static_cast<char>(v >> (8 * i));
      break;
    }
  }
  return m;
}

// One case: its number, its mutant file and its command line.
struct Case {
  int number = 0;
  std::string file;
  std::vector<std::string> args;
};

// kBatch consecutive cases run one after another in one forked child of this test, each the
// whole command line (cli::run_program, what main() calls) with its status sent to the parent
// through a pipe, so that a case's exit status is still checked case by case; the child then
// ends by std::exit, whose at-exit handlers (LeakSanitizer's check among them) run as in the
// binary, once for the batch. The fork, the at-exit handlers and the leak check (which scans
// the instrumented executable's 30 MB of writable data) are most of an `info` case under the
// sanitizers when paid per case.
constexpr std::size_t kBatch = 10;

struct Batch {
  pid_t pid = -1;
  int fd = -1;  // the read end of the pipe of statuses
  std::vector<Case> cases;
  std::size_t done = 0;  // statuses received
  std::string bytes;     // of a status not received whole yet
  std::chrono::steady_clock::time_point since;  // start of case `done`
};

// The child of a batch: each case's output discarded, its status written to `fd`; stderr is
// given back before the exit so that a sanitizer's report at exit is seen.
[[noreturn]] void run_batch(std::vector<Case> cases, int fd) {
  const int keep_err = ::dup(STDERR_FILENO);
  const int null = ::open("/dev/null", O_WRONLY);
  if (keep_err < 0 || null < 0 || ::dup2(null, STDOUT_FILENO) < 0 || ::dup2(null, STDERR_FILENO) < 0) ::_exit(125);
  for (Case& c : cases) {
    std::vector<std::string> args = c.args;
    args.insert(args.begin(), ROASWEEP_BINARY);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int code = cli::run_program(static_cast<int>(args.size()), argv.data());
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    if (::write(fd, &code, sizeof code) != static_cast<ssize_t>(sizeof code)) ::_exit(125);
  }
  ::dup2(keep_err, STDERR_FILENO);
  std::exit(0);
}

// Starts the batch's child; false when pipe or fork fails (EAGAIN: the machine's process limit).
bool start_batch(Batch& b) {
  int p[2];
  if (::pipe(p) != 0) return false;
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(p[0]);
    run_batch(b.cases, p[1]);
  }
  ::close(p[1]);
  if (pid < 0) {
    ::close(p[0]);
    return false;
  }
  ::fcntl(p[0], F_SETFL, O_NONBLOCK);
  b.pid = pid;
  b.fd = p[0];
  b.since = std::chrono::steady_clock::now();
  return true;
}

// The read time limit the cases are given (ROASWEEP_READ_TIME_LIMIT_S): long enough for a
// clean read of these small files (at most 0.47 s measured in Release under a load of 8;
// under the sanitizers 0.5 s stopped 57 of 600 cases, 2 s 8), short enough that the mutants
// on which HDF5 loops (about 1 in 80) do not dominate the test's time.
#if defined(__SANITIZE_ADDRESS__)
constexpr double kReadLimitS = 2.0;
#else
constexpr double kReadLimitS = 1.0;
#endif

struct Tally {
  std::string name;
  fs::path dir;
  std::map<int, int> seen;
  std::vector<std::string>& failures;
  int& at_limit;

  // Case c ended with `code` (-SIG for a signal) after `s` seconds.
  void record(const Case& c, int code, double s) {
    ++seen[code];
    if (s > kReadLimitS) ++at_limit;
    if (code < 0 || code > 2) {
      const fs::path keep = dir / ("failed_" + name + "_" + std::to_string(c.number) + ".h5");
      fs::copy_file(c.file, keep, fs::copy_options::overwrite_existing);
      failures.push_back(name + " case " + std::to_string(c.number) + ": exit " + std::to_string(code) +
                         " (mutant kept as " + keep.string() + ")");
    }
    fs::remove(c.file);
  }
};

// Reads the statuses the batch's child has sent so far.
void receive(Batch& b, Tally& t) {
  char buf[256];
  for (;;) {
    const ssize_t n = ::read(b.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    b.bytes.append(buf, static_cast<std::size_t>(n));
    while (b.bytes.size() >= sizeof(int) && b.done < b.cases.size()) {
      int code = 0;
      std::memcpy(&code, b.bytes.data(), sizeof code);
      b.bytes.erase(0, sizeof code);
      const auto now = std::chrono::steady_clock::now();
      t.record(b.cases[b.done++], code, std::chrono::duration<double>(now - b.since).count());
      b.since = now;
    }
  }
}

// The batch's child has ended with wait status `st`: a child ended before its last case ran
// was ended by case `done` (its status or signal is that case's); the cases after it go back
// to `pending`. A child ended otherwise than by std::exit(0) after its cases failed at exit
// (LeakSanitizer reports a leak there).
void finish(Batch& b, int st, Tally& t, std::vector<Case>& pending) {
  receive(b, t);
  ::close(b.fd);
  const int code = WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
  if (b.done < b.cases.size()) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - b.since).count();
    t.record(b.cases[b.done], code, s);
    pending.insert(pending.begin(), b.cases.begin() + static_cast<long>(b.done) + 1, b.cases.end());
  } else if (code != 0) {
    t.failures.push_back(t.name + " cases " + std::to_string(b.cases.front().number) + " to " +
                         std::to_string(b.cases.back().number) + ": the child's exit after them: status " +
                         std::to_string(code) + " (a sanitizer's report at exit is printed above)");
  }
}

// Runs `count` cases of `args(file)`, two batches at a time; returns exit-status counts, with
// -SIG for a signal and -1000 for a case killed after 30 s. `at_limit` counts the cases that
// took longer than kReadLimitS (their reader was stopped by the limit).
std::map<int, int> fuzz(const std::string& name, const std::string& seed_file, const std::string& other_file,
                        int count, const std::function<std::vector<std::string>(const std::string&)>& args,
                        const fs::path& dir, std::vector<std::string>& failures, int& at_limit) {
  const std::string a = slurp(seed_file), b = slurp(other_file);
  std::mt19937_64 rng(std::hash<std::string>{}(name));
  Tally tally{name, dir, {}, failures, at_limit};
  std::vector<Case> pending;
  for (int k = 0; k < count; ++k) {
    Case c{k, (dir / (name + "_" + std::to_string(k) + ".h5")).string(), {}};
    c.args = args(c.file);
    pending.push_back(std::move(c));
  }
  int written = 0;  // the mutants are made in case order, a batch's before it starts
  std::vector<Batch> running;
  const std::size_t slots = 2;
  while (!pending.empty() || !running.empty()) {
    while (!pending.empty() && running.size() < slots) {
      Batch bt;
      const std::size_t n = std::min(kBatch, pending.size());
      bt.cases.assign(pending.begin(), pending.begin() + static_cast<long>(n));
      pending.erase(pending.begin(), pending.begin() + static_cast<long>(n));
      for (const Case& c : bt.cases)
        if (c.number == written) {
          write(c.file, mutate(a, b, rng));
          ++written;
        }
      bool started = false;
      for (int attempt = 0; attempt < 100 && !started; ++attempt) {
        started = start_batch(bt);
        if (!started) ::usleep(20000);
      }
      if (!started) {
        failures.push_back(name + ": fork failed: " + std::strerror(errno));
        for (Batch& r : running) {
          ::kill(r.pid, SIGKILL);
          ::waitpid(r.pid, nullptr, 0);
          ::close(r.fd);
        }
        return tally.seen;
      }
      running.push_back(std::move(bt));
    }
    for (std::size_t i = 0; i < running.size();) {
      Batch& r = running[i];
      receive(r, tally);
      int st = 0;
      const pid_t w = ::waitpid(r.pid, &st, WNOHANG);
      if (w == 0 && std::chrono::steady_clock::now() - r.since > std::chrono::seconds(30)) {
        ::kill(r.pid, SIGKILL);
        ::waitpid(r.pid, &st, 0);
        receive(r, tally);
        ::close(r.fd);
        if (r.done < r.cases.size()) {
          ++tally.seen[-1000];
          failures.push_back(name + " case " + std::to_string(r.cases[r.done].number) + ": hung (killed after 30 s)");
          pending.insert(pending.begin(), r.cases.begin() + static_cast<long>(r.done) + 1, r.cases.end());
        }
        running.erase(running.begin() + static_cast<long>(i));
        continue;
      }
      if (w == 0) {
        ++i;
        continue;
      }
      finish(r, st, tally, pending);
      running.erase(running.begin() + static_cast<long>(i));
    }
    ::usleep(500);
  }
  return tally.seen;
}

std::string counts(const std::map<int, int>& m) {
  std::string s;
  for (const auto& [code, n] : m) s += (s.empty() ? "" : ", ") + std::string("exit ") + std::to_string(code) + ": " + std::to_string(n);
  return s;
}

int cases() {
  const char* e = std::getenv("ROASWEEP_FUZZ_CASES");
  return e && std::atoi(e) > 0 ? std::atoi(e) : 1000;
}

TEST(FuzzReaders, EveryMutantExitsZeroOneOrTwo) {
  TempDir t;
  const fs::path src(ROASWEEP_SOURCE_DIR);
  const std::string results = (src / "tests/baselines/ctest_small.h5").string();
  const std::string shard0 = (src / "tests/fixtures/v1_small_shard0of2.h5").string();
  const std::string shard1 = (src / "tests/fixtures/v1_small_shard1of2.h5").string();
  // A region file of a small slice (rays and a grid would be the same layers of HDF5).
  const std::string region = (t.path / "region.h5").string();
  const CliResult made = run_cli("slice --beta 1e-6 --rays 4 --scan-max-mm 2 --tol-mm 0.05 -o " + quote(region),
                                 t.path / "slice.err");
  ASSERT_EQ(made.status, 0) << made.err;
  const std::string out = (t.path / "merged.h5").string();
  std::vector<std::string> failures;
  ::setenv("ROASWEEP_READ_TIME_LIMIT_S", std::to_string(kReadLimitS).c_str(), 1);
  int at_limit = 0;
  const int n = cases();
  const auto t0 = std::chrono::steady_clock::now();
  const auto info_results = fuzz("info_results", results, region, n / 2, [](const std::string& f) {
    return std::vector<std::string>{"info", f};
  }, t.path, failures, at_limit);
  const auto info_region = fuzz("info_region", region, results, n - n / 2, [](const std::string& f) {
    return std::vector<std::string>{"info", f};
  }, t.path, failures, at_limit);
  const auto regress = fuzz("regress", results, region, n, [&](const std::string& f) {
    return std::vector<std::string>{"regress", results, f};
  }, t.path, failures, at_limit);
  const auto merge = fuzz("merge", shard0, shard1, n, [&](const std::string& f) {
    return std::vector<std::string>{"merge", out, f, shard1, "--force", "--quiet"};
  }, t.path, failures, at_limit);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "info (results file): " << counts(info_results) << "\ninfo (region file): " << counts(info_region)
            << "\nregress: " << counts(regress) << "\nmerge: " << counts(merge) << "\n"
            << 3 * n << " cases in " << s << " s, " << at_limit << " of them stopped by the " << kReadLimitS
            << " s read time limit\n";
  for (const std::string& f : failures) ADD_FAILURE() << f;
  // The mutants must reach the readers' checks, not only fail to open: some read cleanly.
  EXPECT_GT(info_results.count(0) ? info_results.at(0) : 0, 0);
  EXPECT_GT(regress.count(2) ? regress.at(2) : 0, 0);
}

}  // namespace
}  // namespace roasweep::sweeptest
