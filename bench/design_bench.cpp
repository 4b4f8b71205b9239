// Controller design and requirements (docs/design.md), timed in process:
//  query    one fixed-tuning ROA' query (vacuum, beta = 1e-6) as `roa` runs it (certificate
//           on), without the certificate, and as a design candidate runs it (no certificate,
//           no interval check; warm-started from the incumbent's boundaries, and cold):
//           milliseconds per query (wall and the thread's CPU time) and simulations per query.
//  design   `roasweep design` of one pm_levitation point (S = 81.62 mm/s) per medium: P of
//           beta* and of the design, candidates, simulations, wall time.
//  require  soybean oil, ROA' >= [-3, 3] mm: the smallest slew rate in [20, 300] mm/s.
// Usage: roasweep_design_bench [query|design|require|all] [threads] [query repetitions]
#include <omp.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "bench/common.h"
#include "engine/roa_search.h"
#include "sweeps/cli/design_cli.h"
#include "sweeps/run/design_point.h"
#include "sweeps/run/require.h"
#include "sweeps/schema/settings.h"

using namespace roasweep;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU seconds of the calling thread: on a shared machine a query's wall time grows with the
// load, its CPU time much less (it still includes cache and core sharing).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void query(int reps) {
  const ModelSpec& spec = find_model("pm_levitation");
  const auto system = spec.build(bench::pm_params("vacuum"), bench::data());
  const SolveSettings st = default_settings(spec);
  Integrator integ;
  struct Case {
    const char* name;
    RoaOptions ro;
    bool hint;
  };
  RoaOptions roa = st.roa, nocert = st.roa, inner = design_inner_roa(st.roa);
  nocert.certify = false;
  const Case cases[] = {{"roa (certificate, interval check)", roa, false},
                        {"no certificate (interval check)", nocert, false},
                        {"design candidate, cold", inner, false},
                        {"design candidate, warm (incumbent's boundaries)", inner, true}};
  const RoaResult ref = find_roa(*system->close(1e-6), integ, st.integ, nocert);
  const RoaHint hint{ref.low.boundary, ref.high.boundary};
  std::printf("one fixed-tuning ROA' query, vacuum, beta = 1e-6 (each: a new loop, as a candidate is)\n");
  for (const Case& c : cases) {
    long sims = 0;
    double xl = 0, xh = 0;
    const auto t0 = Clock::now();
    const double c0 = thread_cpu_seconds();
    for (int i = 0; i < reps; ++i) {
      const auto loop = system->close(1e-6);  // the certificate is computed per loop
      const RoaResult r = find_roa(*loop, integ, st.integ, c.ro, c.hint ? &hint : nullptr);
      sims += r.simulations();
      xl = r.low.boundary;
      xh = r.high.boundary;
    }
    const double cpu = (thread_cpu_seconds() - c0) / reps;
    const double dt = seconds_since(t0) / reps;
    std::printf("  %-50s %8.3f ms/query (CPU %6.3f ms)  %5.1f simulations  [-%.4f, %.4f] mm\n", c.name,
                dt * 1e3, cpu * 1e3, static_cast<double>(sims) / reps, xl * 1e3, xh * 1e3);
  }
}

void design(int threads) {
  const ModelSpec& spec = find_model("pm_levitation");
  std::printf("design of one pm_levitation point, S = 81.62 mm/s, %d threads\n", threads);
  for (const char* medium : {"vacuum", "soybean_oil", "corn_syrup"}) {
    const Configured c = configure_from_text(spec, {{"medium", medium}});
    DesignOptions d;
    d.threads = threads;
    const auto t0 = Clock::now();
    const DesignReport r = design_point(spec, c.params, bench::data(), c.solve, d);
    const double wall = seconds_since(t0);
    std::printf("  %-12s beta* = %.4g: P = %.4f mm [-%.4f, %.4f] (%s) | design: P = %.4f mm [-%.4f, %.4f] (%s) "
                "T = %.3f s, gain %+.4f mm%s | %zu candidates, %ld simulations, %.2f s wall\n",
                medium, r.tuned.tuning, r.tuned.roa.payoff() * 1e3, r.tuned.roa.low.boundary * 1e3,
                r.tuned.roa.high.boundary * 1e3, status_text(r.tuned.status).c_str(), r.design.roa.payoff() * 1e3,
                r.design.roa.low.boundary * 1e3, r.design.roa.high.boundary * 1e3,
                status_text(r.design.status).c_str(), r.design.settling_s,
                (r.design.roa.payoff() - r.tuned.roa.payoff()) * 1e3,
                r.kept_tuned ? " (kept beta*)" : r.fell_back ? " (fell back to beta*)" : "",
                r.search.evaluations.size(), r.search.counts.total(), wall);
    std::string z;
    for (double v : r.search.z) z += (z.empty() ? "" : ", ") + std::to_string(v);
    std::printf("               z = (%s), gains = %s\n", z.c_str(), gains_text(r.gains).c_str());
  }
}

void require(int threads) {
  const ModelSpec& spec = find_model("pm_levitation");
  const Configured c = configure_from_text(spec, {{"medium", "soybean_oil"}});
  RequireSpec req;
  req.param = "slew_rate";
  req.need_low = req.need_high = 3e-3;
  req.from = 20e-3;
  req.to = 300e-3;
  req.tol = 0.1e-3;
  req.threads = threads;
  const auto t0 = Clock::now();
  const RequireResult r = require_parameter(spec, c.params, bench::data(), c.solve, req);
  std::printf("require: soybean oil, ROA' >= [-3, 3] mm, tuned beta: S >= %.4f mm/s (not met at %.4f), %zu trials, "
              "monotone %s, %ld simulations, %.2f s wall\n",
              r.value * 1e3, r.other * 1e3, r.trials.size(), r.monotone ? "yes" : "no", r.simulations,
              seconds_since(t0));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  const int threads = argc > 2 ? std::atoi(argv[2]) : omp_get_max_threads();
  const int reps = argc > 3 ? std::atoi(argv[3]) : 300;
  if (what == "query" || what == "all") query(reps > 0 ? reps : 300);
  if (what == "design" || what == "all") design(threads);
  if (what == "require" || what == "all") require(threads);
  return 0;
}
