// Shared set-up of the benchmarks: seed 000's closed loop (models/pm_levitation) built the
// way `roasweep roa` builds it, from the shipped data files.
#pragma once
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "models/model.h"
#include "models/pm_levitation.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

namespace roasweep::bench {

// The plain ROA' search these benchmarks were measured with (bench/README.md): no certified
// start of the scans, undecided runs not re-run (the project's defaults have both).
inline RoaOptions plain_roa() {
  RoaOptions r;
  r.certify = false;
  r.extend_undecided = false;
  return r;
}

inline const DataSource& data() {
  static const FileDataSource source;
  return source;
}

inline ParamValues pm_params(const std::string& medium, double slew_rate_m_per_s = 81.62e-3) {
  const ModelSpec& spec = find_model("pm_levitation");
  ParamValues v = default_params(spec);
  v.set_text("medium", medium);
  v.set_number("slew_rate", slew_rate_m_per_s);
  return v;
}

// The closed loop of seed 000 in `medium` (a name of data/media.csv) at a fixed β.
inline std::shared_ptr<const ClosedLoop> pm_loop(const std::string& medium, double beta,
                                                 double slew_rate_m_per_s = 81.62e-3) {
  const ModelSpec& spec = find_model("pm_levitation");
  const auto system = spec.build(pm_params(medium, slew_rate_m_per_s), data());
  return system->close(beta);
}

// Seed 000's fitted magnet from the shipped field samples, at magnet scale k (Fig. 7).
inline std::shared_ptr<const pm::MagnetModel> pm_magnet(const pm::Params& p) {
  const Table& t = data().table("data:magnet_axial_field.csv");
  std::vector<double> w, b;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    w.push_back(t.number(i, 0) * 1e-3);
    b.push_back(t.number(i, 1));
  }
  return std::make_shared<const pm::MagnetModel>(w, b, p);
}

// Comma-separated list of numbers.
inline std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  std::size_t i = 0;
  while (i < s.size()) {
    std::size_t j = s.find(',', i);
    if (j == std::string::npos) j = s.size();
    v.push_back(std::stod(s.substr(i, j - i)));
    i = j + 1;
  }
  return v;
}

// The calling thread's CPU time [s] (CLOCK_THREAD_CPUTIME_ID).
inline double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The machine's one-minute load average (/proc/loadavg), -1 if unreadable: printed beside
// timings taken on a shared machine.
inline double loadavg1() {
  double l = -1;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}

}  // namespace roasweep::bench
