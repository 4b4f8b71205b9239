// Sweep benchmark: a reduced Fig. 5 of seed 000 — 5 media × 10 slew rates, β optimised at
// every point — run with 1 and then 2 OpenMP threads in the same invocation. A point is
// exactly what the sweep runner does per job: `solve_point` with one Integrator per thread
// (reinitialised per run, never shared). Prints simulations per second, wall time and the
// speedup, and checks that the results do not depend on the thread count.
//
//   build/release/bench/roasweep_sweep_scaling [--rounds N]
//
// With --rounds N the 1-thread and 2-thread runs alternate N times (1,2,1,2,…) and the
// median of each is reported, which damps the noise of a shared machine.
// Each thread's CPU time is reported too: on a loaded machine the wall-clock speedup is
// bounded by the cores the other tenants leave, the CPU times are not.
// Points are dealt out with schedule(dynamic, 1), most expensive first (viscous media and
// high slew rates have the largest ROA' and so the most bisection work), so the last job
// to finish is a short one.
#include <omp.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench/common.h"
#include "sweeps/run/point.h"

namespace rb = roasweep::bench;
using namespace roasweep;
using bench::loadavg1;
using bench::thread_cpu_s;

namespace {

struct Point {
  std::string medium;
  double slew_mm_per_s;
};

struct Outcome1 {
  double beta = 0, x_L = 0, x_H = 0;
  long sims = 0;
  int status = 0;
};

struct Run {
  double wall_s = 0;
  long sims = 0;
  std::vector<Outcome1> results;
  std::vector<double> thread_cpu_s;  // CPU time of each thread in the parallel region
};

Run run_sweep(const std::vector<Point>& pts, int threads) {
  const ModelSpec& spec = find_model("pm_levitation");
  const SolveSettings st = default_settings(spec);
  Run run;
  run.results.resize(pts.size());
  run.thread_cpu_s.assign(threads, 0.0);
  const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads)
  {
    const double c0 = thread_cpu_s();
    Integrator integ;  // one per thread
#pragma omp for schedule(dynamic, 1)
    for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
      const PointResult pr = solve_point(
          spec, rb::pm_params(pts[i].medium, pts[i].slew_mm_per_s * 1e-3), rb::data(), st, integ);
      run.results[i] = {pr.tuning, pr.roa.low.boundary, pr.roa.high.boundary, pr.counts.total(),
                        pr.status};
    }
    run.thread_cpu_s[omp_get_thread_num()] = thread_cpu_s() - c0;
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& r : run.results) run.sims += r.sims;
  return run;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: %s [--rounds N]\n", argv[0]);
      return 2;
    }
  }
  // Most expensive first (see the header).
  const char* media[] = {"corn_syrup", "olive_oil", "soybean_oil", "blood", "vacuum"};
  const double slews[] = {200, 180, 160, 140, 120, 100, 81.62, 60, 40, 20};
  std::vector<Point> pts;
  for (const char* m : media)
    for (double s : slews) pts.push_back({m, s});

  std::printf("# sweep benchmark: %zu points (5 media x 10 slew rates 20..200 mm/s), beta optimised\n",
              pts.size());
  std::printf("# machine: %d logical cores available to OpenMP\n", omp_get_num_procs());
  rb::data().table("data:media.csv");  // load the data files outside the timings
  rb::data().table("data:magnet_axial_field.csv");

  std::vector<double> w1, w2, cpu1, cpu2sum, cpu2max;
  Run ref;
  bool same = true;
  for (int r = 0; r < rounds; ++r) {
    for (int threads : {1, 2}) {
      const Run run = run_sweep(pts, threads);
      double csum = 0, cmax = 0;
      for (double c : run.thread_cpu_s) {
        csum += c;
        cmax = std::max(cmax, c);
      }
      std::printf("round %d, %d thread(s): wall %.3f s, %ld simulations, %.0f sims/s, thread CPU "
                  "times", r + 1, threads, run.wall_s, run.sims, run.sims / run.wall_s);
      for (double c : run.thread_cpu_s) std::printf(" %.3f", c);
      std::printf(" s, load average %.2f\n", loadavg1());
      if (threads == 1) {
        cpu1.push_back(csum);
      } else {
        cpu2sum.push_back(csum);
        cpu2max.push_back(cmax);
      }
      std::fflush(stdout);
      (threads == 1 ? w1 : w2).push_back(run.wall_s);
      if (ref.results.empty()) {
        ref = run;
      } else {
        for (std::size_t i = 0; i < pts.size(); ++i) {
          const Outcome1& a = ref.results[i];
          const Outcome1& b = run.results[i];
          if (a.beta != b.beta || a.x_L != b.x_L || a.x_H != b.x_H || a.sims != b.sims ||
              a.status != b.status)
            same = false;
        }
      }
    }
  }
  const double m1 = median(w1), m2 = median(w2);
  std::printf("\n%-10s %10s %14s %10s\n", "threads", "wall (s)", "simulations", "sims/s");
  std::printf("%-10d %10.3f %14ld %10.0f\n", 1, m1, ref.sims, ref.sims / m1);
  std::printf("%-10d %10.3f %14ld %10.0f\n", 2, m2, ref.sims, ref.sims / m2);
  std::printf("speedup 2 vs 1 thread: %.3f (target >= 1.85; median of %d round(s))\n", m1 / m2,
              rounds);
  // On a shared machine the wall-clock speedup measures the other tenants as much as the
  // program. The CPU times separate the two: work inflation = CPU(2 threads, summed) /
  // CPU(1 thread), and the speedup the schedule allows when each thread has a core of its
  // own = CPU(1 thread) / max over threads of CPU(2 threads). Neither is a wall measurement.
  const double c1 = median(cpu1), c2s = median(cpu2sum), c2m = median(cpu2max);
  std::printf("CPU time: 1 thread %.3f s; 2 threads %.3f s summed, %.3f s on the busiest thread\n",
              c1, c2s, c2m);
  std::printf("work inflation with 2 threads: %.3f; speedup allowed by the schedule (CPU-time "
              "bound, not wall): %.3f\n", c2s / c1, c1 / c2m);
  std::printf("results identical for 1 and 2 threads: %s\n", same ? "yes" : "NO");
  return same ? 0 : 1;
}
