// Shared helpers for tests: building the seed 000 system, running the CLI.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/error.h"
#include "engine/integrator.h"

#include "models/pm_levitation.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

namespace roasweep::testing {

// The message of the InputError f throws ("" when it throws none).
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The default seed 000 parameters, optionally modified.
inline ParamValues pm_params() { return default_params(pm::spec()); }

inline std::unique_ptr<System> pm_system(const ParamValues& v) {
  static FileDataSource data;
  return pm::spec().build(v, data);
}

// The seed 000 closed loop in `medium` (default parameters otherwise) at tuning beta.
inline std::shared_ptr<const ClosedLoop> pm_loop(const std::string& medium, double beta) {
  ParamValues v = pm_params();
  v.set_text("medium", medium);
  return pm_system(v)->close(beta);
}

// Default integrator options with another method.
inline IntegratorOptions with_method(Method m) {
  IntegratorOptions o;
  o.method = m;
  return o;
}

// The same options over the whole 5 s horizon, without the early stop.
inline IntegratorOptions full_horizon(IntegratorOptions o) {
  o.horizon_s = 5.0;
  o.early_stop = false;
  return o;
}

// Builds the default plant directly (shipped field data).
inline pm::Plant pm_plant(pm::Params p = {}) {
  const Table t = read_csv("data:magnet_axial_field.csv");
  std::vector<double> w, b;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    w.push_back(t.number(i, 0) * 1e-3);
    b.push_back(t.number(i, 1));
  }
  return pm::make_plant(p, std::make_shared<const pm::MagnetModel>(w, b, p));
}

struct CommandResult {
  int status = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs a shell command, capturing stdout and stderr separately.
inline CommandResult run_command(const std::string& cmd) {
  static int counter = 0;
  const std::string errfile =
      ::testing::TempDir() + "/roasweep_stderr_" + std::to_string(::getpid()) + "_" +
      std::to_string(counter++);
  CommandResult r;
  FILE* p = ::popen((cmd + " 2>" + errfile).c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  if (FILE* e = std::fopen(errfile.c_str(), "r")) {
    while ((n = std::fread(buf.data(), 1, buf.size(), e)) > 0) r.err.append(buf.data(), n);
    std::fclose(e);
  }
  std::remove(errfile.c_str());
  return r;
}

inline std::string roasweep_cmd(const std::string& args) {
  return std::string(ROASWEEP_BINARY) + " " + args;
}

// The text of a file of the source tree, e.g. a shared config: the 40-point CLI sweep
// tests/fixtures/small_sweep.toml, the six-point tests/baselines/ctest_small.toml.
inline std::string source_text(const std::string& relative) {
  std::ifstream in(std::string(ROASWEEP_SOURCE_DIR) + "/" + relative, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + relative + " of the source tree");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace roasweep::testing
