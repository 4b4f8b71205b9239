// End-to-end: `roasweep roa` output, the paper comparison, and bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <cmath>
#include <cstdlib>

#include "test_support.h"

using roasweep::testing::roasweep_cmd;
using roasweep::testing::run_command;

namespace {

// Value of a top-level numeric key in the CLI's JSON (keys are unique, one per line).
double json_number(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": ";
  const auto pos = json.find(k);
  if (pos == std::string::npos) return NAN;
  return std::strtod(json.c_str() + pos + k.size(), nullptr);
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

void expect_input_error(const std::string& args, const std::string& must_mention) {
  const auto r = run_command(roasweep_cmd("roa " + args));
  EXPECT_EQ(r.status, 2) << args << "\nstderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << "nothing on stdout for a rejected input: " << r.out;
  EXPECT_NE(r.err.find(must_mention), std::string::npos)
      << args << ": message should mention '" << must_mention << "': " << r.err;
  // One clear line.
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

TEST(CliRoa, JsonHasDocumentedKeys) {
  const auto r = run_command(roasweep_cmd("roa --beta 1e-6 --json"));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* key : {"d_mm", "a1_per_s2", "sigma_per_s", "gains", "beta", "x_L_mm",
                          "x_H_mm", "settling_time_s", "simulations", "outcomes", "wall_time_s"})
    EXPECT_NE(r.out.find(std::string("\"") + key + "\""), std::string::npos) << key;
  EXPECT_NEAR(json_number(r.out, "d_mm"), 35.33, 0.005);  // data/README.md
  EXPECT_NEAR(json_number(r.out, "beta"), 1e-6, 1e-18);
  EXPECT_NE(r.out.find("\"beta_optimized\": false"), std::string::npos);  // --beta fixes it
  EXPECT_GT(json_number(r.out, "x_L_mm"), 0);  // both positive by convention
  EXPECT_GT(json_number(r.out, "x_H_mm"), 0);
}

// With β optimised, vacuum and soybean oil within 15 % of the
// values quoted in seed 000 §IV (S = 81.62 mm/s): [−1.3, 1.4] and [−3.0, 4.7] mm. The magnet
// is a reconstruction (data/README.md), so this is a check of the reproduction, not of
// the authors' data.
TEST(CliRoa, PaperValuesWithin15PercentVacuumAndSoybean) {
  struct Case { const char* medium; double xl, xh; };
  for (const Case c : {Case{"vacuum", 1.3, 1.4}, Case{"soybean_oil", 3.0, 4.7}}) {
    const auto r = run_command(roasweep_cmd(std::string("roa --json --medium ") + c.medium));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NEAR(json_number(r.out, "x_L_mm"), c.xl, 0.15 * c.xl) << c.medium;
    EXPECT_NEAR(json_number(r.out, "x_H_mm"), c.xh, 0.15 * c.xh) << c.medium;
    EXPECT_NEAR(json_number(r.out, "paper_x_L_mm"), c.xl, 1e-12);
    EXPECT_LE(json_number(r.out, "settling_time_s"), 1.0);  // T_s constraint
  }
}

TEST(CliRoa, TextOutputShowsPaperBeside) {
  const auto r = run_command(roasweep_cmd("roa --beta 1e-6"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("ROA'"), std::string::npos);
  EXPECT_NE(r.out.find("paper"), std::string::npos);
  EXPECT_NE(r.out.find("RECONSTRUCTED"), std::string::npos);
}

TEST(CliRoa, HelpExplainsUnits) {
  const auto r = run_command(roasweep_cmd("roa --help"));
  EXPECT_EQ(r.status, 0);
  for (const char* s : {"--slew-rate", "mm/s", "--radius", "--viscosity", "Pa*s", "--medium",
                        "--magnet-scale", "--field-data", "--beta", "--optimize-beta", "--json"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(CliRoaErrors, BadParameters) {
  expect_input_error("--medium honey", "unknown medium 'honey'");
  expect_input_error("--radius 0", "--radius");
  expect_input_error("--radius -1", "--radius");
  expect_input_error("--slew-rate 0", "--slew-rate");
  expect_input_error("--slew-rate abc", "not a finite number");
  expect_input_error("--viscosity -0.1", "--viscosity");
  expect_input_error("--magnet-scale 200", "no equilibrium");
  expect_input_error("--beta -1", "--beta");
  expect_input_error("--medium vacuum --viscosity 0.1", "not both");
}

TEST(CliRoaErrors, BadFieldCsv) {
  const std::string hdr = "distance_mm,field_T\n";
  std::string good_rows;
  for (int i = 0; i < 10; ++i) good_rows += std::to_string(15 + 3 * i) + "," + std::to_string(0.1 / (1 + i)) + "\n";
  struct Case { std::string name, text, mention; };
  const std::vector<Case> cases = {
      {"missing.csv", "", "cannot open"},
      {"empty.csv", "", "empty"},
      {"short.csv", hdr + "15,0.1\n16,0.09\n17,0.08\n", "needs at least"},
      {"negative.csv", hdr + good_rows + "50,-0.01\n", "must be > 0"},
      {"zero.csv", hdr + good_rows + "50,0\n", "must be > 0"},
      {"nan.csv", hdr + good_rows + "50,nan\n", "not a finite number"},
      {"text.csv", hdr + good_rows + "50,abc\n", "not a number"},
      {"unsorted.csv", hdr + good_rows + "20,0.01\n", "below the previous"},
      {"repeat.csv", hdr + good_rows + "42,0.01\n", "repeats"},
      {"cells.csv", hdr + good_rows + "50,0.01,3\n", "cells"},
  };
  for (const Case& c : cases) {
    std::string path = ::testing::TempDir() + "/" + c.name;
    if (c.name != "missing.csv") path = write_file(c.name, c.text);
    else std::remove(path.c_str());
    expect_input_error("--beta 1e-6 --field-data " + path, c.mention);
  }
}

TEST(CliRoaErrors, UnknownFlagIsExit2) {
  const auto r = run_command(roasweep_cmd("roa --no-such-flag"));
  EXPECT_EQ(r.status, 2);
}
