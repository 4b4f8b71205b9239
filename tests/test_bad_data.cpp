// Bad data: every fault of a magnet field CSV (--field-data / [model] field_data)
// is one clear error naming the file, the line and the offending value, with exit status 2,
// through both `roasweep roa` and `roasweep run` — and `run` writes no file.
//
// The faults: bad values (NaN/Inf, negative or zero fields and distances,
// unsorted or repeated distances, too few points for the fit order, non-numeric cells, an
// empty file, a missing file) plus a wrong cell count and a missing column. The expected
// line numbers follow from the files written here (line 1 is the header).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace fs = std::filesystem;
using roasweep::testing::roasweep_cmd;
using roasweep::testing::run_command;

namespace {

struct Fault {
  std::string name;                  // file name
  std::string text;                  // contents (ignored for the missing file)
  std::vector<std::string> mention;  // parts of the message ({F} = the file's path)
};

// Ten valid rows on lines 2-11: distances 15, 18, ..., 42 mm, decreasing fields.
std::string good_rows() {
  std::string s;
  for (int i = 0; i < 10; ++i) s += std::to_string(15 + 3 * i) + "," + std::to_string(0.1 / (1 + i)) + "\n";
  return s;
}

std::vector<Fault> faults() {
  const std::string h = "distance_mm,field_T\n";
  const std::string g = good_rows();
  return {
      {"nan.csv", h + g + "50,nan\n", {"{F}:12:", "'nan'", "not a finite number"}},
      {"inf.csv", h + g + "50,inf\n", {"{F}:12:", "'inf'", "not a finite number"}},
      {"minus_inf.csv", h + "-inf,0.1\n" + g, {"{F}:2:", "'-inf'", "not a finite number"}},
      {"negative_field.csv", h + g + "50,-0.01\n", {"{F}:12:", "field_T = -0.01", "must be > 0"}},
      {"zero_field.csv", h + g + "50,0\n", {"{F}:12:", "field_T = 0", "must be > 0"}},
      {"negative_distance.csv", h + "-5,0.2\n" + g, {"{F}:2:", "distance_mm = -5", "must be > 0"}},
      {"zero_distance.csv", h + "0,0.2\n" + g, {"{F}:2:", "distance_mm = 0", "must be > 0"}},
      {"unsorted.csv", h + g + "20,0.001\n", {"{F}:12:", "distance_mm = 20", "below the previous"}},
      {"repeated.csv", h + g + "42,0.001\n", {"{F}:12:", "distance_mm = 42", "repeats"}},
      {"too_few.csv", h + "15,0.1\n16,0.09\n17,0.08\n", {"{F}:4:", "3 samples", "order 5 needs at least 7"}},
      {"text_cell.csv", h + g + "50,abc\n", {"{F}:12:", "'abc'", "not a number"}},
      {"empty_cell.csv", h + g + "50,\n", {"{F}:12:", "field_T", "is empty"}},
      {"cells.csv", h + g + "50,0.01,3\n", {"{F}:12:", "3 cells", "header has 2"}},
      {"no_column.csv", "distance_mm,B\n" + g, {"{F}:1:", "missing column 'field_T'"}},
      {"empty.csv", "", {"{F}:1:", "file is empty"}},
      {"comments_only.csv", "# nothing here\n\n", {"{F}:2:", "file is empty"}},
      {"header_only.csv", h, {"{F}:1:", "no data rows"}},
      {"binary.csv", h + g + "50,0.0\xff\n", {"{F}:12:", "unexpected byte 0xff"}},
      {"missing.csv", "", {"{F}", "cannot open file", "No such file or directory"}},
  };
}

std::string subst(std::string s, const std::string& path) {
  for (std::size_t p; (p = s.find("{F}")) != std::string::npos;) s.replace(p, 3, path);
  return s;
}

class BadData : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "roasweep-baddata-XXXXXX").string();
    dir_ = ::mkdtemp(tmpl.data());
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string place(const Fault& f) {
    const fs::path p = dir_ / f.name;
    if (f.name != "missing.csv") std::ofstream(p, std::ios::binary) << f.text;
    return p.string();
  }
  fs::path dir_;
};

void expect_one_clear_line(const roasweep::testing::CommandResult& r, const Fault& f, const std::string& path) {
  EXPECT_EQ(r.status, 2) << f.name << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << f.name << ": not one line: " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << f.name << ": " << r.err;
  for (const std::string& m : f.mention)
    EXPECT_NE(r.err.find(subst(m, path)), std::string::npos)
        << f.name << ": message should contain '" << subst(m, path) << "': " << r.err;
}

TEST_F(BadData, RoaRejectsEveryFieldCsvFaultWithFileLineAndValue) {
  for (const Fault& f : faults()) {
    const std::string path = place(f);
    const auto r = run_command(roasweep_cmd("roa --beta 1e-6 --field-data '" + path + "'"));
    expect_one_clear_line(r, f, path);
    EXPECT_TRUE(r.out.empty()) << f.name << ": " << r.out;
  }
}

TEST_F(BadData, RunRejectsEveryFieldCsvFaultWithFileLineAndValueAndWritesNothing) {
  for (const Fault& f : faults()) {
    const std::string path = place(f);
    const fs::path cfg = dir_ / "sweep.toml";
    std::ofstream(cfg, std::ios::binary)
        << "[model]\nfield_data = \"" << path << "\"\n[controller]\nbeta = 1e-6\n"
        << "[sweep]\n[[sweep.axis]]\nkey = \"slew_rate_mm_per_s\"\nvalues = [50, 100]\n";
    const fs::path out = dir_ / "out.h5";
    const auto r = run_command(roasweep_cmd("run '" + cfg.string() + "' --quiet -o '" + out.string() + "'"));
    expect_one_clear_line(r, f, path);
    // The config line that names the data is given too.
    EXPECT_NE(r.err.find(cfg.string() + ":2: [model] field_data"), std::string::npos) << f.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << f.name;
    EXPECT_FALSE(fs::exists(out.string() + ".journal")) << f.name;
    fs::remove(cfg);
  }
}

}  // namespace
