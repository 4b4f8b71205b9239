// Slice benchmark: a 64-ray (x, v_x) slice of the seed 000 loop (β = 1e-6,
// S = 81.62 mm/s, reference scales 1 mm and 10 mm/s, engine/region.h defaults: 0.25 scan,
// 0.01 bisection, second-crossing scan to 2× the boundary) on 1 and on 2 threads, alternated
// in the same invocation (1, 2, 1, 2, ...) and the median of each reported: the target is
// ≤ 1 s wall on 2 threads in vacuum. Checks that 1 and 2 threads give identical rays. Then
// one 2-thread slice per further medium (default soybean_oil, corn_syrup).
// For scale on a shared machine: the process CPU time of each run, the slice with the
// linear ROA' scan (scan_growth = 0) side by side, and one ROA' line search (find_roa, the
// same settings) timed in the same invocation, so the slice can be read as a multiple of a
// line search whose idle time bench/README.md reports.
//
//   build/release/bench/roasweep_region_slice [--rounds N] [--media a,b,...] [--rays N]
#include <omp.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench/common.h"
#include "engine/region.h"
#include "engine/roa_search.h"

namespace rb = roasweep::bench;
using namespace roasweep;
using bench::loadavg1;
using bench::thread_cpu_s;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timed {
  RaySlice slice;
  double wall_s = 0, cpu_s = 0;
};

Timed timed_slice(const ClosedLoop& loop, const SliceOptions& o, int threads) {
  const double c0 = process_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  Timed t{ray_slice(loop, IntegratorOptions{}, o, {threads}), 0, 0};
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.cpu_s = process_cpu_s() - c0;
  return t;
}

bool same_rays(const RaySlice& a, const RaySlice& b) {
  if (a.ray.size() != b.ray.size() || a.counts.n != b.counts.n) return false;
  for (std::size_t k = 0; k < a.ray.size(); ++k)
    if (a.ray[k].radius != b.ray[k].radius || a.ray[k].outcome != b.ray[k].outcome ||
        a.ray[k].flags != b.ray[k].flags)
      return false;
  return true;
}

void describe(const char* medium, const Timed& t, int threads) {
  const RaySlice& s = t.slice;
  RegionSummary sum;
  summarize(s, sum);
  const std::size_t n = s.ray.size();
  std::printf("%-12s %d thr  wall %.3f s  cpu %.3f s  %6ld sims  area %.4g mm*mm/s  radius [%.3f, %.3f]  "
              "+x %.3f mm  -x %.3f mm  not_interval %ld  limited %ld\n",
              medium, threads, t.wall_s, t.cpu_s, s.counts.total(), sum.slice_area * 1e6, sum.slice_min_radius,
              sum.slice_max_radius, s.ray[0].radius, s.ray[n / 2].radius, sum.slice_rays_not_interval,
              sum.slice_rays_limited);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 3, rays = 64;
  std::vector<std::string> media = {"soybean_oil", "corn_syrup"};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--rays") == 0 && i + 1 < argc) {
      rays = std::max(4, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--media") == 0 && i + 1 < argc) {
      media.clear();
      const std::string s = argv[++i];
      for (std::size_t p = 0; p <= s.size();) {
        const std::size_t q = std::min(s.find(',', p), s.size());
        if (q > p) media.push_back(s.substr(p, q - p));
        p = q + 1;
      }
    } else {
      std::fprintf(stderr, "usage: %s [--rounds N] [--media a,b,...] [--rays N]\n", argv[0]);
      return 2;
    }
  }
  SliceOptions o;
  o.plane = {0, 1, 1e-3, 1e-2};  // x, v_x; 1 mm, 10 mm/s
  o.rays = rays;
  std::printf("# slice benchmark: %d rays in (x, v_x), beta = 1e-6, S = 81.62 mm/s; %d logical cores, "
              "load average %.2f\n", rays, omp_get_num_procs(), loadavg1());
  const auto vacuum = rb::pm_loop("vacuum", 1e-6);
  SliceOptions linear = o;
  linear.search.scan_growth = 0;
  std::vector<double> w1, w2, c1, c2, wlin, wroa, croa;
  RaySlice ref;
  bool same = true;
  long roa_sims = 0;
  for (int r = 0; r < rounds; ++r) {
    for (int threads : {1, 2}) {
      const Timed t = timed_slice(*vacuum, o, threads);
      (threads == 1 ? w1 : w2).push_back(t.wall_s);
      (threads == 1 ? c1 : c2).push_back(t.cpu_s);
      std::printf("round %d: ", r + 1);
      describe("vacuum", t, threads);
      if (ref.ray.empty()) ref = t.slice;
      else same = same && same_rays(ref, t.slice);
      std::fflush(stdout);
    }
    const Timed lin = timed_slice(*vacuum, linear, 2);
    wlin.push_back(lin.wall_s);
    std::printf("round %d: scan_growth 0: ", r + 1);
    describe("vacuum", lin, 2);
    // One ROA' line search, repeated to a measurable time.
    Integrator integ;
    const double cr0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    constexpr int kRoaReps = 20;
    for (int i = 0; i < kRoaReps; ++i) roa_sims = find_roa(*vacuum, integ, {}, bench::plain_roa()).simulations();
    wroa.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / kRoaReps);
    croa.push_back((process_cpu_s() - cr0) / kRoaReps);
    std::fflush(stdout);
  }
  const double m1 = median(w1), m2 = median(w2), mr = median(wroa);
  std::printf("vacuum: median wall 1 thread %.3f s (cpu %.3f s), 2 threads %.3f s (cpu %.3f s summed; "
              "target <= 1 s wall), ratio 1/2 threads %.3f, %ld simulations, load average %.2f\n",
              m1, median(c1), m2, median(c2), m1 / m2, ref.counts.total(), loadavg1());
  std::printf("vacuum: slice with scan_growth 0 (2 threads) %.3f s = %.2f x the default slice\n",
              median(wlin), median(wlin) / m2);
  std::printf("vacuum: one ROA' search (1 thread, %ld simulations) %.4f s wall, %.4f s cpu; 1-thread "
              "slice / ROA' search = %.1f (wall), %.1f (cpu)\n",
              roa_sims, mr, median(croa), m1 / mr, median(c1) / median(croa));
  std::printf("rays identical for 1 and 2 threads: %s\n", same ? "yes" : "NO");
  for (const std::string& m : media) {
    const auto loop = rb::pm_loop(m, 1e-6);
    const Timed t = timed_slice(*loop, o, 2);
    describe(m.c_str(), t, 2);
    std::fflush(stdout);
  }
  return same ? 0 : 1;
}
