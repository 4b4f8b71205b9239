// Hostile paths and inputs (docs/failures.md, "Output paths", "Hostile input"): an output
// never replaces anything but a regular file the user named, never a file the run reads;
// output failures are exit 4 with nothing partial left; data files must be regular and
// bounded; messages stay one printable line; numbers are decimal. Device nodes are made
// with mknod in a temporary folder (the suite runs as root), never the machine's /dev.
#include "sweep_support.h"
#include "sweeps/run/data_files.h"

#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <chrono>

namespace roasweep::sweeptest {
namespace {

// A small sweep that ends with a status flag (exit 1): scan_max below the boundary, so
// both sides are scan-limited lower bounds.
const std::string kFlaggedSweep = R"([model]
radius_mm = 0.5
[controller]
beta = 1e-6
[roa]
tol_mm = 0.05
scan_step_mm = 0.25
scan_max_mm = 0.5
)";
const std::string kOneAxis = "[sweep]\nmode = \"grid\"\n[[sweep.axis]]\nkey = \"slew_rate_mm_per_s\"\nvalues = [81.62]\n";

const std::string kSlice = "slice --beta 1e-6 --rays 4 --scan-max-mm 2 --tol-mm 0.05 ";

struct Hostile : ::testing::Test {
  TempDir t;
  fs::path err() const { return t.path / "stderr.txt"; }
  CliResult cli(const std::string& args, std::string* out = nullptr) { return run_cli(args, err(), out); }
  fs::path node(const std::string& name, mode_t kind, int major_, int minor_) {
    const fs::path p = t.path / name;
    EXPECT_EQ(::mknod(p.c_str(), kind | 0666, makedev(major_, minor_)), 0) << std::strerror(errno);
    return p;
  }
  fs::path fifo(const std::string& name) {
    const fs::path p = t.path / name;
    EXPECT_EQ(::mkfifo(p.c_str(), 0666), 0);
    return p;
  }
  static bool is_char_device(const fs::path& p) {
    struct stat st {};
    return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
  }
  static bool is_fifo(const fs::path& p) {
    struct stat st {};
    return ::lstat(p.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
  }
  bool no_temporaries() const {
    for (const std::string& f : t.files())
      if (f.find(".tmp-") != std::string::npos) return false;
    return true;
  }
};

TEST_F(Hostile, ForceNeverReplacesDevicesFifosOrDirectories) {
  const fs::path null = node("nullnode", S_IFCHR, 1, 3);  // /dev/null's numbers
  const fs::path full = node("fullnode", S_IFCHR, 1, 7);  // /dev/full's
  const fs::path pipe = fifo("fifo");
  for (const fs::path& p : {null, full, pipe}) {
    const CliResult r = cli(kSlice + "-o " + quote(p.string()) + " --force");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("only a regular file is ever replaced"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(is_char_device(null));
  EXPECT_TRUE(is_char_device(full));
  EXPECT_TRUE(is_fifo(pipe));
  // run and simulate take the same checks.
  write(t.path / "s.toml", kFlaggedSweep + kOneAxis);
  CliResult r = cli("run " + quote((t.path / "s.toml").string()) + " -o " + quote(pipe.string()) + " --force --quiet");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(is_fifo(pipe));
  r = cli("simulate --beta 1e-6 --x0 1 --out " + quote(null.string()) + " --force");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(is_char_device(null));
  // A symbolic link to a device is refused too.
  fs::create_symlink(null, t.path / "link");
  r = cli(kSlice + "-o " + quote((t.path / "link").string()) + " --force");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(is_char_device(null));
}

TEST_F(Hostile, OutputsNeverReplaceTheRunsInputs) {
  const std::string field = slurp(fs::path(ROASWEEP_SOURCE_DIR) / "data/magnet_axial_field.csv");
  write(t.path / "field.csv", field);
  fs::create_directory(t.path / "sub");
  fs::create_symlink(t.path / "field.csv", t.path / "field_link.csv");
  fs::create_hard_link(t.path / "field.csv", t.path / "field_hard.csv");
  write(t.path / "s.toml", kFlaggedSweep + "[model]\n");  // replaced below
  write(t.path / "s.toml", "[model]\nradius_mm = 0.5\nfield_data = \"field.csv\"\n[controller]\nbeta = 1e-6\n"
                           "[roa]\ntol_mm = 0.05\nscan_step_mm = 0.25\nscan_max_mm = 0.5\n" + kOneAxis);
  const std::string cfg = quote((t.path / "s.toml").string());
  for (const std::string& out : {std::string("field.csv"), std::string("field_link.csv"), std::string("field_hard.csv"),
                                 std::string("sub/../field.csv")}) {
    const CliResult r = cli("run " + cfg + " -o " + quote((t.path / out).string()) + " --force --quiet");
    EXPECT_EQ(r.status, 2) << out << ": " << r.err;
    EXPECT_NE(r.err.find("a data file the run reads"), std::string::npos) << r.err;
    const CliResult s = cli(kSlice + "--field-data " + quote((t.path / "field.csv").string()) + " -o " +
                            quote((t.path / out).string()) + " --force");
    EXPECT_EQ(s.status, 2) << out << ": " << s.err;
  }
  EXPECT_EQ(slurp(t.path / "field.csv"), field);
  // The config itself (through a hard link too).
  fs::create_hard_link(t.path / "s.toml", t.path / "s_hard.toml");
  const CliResult r = cli("run " + cfg + " -o " + quote((t.path / "s_hard.toml").string()) + " --force --quiet");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("the config file being read"), std::string::npos) << r.err;
  // merge: the output is one of the shards (through a symbolic link).
  const fs::path fx = fs::path(ROASWEEP_SOURCE_DIR) / "tests/fixtures";
  fs::copy_file(fx / "v1_small_shard0of2.h5", t.path / "s0.h5");
  fs::create_symlink(t.path / "s0.h5", t.path / "s0_link.h5");
  const std::string before = slurp(t.path / "s0.h5");
  const CliResult m = cli("merge " + quote((t.path / "s0_link.h5").string()) + " " + quote((t.path / "s0.h5").string()) +
                          " " + quote((fx / "v1_small_shard1of2.h5").string()) + " --force");
  EXPECT_EQ(m.status, 2) << m.err;
  EXPECT_EQ(slurp(t.path / "s0.h5"), before);
}

TEST_F(Hostile, EmptyOrTooLongOutputNamesAreRefusedBeforeAnyWork) {
  write(t.path / "s.toml", kFlaggedSweep + kOneAxis);
  const std::string cfg = quote((t.path / "s.toml").string());
  for (const std::string& cmd : {kSlice + "-o ''", std::string("simulate --beta 1e-6 --x0 1 --out ''"),
                                 "run " + cfg + " -o '' --quiet", std::string("merge '' a.h5 b.h5")}) {
    const CliResult r = cli(cmd);
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("empty"), std::string::npos) << cmd << ": " << r.err;
  }
  const std::string long_name = (t.path / std::string(250, 'a')).string() + ".h5";
  for (const std::string& cmd : {kSlice + "-o " + quote(long_name), "run " + cfg + " -o " + quote(long_name) + " --quiet"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const CliResult r = cli(cmd);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("too long"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("--resume"), std::string::npos) << r.err;  // nothing to resume
    EXPECT_FALSE(fs::exists(t.path / "s.h5.journal"));
    (void)s;
  }
  EXPECT_EQ(t.files(), (std::vector<std::string>{"s.toml"}));
}

TEST_F(Hostile, OutputFailuresAreExit4AndLeaveNothingPartial) {
  const fs::path out = t.path / "r.h5";
  const std::string bin = quote(ROASWEEP_BINARY);
  for (const char* e : {"ENOSPC", "EIO"}) {
    const std::string base = std::string("ROASWEEP_FAULT=results_write:") + e + " " + bin + " ";
    int rc = std::system((base + kSlice + "-o " + quote(out.string()) + " >/dev/null 2>" + quote(err().string())).c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 4) << slurp(err());
    EXPECT_NE(slurp(err()).find("was not written"), std::string::npos) << slurp(err());
    EXPECT_FALSE(fs::exists(out));
    rc = std::system((base + "simulate --beta 1e-6 --x0 1 --out " + quote((t.path / "t.csv").string()) +
                      " >/dev/null 2>" + quote(err().string())).c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 4) << slurp(err());
    EXPECT_FALSE(fs::exists(t.path / "t.csv"));
    const fs::path fx = fs::path(ROASWEEP_SOURCE_DIR) / "tests/fixtures";
    rc = std::system((base + "merge " + quote((t.path / "m.h5").string()) + " " +
                      quote((fx / "v1_small_shard0of2.h5").string()) + " " + quote((fx / "v1_small_shard1of2.h5").string()) +
                      " >/dev/null 2>" + quote(err().string())).c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 4) << slurp(err());
    EXPECT_FALSE(fs::exists(t.path / "m.h5"));
    EXPECT_TRUE(no_temporaries());
  }
  fs::remove(err());
  EXPECT_TRUE(t.files().empty()) << t.files().front();
}

TEST_F(Hostile, TemporariesOfDeadProcessesAreRemoved) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // a pid that no longer runs
  const fs::path out = t.path / "r.h5";
  const fs::path stale = t.path / ("r.h5.tmp-" + std::to_string(child));
  const fs::path live = t.path / ("r.h5.tmp-" + std::to_string(::getpid()));  // this test: alive
  write(stale, "partial");
  write(live, "partial");
  const CliResult r = cli(kSlice + "-o " + quote(out.string()));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(out));
}

TEST_F(Hostile, DataFilesMustBeRegularAndBounded) {
  const fs::path zero = node("zeronode", S_IFCHR, 1, 5);  // /dev/zero's numbers
  const fs::path pipe = fifo("fifo.csv");
  for (const fs::path& p : {zero, pipe}) {
    const CliResult r = cli("roa --beta 1e-6 --field-data " + quote(p.string()));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(p.string()), std::string::npos) << r.err;
  }
  // A regular file above the stated limit (sparse: no disk used).
  const fs::path big = t.path / "big.csv";
  write(big, "distance_mm,field_T\n");
  fs::resize_file(big, kMaxDataFileBytes + 1);
  const CliResult r = cli("roa --beta 1e-6 --field-data " + quote(big.string()));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("larger than the limit of " + std::to_string(kMaxDataFileBytes) + " bytes"), std::string::npos)
      << r.err;
}

TEST_F(Hostile, InfoRefusesNonRegularFilesAtOnce) {
  const fs::path pipe = fifo("r.h5");
  const CliResult r = cli("info " + quote(pipe.string()));  // would block in open(2) before
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  const CliResult d = cli("info " + quote(t.path.string()));
  EXPECT_EQ(d.status, 2) << d.err;
}

TEST_F(Hostile, MessagesAreOnePrintableLine) {
  CliResult r = cli("roa --beta 1e-6 --medium \"$(printf 'oil\\n\\033[31mred')\"");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.find('\033'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("oil\\n\\x1b[31mred"), std::string::npos) << r.err;
  r = cli("roa --beta 1e-6 --medium \"$(head -c 100000 /dev/zero | tr '\\0' m)\"");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_LT(r.err.size(), 600u) << r.err.substr(0, 300);
  EXPECT_NE(r.err.find("(100000 bytes)"), std::string::npos) << r.err.substr(0, 300);
}

TEST_F(Hostile, NumbersAreDecimalAndSubnormalsAreFinite) {
  CliResult r = cli(kSlice.substr(0, kSlice.find("--rays")) + "--rays 0x10");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("not a decimal number"), std::string::npos) << r.err;
  r = cli("roa --beta 1e-6 --horizon 5e-324");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.find("not a finite number"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is out of range; allowed"), std::string::npos) << r.err;
  r = cli("roa --beta 1e-6 --horizon 1e-400");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("below the smallest representable"), std::string::npos) << r.err;
}

TEST_F(Hostile, ConfigErrorsPointAtTheirLines) {
  // Numeric axes refuse repeated values as text axes do.
  write(t.path / "dup.toml", kFlaggedSweep + "[sweep]\nmode = \"grid\"\n[[sweep.axis]]\nkey = \"slew_rate_mm_per_s\"\n"
                                             "values = [40, 81.62, 40]\n");
  CliResult r = cli("run " + quote((t.path / "dup.toml").string()) + " --dry-run -o " + quote((t.path / "o.h5").string()));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("40 appears twice"), std::string::npos) << r.err;
  // An unknown medium is reported at the medium line (line 3 here), not at [model].
  write(t.path / "med.toml", "[model]\nradius_mm = 0.5\nmedium = \"honey\"\n[controller]\nbeta = 1e-6\n" + kOneAxis);
  r = cli("run " + quote((t.path / "med.toml").string()) + " --dry-run -o " + quote((t.path / "o.h5").string()));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("med.toml:3: [model] medium"), std::string::npos) << r.err;
}

TEST_F(Hostile, ResumeOfAFinishedRunExitsAsTheRunDid) {
  write(t.path / "s.toml", kFlaggedSweep + kOneAxis);
  const std::string args = "run " + quote((t.path / "s.toml").string()) + " -o " + quote((t.path / "r.h5").string()) +
                           " --quiet --fail-on scan_limit";
  CliResult r = cli(args);
  ASSERT_EQ(r.status, 1) << r.err;  // scan-limited sides, a flag named by --fail-on
  r = cli(args + " --resume");
  EXPECT_EQ(r.status, 1) << r.err;
}

TEST_F(Hostile, WorkAboveTheLimitIsRefusedWithItsEstimate) {
  write(t.path / "b.toml", kFlaggedSweep + kOneAxis + "[analysis]\nanalysis = \"basin_fraction\"\nbasin_samples = 1000000000\n");
  CliResult r = cli("run " + quote((t.path / "b.toml").string()) + " --dry-run -o " + quote((t.path / "o.h5").string()));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("max_simulations"), std::string::npos) << r.err;
  r = cli("slice --beta 1e-6 --analysis basin_fraction --basin-samples 1e9");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--max-simulations"), std::string::npos) << r.err;
  // Raised explicitly, the same sweep passes the dry run, which prints its estimate.
  write(t.path / "b.toml", kFlaggedSweep + kOneAxis + "[simulation]\nmax_simulations = 2000000000\n"
                                           "[analysis]\nanalysis = \"basin_fraction\"\nbasin_samples = 1000000000\n");
  r = cli("run " + quote((t.path / "b.toml").string()) + " --dry-run -o " + quote((t.path / "o.h5").string()));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("about 10000000"), std::string::npos) << r.err;  // 1e9 samples and the ROA' search
}

TEST_F(Hostile, FlagErrorsAreTheProjectsOwnLines) {
  CliResult r = cli("slice --threads 5000");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--threads = 5000 is out of range; allowed [1, 4096]"), std::string::npos) << r.err;
  r = cli("roa --beta 1e-6 --beta 2e-6");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.find("At Most"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--beta"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace roasweep::sweeptest
