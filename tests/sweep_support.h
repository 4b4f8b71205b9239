// Helpers shared by the end-to-end tests of the CLI (tests/test_sweep_runs.cpp,
// tests/test_reliability_*.cpp): temp directories, running and spawning the CLI (with an
// environment for the child and an optional drop of root's file-permission override),
// waiting on the journal, reading a dataset. Two results files are compared by
// tests/results_diff.h.
#pragma once
#include "outputs/h5.h"
#include "outputs/journal.h"
#include "sweeps/run/runner.h"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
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

#include <linux/capability.h>

namespace roasweep::sweeptest {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "roasweep-test-XXXXXX").string();
    path = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::vector<std::string> files() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(path)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
};

struct CliResult {
  int status = -1;
  std::string err;
};

inline std::string quote(const std::string& s) { return "'" + s + "'"; }

// Runs the CLI with `args` (already quoted), stdout to /dev/null unless `out` is given.
inline CliResult run_cli(const std::string& args, const fs::path& errfile, std::string* out = nullptr) {
  const fs::path outfile = errfile.string() + ".out";
  const std::string cmd = quote(ROASWEEP_BINARY) + " " + args + " >" + quote(outfile.string()) +
                          " 2>" + quote(errfile.string());
  const int rc = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.err = slurp(errfile);
  if (out) *out = slurp(outfile);
  fs::remove(errfile);
  fs::remove(outfile);
  return r;
}

// The run of the sweep `config` with `threads` threads into `dir`/ref<threads>.h5, made when a
// test first asks for it (ctest runs each test in a process of its own, and most tests of a
// suite need one of the runs or none).
inline fs::path reference_run(const fs::path& dir, const fs::path& config, const std::string& threads) {
  const fs::path out = dir / ("ref" + threads + ".h5");
  if (!fs::exists(out)) {
    const CliResult r = run_cli("run " + quote(config.string()) + " --quiet --threads " + threads + " -o " +
                                    quote(out.string()),
                                dir / "err");
    EXPECT_EQ(r.status, 0) << "reference run --threads " << threads << ": " << r.err;
  }
  return out;
}

struct SpawnOptions {
  std::vector<std::string> env;   // NAME=VALUE added to the child's environment
  bool drop_dac_override = false; // as root: remove CAP_DAC_OVERRIDE/CAP_DAC_READ_SEARCH/CAP_FOWNER
                                  // from the bounding set, so that file modes apply to the child
};

// Whether a child can be made subject to file permissions (non-root, or root able to drop
// the override capabilities).
inline bool can_drop_dac_override() {
  if (::geteuid() != 0) return true;
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(::prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0) == 0 ? 0 : 1);
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) && WEXITSTATUS(st) == 0;
}

// Starts the CLI in the background; returns its pid.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& errfile, const SpawnOptions& so = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(errfile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    for (const std::string& e : so.env) ::putenv(const_cast<char*>(e.c_str()));
    if (so.drop_dac_override && ::geteuid() == 0)
      for (int cap : {CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER})
        if (::prctl(PR_CAPBSET_DROP, cap, 0, 0, 0) != 0) ::_exit(126);
    std::vector<char*> argv;
    std::string bin = ROASWEEP_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

inline std::size_t lines_in(const fs::path& p) {
  const std::string s = slurp(p);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

// Waits (polling the journal, not a clock) until it holds `lines` complete lines, then
// sends `sig`. Returns false if the run ended first.
inline bool signal_after(pid_t pid, const fs::path& journal, std::size_t lines, int sig, int* status) {
  for (long i = 0; i < 2000000; ++i) {
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) {
      *status = st;
      return false;
    }
    if (fs::exists(journal) && lines_in(journal) >= lines) break;
    ::usleep(1000);
  }
  ::kill(pid, sig);
  ::waitpid(pid, status, 0);
  return true;
}

inline std::vector<double> dataset(const fs::path& file, const std::string& name) {
  h5::Handle f = h5::open_file_read(file.string());
  return h5::read_numbers(f, name);
}

}  // namespace roasweep::sweeptest
