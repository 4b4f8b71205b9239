// Bad configs: a deterministic corpus of mutated sweep configs. Every one must
// either be accepted or rejected cleanly — an InputError whose message names the file and a
// line ("FILE:LINE: ..."), never another exception, a crash (the sanitizers run this too) or a
// hang — and a rejected config must leave no file behind.
//
// The corpus (kCorpusSize mutants, seed kSeed, a hand-written 64-bit LCG so that the corpus is
// the same on every platform and standard library) is built from three small valid configs
// by 1-3 mutations each: truncation at a random byte, type swaps of a value, huge / tiny /
// non-finite / overflowing numbers, unknown keys and sections, duplicate keys and sections,
// non-UTF-8 bytes (invalid lead/continuation bytes, overlong forms, surrogates), deleted and
// swapped lines, and random byte flips.
//
// Every mutant goes in-process through exactly the code of `roasweep run` up to the point
// where work would start: load_config + run_sweep with RunOptions::dry_run (models built for
// every point, output path and journal checks), in an empty directory, each case timed. A
// deterministic sample of the accepted mutants (kRunSample) is then really run through the
// CLI with a wall-clock bound, and must end 0 or 1 with a results file that `info` reads.
// Outcome counts are printed.
#include "engine/error.h"
#include "sweeps/schema/config.h"
#include "sweeps/run/runner.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "test_support.h"

namespace fs = std::filesystem;

namespace roasweep {
namespace {

constexpr std::uint64_t kSeed = 20261213;
constexpr int kCorpusSize = 2400;
constexpr int kRunSample = 24;           // accepted mutants really run through the CLI
constexpr double kCaseBoundS = 5.0;      // validation of one mutant (sanitizers included)
constexpr int kRunBoundS = 120;          // one real run of a sample mutant (sanitizers included)

// Small and cheap valid configs (fixed beta, coarse search, short horizon): the mutants that
// are accepted must also be cheap enough to run.
const std::vector<std::string> kBases = {
    R"(# corpus base 1: grid over a number axis and a text axis
[model]
name = "pm_levitation"
radius_mm = 0.5
magnet_scale = 1.0
[controller]
beta = 1e-6
settling_max_s = 1.0
settling_x0_mm = 0.1
[roa]
tol_mm = 0.5
scan_step_mm = 1.0
scan_max_mm = 4
check_interval = false
[simulation]
rtol = 1e-5
atol = 1e-8
horizon_s = 2
method = "auto"
max_steps = 20000
[sweep]
mode = "grid"
[[sweep.axis]]
key = "slew_rate_mm_per_s"
values = [60, 120]
[[sweep.axis]]
key = "medium"
values = ["vacuum", "soybean_oil"]
[output]
path = "corpus-out.h5"
)",
    R"(# corpus base 2: zip of a range and a beta axis
[model]
medium = "olive_oil"
[controller]
beta_min = 1e-8
beta_max = 1e-4
[roa]
tol_mm = 1.0
scan_step_mm = 2.0
scan_max_mm = 6
[simulation]
horizon_s = 1.5
max_steps = 10000
[sweep]
mode = "zip"
[[sweep.axis]]
key = "radius_mm"
start = 0.4
stop = 0.6
count = 2
spacing = "linear"
[[sweep.axis]]
key = "beta"
start = 1e-7
stop = 1e-6
count = 2
spacing = "log"
[output]
path = "corpus-out.h5"
)",
    R"(# corpus base 3: one point, viscosity given explicitly
[model]
viscosity_pa_s = 0.025
field_data = "data:magnet_axial_field.csv"
fit_order = 5
capture_distance_mm = 10
escape_distance_mm = 150
[controller]
beta = 3e-6
[roa]
tol_mm = 0.5
scan_step_mm = 1.5
scan_max_mm = 3
[simulation]
method = "bdf"
horizon_s = 1
[sweep]
[[sweep.axis]]
key = "magnet_scale"
values = [1.0]
[output]
path = "corpus-out.h5"
)"};

// 64-bit LCG (Knuth's MMIX constants), top bits used: identical everywhere.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return s >> 17;
  }
  std::size_t below(std::size_t n) { return n ? static_cast<std::size_t>(next() % n) : 0; }
  template <class T>
  const T& pick(const std::vector<T>& v) { return v[below(v.size())]; }
};

std::vector<std::string> split_lines(const std::string& t) {
  std::vector<std::string> v;
  std::istringstream is(t);
  for (std::string l; std::getline(is, l);) v.push_back(l);
  return v;
}

std::string join_lines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

// Lines of the form `key = value`.
std::vector<std::size_t> assignment_lines(const std::vector<std::string>& lines) {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i].find(" = ") != std::string::npos && lines[i][0] != '#') v.push_back(i);
  return v;
}

const std::vector<std::string> kOtherTypes = {
    "\"text\"", "\"\"", "42", "-7", "0.5", "true", "false", "[1, 2, 3]", "[]", "[\"a\", 1]",
    "{ a = 1 }", "1979-05-27T07:32:00Z", "07:32:00", "1979-05-27", "[[1], [2]]", "\"vacuum\"",
    "\"optimize\"", "\"log\"", "\"zip\"", "\"bdf\"", "\"data:media.csv\"", "\"/nonexistent/x.csv\""};

const std::vector<std::string> kExtremeNumbers = {
    "1e308", "-1e308", "1.7976931348623157e308", "1e-308", "5e-324", "-5e-324", "0", "-0.0",
    "0.0", "inf", "-inf", "nan", "+nan", "9223372036854775807", "-9223372036854775808",
    "99999999999999999999", "1e400", "1e-400", "1000000", "1000001", "10000000", "1e6", "1e-9",
    "1e-6", "1e-7", "0x7fffffff", "0o777", "0b1010", "1_000", "1e+", "--1", "0.", ".5", "1e9",
    "1000000000", "1000000001", "2", "1", "-1", "1e-12", "1e-20", "1e-21", "1e5", "100000.1"};

const std::vector<std::string> kBadBytes = {
    "\xff", "\xfe", "\xc3\x28", "\xa0\xa1", "\xe2\x28\xa1", "\xf0\x28\x8c\xbc", "\xc0\xaf",
    "\xe0\x80\xaf", "\xed\xa0\x80", "\xf8\x88\x80\x80\x80", std::string("\x00", 1), "\x01",
    "\x7f", "\xef\xbb\xbf", "\x80"};

const std::vector<std::string> kUnknown = {
    "bogus_key = 1", "radius = 0.5", "Radius_mm = 0.5", "slew_rate = 80", "beta_mode = 1",
    "[bogus]", "[model.extra]\nx = 1", "[[sweep.axis]]", "[[sweep.axis]]\nkey = \"nope\"\nvalues = [1]",
    "[[sweep.axis]]\nkey = \"radius_mm\"\nvalues = [0.5]", "[sweep.axis]", "axis = 3",
    "[[output]]", "name = \"no_such_model\"", "key = \"beta\"", "spacing = \"cubic\""};

std::string mutate_once(const std::string& text, Rng& rng) {
  auto lines = split_lines(text);
  const auto assigns = assignment_lines(lines);
  switch (rng.below(10)) {
    case 0: {  // truncation at a random byte
      return text.substr(0, rng.below(text.size() + 1));
    }
    case 1: {  // type swap
      if (assigns.empty()) break;
      std::string& l = lines[rng.pick(assigns)];
      l = l.substr(0, l.find(" = ") + 3) + rng.pick(kOtherTypes);
      return join_lines(lines);
    }
    case 2: {  // huge / tiny / odd numbers, as the value or as an array element
      if (assigns.empty()) break;
      std::string& l = lines[rng.pick(assigns)];
      const std::string v = rng.pick(kExtremeNumbers);
      l = l.substr(0, l.find(" = ") + 3) + (rng.below(4) == 0 ? "[" + v + ", " + v + "]" : v);
      return join_lines(lines);
    }
    case 3: {  // unknown key or section, anywhere
      lines.insert(lines.begin() + static_cast<long>(rng.below(lines.size() + 1)), rng.pick(kUnknown));
      return join_lines(lines);
    }
    case 4: {  // duplicate a line (a key: TOML error; a section header: redefinition)
      if (lines.empty()) break;
      const std::size_t i = rng.below(lines.size());
      const std::string l = lines[i];
      lines.insert(lines.begin() + static_cast<long>(std::min(lines.size(), i + 1 + rng.below(3))), l);
      return join_lines(lines);
    }
    case 5: {  // non-UTF-8 (or control) bytes at a random position
      std::string t = text;
      t.insert(rng.below(t.size() + 1), rng.pick(kBadBytes));
      return t;
    }
    case 6: {  // non-UTF-8 bytes inside a string value
      std::vector<std::size_t> quoted;
      for (std::size_t i = 0; i < lines.size(); ++i)
        if (lines[i].find('"') != std::string::npos) quoted.push_back(i);
      if (quoted.empty()) break;
      std::string& l = lines[rng.pick(quoted)];
      l.insert(l.find('"') + 1, rng.pick(kBadBytes));
      return join_lines(lines);
    }
    case 7: {  // delete a line
      if (lines.empty()) break;
      lines.erase(lines.begin() + static_cast<long>(rng.below(lines.size())));
      return join_lines(lines);
    }
    case 8: {  // swap two lines (moves keys between sections)
      if (lines.size() < 2) break;
      std::swap(lines[rng.below(lines.size())], lines[rng.below(lines.size())]);
      return join_lines(lines);
    }
    default: {  // flip a random byte
      if (text.empty()) break;
      std::string t = text;
      t[rng.below(t.size())] = static_cast<char>(rng.below(256));
      return t;
    }
  }
  return text + "\n# unmutated tail\n";
}

std::vector<std::string> make_corpus() {
  Rng rng{kSeed};
  std::vector<std::string> corpus;
  corpus.reserve(kCorpusSize);
  for (int i = 0; i < kCorpusSize; ++i) {
    std::string t = kBases[static_cast<std::size_t>(i) % kBases.size()];
    const std::size_t n = 1 + rng.below(3);
    for (std::size_t k = 0; k < n; ++k) t = mutate_once(t, rng);
    corpus.push_back(std::move(t));
  }
  return corpus;
}

std::vector<std::string> dir_files(const fs::path& d) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(d)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

// Runs in a fresh temporary directory (the configs name relative output paths).
class ConfigCorpus : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "roasweep-corpus-XXXXXX").string();
    dir_ = ::mkdtemp(tmpl.data());
    old_ = fs::current_path();
    fs::current_path(dir_);
  }
  void TearDown() override {
    fs::current_path(old_);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_, old_;
};

TEST_F(ConfigCorpus, BasesAreValid) {
  for (std::size_t b = 0; b < kBases.size(); ++b) {
    std::ofstream("base.toml", std::ios::binary) << kBases[b];
    RunOptions opt;
    opt.dry_run = true;
    opt.quiet = true;
    std::ostringstream log;
    EXPECT_NO_THROW(run_sweep(load_config("base.toml"), opt, log)) << "base " << b;
  }
}

TEST_F(ConfigCorpus, EveryMutantIsAcceptedOrRejectedCleanlyAndRejectsLeaveNoFile) {
  const auto corpus = make_corpus();
  ASSERT_GE(corpus.size(), 2000u);
  // Deterministic: the same seed gives the same corpus.
  EXPECT_EQ(make_corpus()[1234], corpus[1234]);
  int accepted = 0, rejected = 0, unchanged = 0;
  std::vector<std::size_t> accepted_ids;
  double slowest = 0;
  std::size_t slowest_id = 0;
  std::map<std::string, int> reasons;  // coarse classes of the rejection messages
  for (std::size_t i = 0; i < corpus.size(); ++i) {
    for (const auto& b : kBases) unchanged += corpus[i] == b;
    const std::string name = "case.toml";
    std::ofstream(name, std::ios::binary) << corpus[i];
    RunOptions opt;
    opt.dry_run = true;
    opt.quiet = true;
    std::ostringstream log;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const SweepConfig cfg = load_config(name);
      const int rc = run_sweep(cfg, opt, log);
      EXPECT_EQ(rc, 0) << "case " << i;
      ++accepted;
      accepted_ids.push_back(i);
    } catch (const InputError& e) {
      ++rejected;
      const std::string m = e.what();
      // "case.toml:LINE: ..." (or "case.toml: ..." for whole-file problems such as a missing
      // [sweep]); model errors name the config line too.
      EXPECT_EQ(m.rfind(name + ":", 0), 0u) << "case " << i << ": message does not name the file: " << m;
      EXPECT_TRUE(std::none_of(m.begin(), m.end(), [](char ch) {
        return static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f;
      })) << "case " << i << ": not one printable line: " << m;
      // Coarse class for the summary: the section (or "TOML syntax error") the message names.
      const auto colon = m.find(": ", name.size() + 1);
      std::string cls = colon == std::string::npos ? m : m.substr(colon + 2);
      cls = cls.substr(0, std::min(cls.find_first_of(" :"), std::size_t{24}));
      if (cls == "TOML") cls = "TOML syntax error";
      ++reasons[cls];
    } catch (const std::exception& e) {
      ADD_FAILURE() << "case " << i << ": not a clean rejection (" << typeid(e).name() << "): " << e.what()
                    << "\n--- config ---\n" << corpus[i];
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (dt > slowest) {
      slowest = dt;
      slowest_id = i;
    }
    EXPECT_LT(dt, kCaseBoundS) << "case " << i << " took " << dt << " s to validate:\n" << corpus[i];
    // Nothing but the config: neither a rejected nor a dry-run config writes anything.
    EXPECT_EQ(dir_files(dir_), std::vector<std::string>{name}) << "case " << i << " left a file";
    for (const auto& f : dir_files(dir_))
      if (f != name) fs::remove_all(dir_ / f);
  }
  std::printf("[corpus] %zu mutants (seed %llu): %d accepted, %d rejected cleanly, %d identical to a base; "
              "slowest validation %.3f s (case %zu)\n",
              corpus.size(), static_cast<unsigned long long>(kSeed), accepted, rejected, unchanged, slowest,
              slowest_id);
  int other = 0;
  for (const auto& [cls, k] : reasons)
    if (k >= 10) std::printf("[corpus]   %5d rejected at %s\n", k, cls.c_str());
    else other += k;
  std::printf("[corpus]   %5d rejected elsewhere (classes of < 10 cases)\n", other);
  EXPECT_EQ(accepted + rejected, static_cast<int>(corpus.size()));
  // The mutations must mostly break the configs, and some must survive (else they test nothing).
  EXPECT_GT(rejected, static_cast<int>(corpus.size()) / 2);
  EXPECT_GT(accepted, kRunSample);

  // A deterministic sample of accepted mutants, really run through the CLI, bounded in time.
  const std::size_t stride = std::max<std::size_t>(1, accepted_ids.size() / kRunSample);
  int ran = 0, ok = 0, with_failures = 0;
  double longest = 0;
  for (std::size_t k = 0; k < accepted_ids.size() && ran < kRunSample; k += stride, ++ran) {
    const std::size_t i = accepted_ids[k];
    for (const auto& f : dir_files(dir_)) fs::remove_all(dir_ / f);
    std::ofstream("run.toml", std::ios::binary) << corpus[i];
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = testing::run_command("timeout -s KILL " + std::to_string(kRunBoundS) + " " +
                                        testing::roasweep_cmd("run run.toml --quiet --threads 1 -o run.h5"));
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    longest = std::max(longest, dt);
    ASSERT_TRUE(r.status == 0 || r.status == 1)
        << "accepted case " << i << " ended with status " << r.status << " after " << dt << " s: " << r.err
        << "\n--- config ---\n" << corpus[i];
    ok += r.status == 0;
    with_failures += r.status == 1;
    const auto info = testing::run_command(testing::roasweep_cmd("info run.h5"));
    EXPECT_EQ(info.status, 0) << "case " << i << ": " << info.err;
    EXPECT_EQ(dir_files(dir_), (std::vector<std::string>{"run.h5", "run.toml"})) << "case " << i;
  }
  std::printf("[corpus] %d accepted mutants run: %d exit 0, %d exit 1 (failures recorded); longest %.2f s\n",
              ran, ok, with_failures, longest);
}

}  // namespace
}  // namespace roasweep
