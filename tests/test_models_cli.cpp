// `roasweep roa --model NAME --json` for the seed 002/003 models (issue 6, acceptance 2):
// the binary runs, exits 0, and reports ROA' and the model's derived quantities; bad
// parameter values are InputErrors (exit status 2).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <sys/wait.h>

namespace {

struct Result {
  int status = -1;
  std::string out;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(ROASWEEP_BINARY) + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

double field(const std::string& json, const std::string& key) {
  const auto k = json.find("\"" + key + "\":");
  if (k == std::string::npos) return NAN;
  return std::stod(json.substr(k + key.size() + 3));
}

}  // namespace

TEST(ModelsCli, RoaJsonForEachModel) {
  // name, extra flags, derived key and its seed value (printed rounding)
  struct Case {
    const char* args;
    const char* key;
    double value, tol;
  };
  const Case cases[] = {
      {"--model em1d", "i_e_a", 0.346025, 5e-7},
      {"--model em2d-vertical", "v_e_v", 1.712736, 5e-7},
      {"--model em2d-horizontal", "v_e_v", 2.569104, 5e-7},
      {"--model ce152 --rho 1e-6", "R_L_ohm", 337.0, 0.05},
  };
  for (const Case& c : cases) {
    const Result r = run(std::string("roa ") + c.args + " --json");
    // 1: a flag (ce152 lqr: extrapolated, the current goes through 0 on runs inside ROA')
    ASSERT_LE(r.status, 1) << c.args << "\n" << r.out;
    EXPECT_NEAR(field(r.out, c.key), c.value, c.tol) << c.args;
    EXPECT_GT(field(r.out, "x_L_mm"), 0.0) << c.args;
    EXPECT_GT(field(r.out, "x_H_mm"), 0.0) << c.args;
    EXPECT_NE(r.out.find("\"solver_failure\": 0"), std::string::npos) << c.args;
  }
}

TEST(ModelsCli, BadParametersAreInputErrors) {
  EXPECT_EQ(run("roa --model em1d --v-max 1.0").status, 2);               // below v_e
  EXPECT_EQ(run("roa --model em2d-horizontal --set-point 45").status, 2);  // beyond coil 2
  EXPECT_EQ(run("roa --model ce152 --set-position -6").status, 2);         // below the pad
  EXPECT_EQ(run("roa --model ce152 --controller pid").status, 2);
}
