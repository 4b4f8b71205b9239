// `roasweep simulate` end to end (the binary built with the tests). Expected values: the
// outcome of x0 = 1 mm and 3 mm in vacuum at beta = 1e-6 from the engine's ROA' there,
// [-1.336, 1.508] mm (`roasweep roa --beta 1e-6`); the CSV columns from ClosedLoop's
// state_names() and signal_names() of models/pm_levitation.h.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

struct Ran {
  int status = -1;
  std::string out;
};

Ran run_simulate(const std::string& args) {
  Ran r;
  const std::string cmd = std::string(ROASWEEP_BINARY) + " simulate " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(SimulateCli, JsonHasTheDocumentedKeys) {
  const Ran r = run_simulate("--x0 1 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* key : {"\"outcome\": \"converged\"", "\"steps\": ", "\"rhs_evals\": ",
                          "\"wall_time_s\": ", "\"final_state\": ["})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
}

TEST(SimulateCli, OutsideTheRoaEscapes) {
  const Ran r = run_simulate("--x0 3 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("\"outcome\": \"escaped\""), std::string::npos) << r.out;
}

TEST(SimulateCli, NoEarlyStopIntegratesTheWholeHorizon) {
  const Ran early = run_simulate("--x0 1 --horizon 5 --json");
  const Ran full = run_simulate("--x0 1 --horizon 5 --no-early-stop --json");
  ASSERT_EQ(full.status, 0) << full.out;
  EXPECT_NE(full.out.find("\"t_end_s\": 5.0,"), std::string::npos) << full.out;
  EXPECT_NE(full.out.find("\"outcome\": \"converged\""), std::string::npos) << full.out;
  EXPECT_EQ(early.out.find("\"t_end_s\": 5.0,"), std::string::npos) << early.out;
}

TEST(SimulateCli, WritesTheTimeSeriesAndRefusesToOverwrite) {
  const auto path = std::filesystem::temp_directory_path() / "roasweep_test_simulate.csv";
  std::filesystem::remove(path);
  const Ran r =
      run_simulate("--x0 1 --horizon 0.5 --no-early-stop --medium soybean_oil --out " + path.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(path);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "t,x,v_x,y,v_y,u,w,xi");
  EXPECT_EQ(first.rfind("0,0.001,0,0,0,", 0), 0u) << first;
  long lines = 2;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, 502);  // t = 0, 1 ms, ..., 0.5 s, and once more at t_end
  const Ran again = run_simulate("--x0 1 --out " + path.string());
  EXPECT_EQ(again.status, 2) << again.out;
  EXPECT_NE(again.out.find("--force"), std::string::npos) << again.out;
  EXPECT_EQ(run_simulate("--x0 1 --force --out " + path.string()).status, 0);
  std::filesystem::remove(path);
}

TEST(SimulateCli, RejectsBadInput) {
  EXPECT_EQ(run_simulate("").status, 2);  // --x0 is required
  EXPECT_EQ(run_simulate("--x0 1 --beta -1").status, 2);
  EXPECT_EQ(run_simulate("--x0 1 --method rk4").status, 2);
}

}  // namespace
