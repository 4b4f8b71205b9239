// Every reader of HDF5 files survives arbitrary bytes (docs/failures.md, "Damaged files"):
// `info`, `regress` and `merge` on mutated copies of real files (bit flips, byte
// overwrites, truncations, splices of the file into itself or with another file) exit 0, 1
// or 2 — never by a signal, never hanging. The mutations are pseudo-random with a fixed
// seed, so a failure is reproducible (the case number and the mutant are kept in the message
// and in the failure folder). ROASWEEP_FUZZ_CASES sets the cases per reader (default 1000; the ctest
// presets run 300 in Release and 200 under the sanitizers, CMakePresets.json).
// Each case is the whole command line, cli::run_program (what main() calls), run in a forked
// child of this test that exits with its status: the same code path as the roasweep binary
// from the parsing of argv on, without starting a process per case (which is most of a
// case's time, 0.65 of 0.85 s under the sanitizers; the binary itself is run by the other
// CLI tests). Some mutants make the HDF5 library loop: the readers stop their checking child
// after ROASWEEP_READ_TIME_LIMIT_S (set to 2 s here, kReadLimitS; 30 s + 2 s/MiB by default) and exit 2.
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

struct Case {
  pid_t pid = -1;
  std::chrono::steady_clock::time_point start;
  int number = 0;
  std::string file;
};

// Starts `roasweep ARGS` in a forked child, its output discarded; the child exits with
// run_program's status (std::exit: at-exit handlers such as LeakSanitizer's run as in the
// binary). -1 when fork fails.
pid_t start_case(std::vector<std::string> args) {
  args.insert(args.begin(), ROASWEEP_BINARY);
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null < 0 || ::dup2(null, STDOUT_FILENO) < 0 || ::dup2(null, STDERR_FILENO) < 0) ::_exit(125);
    std::exit(cli::run_program(static_cast<int>(args.size()), argv.data()));
  }
  return pid;
}

// The read time limit the cases are given (ROASWEEP_READ_TIME_LIMIT_S).
constexpr double kReadLimitS = 2.0;

// Runs `count` cases of `args(file)` two at a time; returns exit-status counts, with -SIG for
// a signal and -1000 for a case killed after 30 s. `at_limit` counts the cases that took
// longer than kReadLimitS (their reader was stopped by the limit).
std::map<int, int> fuzz(const std::string& name, const std::string& seed_file, const std::string& other_file,
                        int count, const std::function<std::vector<std::string>(const std::string&)>& args,
                        const fs::path& dir, std::vector<std::string>& failures, int& at_limit) {
  const std::string a = slurp(seed_file), b = slurp(other_file);
  std::mt19937_64 rng(std::hash<std::string>{}(name));
  std::map<int, int> seen;
  std::vector<Case> running;
  int next = 0;
  const int slots = 2;
  while (next < count || !running.empty()) {
    while (next < count && static_cast<int>(running.size()) < slots) {
      Case c;
      c.number = next++;
      c.file = (dir / (name + "_" + std::to_string(c.number % (slots * 2)) + ".h5")).string();
      write(c.file, mutate(a, b, rng));
      for (int attempt = 0; attempt < 100 && c.pid < 0; ++attempt) {  // EAGAIN: the machine's process limit
        c.pid = start_case(args(c.file));
        if (c.pid < 0) ::usleep(20000);
      }
      if (c.pid < 0) {
        failures.push_back(name + ": fork failed: " + std::strerror(errno));
        return seen;
      }
      c.start = std::chrono::steady_clock::now();
      running.push_back(c);
    }
    for (std::size_t i = 0; i < running.size();) {
      int st = 0;
      const pid_t r = ::waitpid(running[i].pid, &st, WNOHANG);
      if (r == 0) {
        if (std::chrono::steady_clock::now() - running[i].start > std::chrono::seconds(30)) {
          ::kill(running[i].pid, SIGKILL);
          ::waitpid(running[i].pid, &st, 0);
          ++seen[-1000];
          failures.push_back(name + " case " + std::to_string(running[i].number) + ": hung (killed after 30 s)");
          running.erase(running.begin() + static_cast<long>(i));
          continue;
        }
        ++i;
        continue;
      }
      const int code = WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
      ++seen[code];
      if (std::chrono::steady_clock::now() - running[i].start > std::chrono::duration<double>(kReadLimitS)) ++at_limit;
      if (code < 0 || code > 2) {
        const fs::path keep = dir / ("failed_" + name + "_" + std::to_string(running[i].number) + ".h5");
        fs::copy_file(running[i].file, keep, fs::copy_options::overwrite_existing);
        failures.push_back(name + " case " + std::to_string(running[i].number) + ": exit " + std::to_string(code) +
                           " (mutant kept as " + keep.string() + ")");
      }
      running.erase(running.begin() + static_cast<long>(i));
    }
    ::usleep(500);
  }
  return seen;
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
