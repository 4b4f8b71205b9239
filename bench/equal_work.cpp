// Equal-work measurements of the engine for set-side-by-side comparisons (bench/README.md).
//
//   roasweep_equal_work dp-floor
//       The cost floor: CVODE (the engine's integrator and settings) against a plain
//       fixed-step Dormand–Prince 5(4) loop on the same closed loop, at equal accuracy.
//       Work: seed 000 in vacuum, β = 1e-6, x0 = 0.1, 0.2, …, 1.2 mm, 5 s horizon, no early
//       stop, rtol 1e-6, atol 1e-9. Accuracy check: every trajectory is compared, every
//       10 ms, with a reference (CVODE BDF at rtol 1e-12, atol 1e-15, itself checked against
//       DP5 at h = 10 µs); the error of a run is max over samples and components of
//       |x_i − x_ref,i| / max_t |x_ref,i|. The DP step is the largest of a list of steps
//       dividing 10 ms whose error is at most CVODE's, on every x0. Then both are timed,
//       interleaved, and the ratio of per-trajectory costs is printed.
//
//   roasweep_equal_work engine --agree=LIST --work=LIST [--reps N]
//       The engine's side of the peer comparison (bench/peers/compare.py), as JSON:
//       outcomes for the x0 of --agree (mm; default settings: 10 s horizon, early stop),
//       per-trajectory wall time over the x0 of --work (mm; 5 s, no early stop) and the
//       ROA' search at fixed β = 1e-6 (plain scan 0.25 mm + bisection to 0.01 mm, no interval
//       check), each the median of N repetitions. Switches for the fast paths of the
//       integrator (to measure each one): --bdf | --adams,
//       --fixed-point (Adams with fixed-point iteration instead of Newton + dense LU),
//       --no-fused, --no-small-ops, --no-small-lu, --max-order=Q, --no-restart (no restart at the
//       saturation kinks); --no-roa leaves the ROA' search out (for instruction counts of
//       the trajectories alone); --medium=NAME --beta=B another loop than vacuum, 1e-6;
//       --early-stop the work trajectories stop at convergence (as in a search).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "bench/common.h"
#include "bench/dp5.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"

namespace rb = roasweep::bench;
using roasweep::ClosedLoop;
using roasweep::Integrator;
using roasweep::IntegratorOptions;
using roasweep::RunResult;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

IntegratorOptions equal_work_options() {
  IntegratorOptions o;
  o.rtol = 1e-6;
  o.atol = 1e-9;
  o.horizon_s = 5.0;
  o.early_stop = false;
  return o;
}

constexpr double kSampleDt = 0.01;   // s: comparison grid
constexpr int kSamples = 501;        // t = 0, 0.01, …, 5

using Samples = std::vector<std::array<double, 4>>;

Samples cvode_samples(const ClosedLoop& loop, Integrator& integ, double x0,
                      const IntegratorOptions& o) {
  Samples s(kSamples, {NAN, NAN, NAN, NAN});
  roasweep::SampleObserver obs;
  obs.dt = kSampleDt;
  obs.on_sample = [&](double t, const double* x) {
    const long k = std::lround(t / kSampleDt);
    if (k >= 0 && k < kSamples && std::abs(t - k * kSampleDt) < 1e-9)
      for (int i = 0; i < 4; ++i) s[k][i] = x[i];
  };
  integ.run_displacement(loop, x0, o, &obs);
  return s;
}

Samples dp5_samples(const ClosedLoop& loop, double x0, double h) {
  Samples s(kSamples, {NAN, NAN, NAN, NAN});
  double init[4];
  loop.initial_state(x0, init);
  for (int i = 0; i < 4; ++i) s[0][i] = init[i];
  const long per = std::lround(kSampleDt / h);
  rb::dp5_fixed(loop, init, h, 5.0, [&](long k, double, const double* x) {
    if (k % per == 0 && k / per < kSamples)
      for (int i = 0; i < 4; ++i) s[k / per][i] = x[i];
  });
  return s;
}

// max over samples and components of |a − ref| / max_t |ref_i|; +inf if anything is NaN.
double rel_error(const Samples& a, const Samples& ref) {
  double scale[4] = {0, 0, 0, 0};
  for (const auto& r : ref)
    for (int i = 0; i < 4; ++i) scale[i] = std::max(scale[i], std::abs(r[i]));
  double e = 0.0;
  for (int k = 0; k < kSamples; ++k)
    for (int i = 0; i < 4; ++i) {
      const double d = std::abs(a[k][i] - ref[k][i]) / scale[i];
      if (!std::isfinite(d)) return std::numeric_limits<double>::infinity();
      e = std::max(e, d);
    }
  return e;
}

int dp_floor() {
  const auto loop = rb::pm_loop("vacuum", 1e-6);
  Integrator integ;
  const IntegratorOptions o = equal_work_options();
  IntegratorOptions ref_o = o;
  ref_o.rtol = 1e-12;
  ref_o.atol = 1e-15;
  ref_o.method = roasweep::Method::bdf;
  std::vector<double> x0s;
  for (int k = 1; k <= 12; ++k) x0s.push_back(k * 1e-4);

  std::printf("# DP-floor: seed 000, vacuum, beta = 1e-6, x0 = 0.1..1.2 mm, 5 s, no early stop\n");
  std::vector<Samples> refs;
  double ref_check = 0.0, e_cvode = 0.0;
  for (double x0 : x0s) {
    refs.push_back(cvode_samples(*loop, integ, x0, ref_o));
    ref_check = std::max(ref_check, rel_error(dp5_samples(*loop, x0, 1e-5), refs.back()));
    e_cvode = std::max(e_cvode, rel_error(cvode_samples(*loop, integ, x0, o), refs.back()));
  }
  std::printf("reference (CVODE BDF rtol 1e-12 atol 1e-15) vs DP5 h = 10 us: max rel error %.3g\n",
              ref_check);
  std::printf("CVODE (%s, rtol 1e-6, atol 1e-9) vs reference:          max rel error %.3g\n",
              roasweep::method_name(Integrator::choose_method(*loop, o)), e_cvode);
  const double steps_ms[] = {10, 5, 2.5, 2, 1, 0.5, 0.25, 0.2, 0.1};
  double h_star = 0.0;
  std::printf("%10s %16s\n", "DP5 h (ms)", "max rel error");
  for (double hm : steps_ms) {
    double e = 0.0;
    for (std::size_t j = 0; j < x0s.size(); ++j)
      e = std::max(e, rel_error(dp5_samples(*loop, x0s[j], hm * 1e-3), refs[j]));
    std::printf("%10.3g %16.3g%s\n", hm, e, e <= e_cvode && h_star == 0.0 ? "  <= CVODE's: chosen" : "");
    if (e <= e_cvode && h_star == 0.0) h_star = hm * 1e-3;
  }
  if (h_star == 0.0) {
    std::printf("no DP5 step in the list reaches CVODE's accuracy\n");
    return 1;
  }

  // Timing, interleaved: R rounds of (12 CVODE runs, 12 DP5 runs).
  const int rounds = 15;
  std::vector<double> tc, td;
  long rhs_c = 0, steps_c = 0, rhs_d = 0, steps_d = 0;
  double sink = 0.0;
  for (int r = 0; r < rounds; ++r) {
    auto t0 = Clock::now();
    for (double x0 : x0s) {
      const RunResult rr = integ.run_displacement(*loop, x0, o);
      if (r == 0) {
        rhs_c += rr.rhs_evals;
        steps_c += rr.steps;
      }
      sink += rr.x_end[0];
    }
    tc.push_back(seconds_since(t0) / x0s.size());
    t0 = Clock::now();
    for (double x0 : x0s) {
      double init[4];
      loop->initial_state(x0, init);
      const rb::Dp5Result d = rb::dp5_fixed(*loop, init, h_star, 5.0, [](long, double, const double*) {});
      if (r == 0) {
        rhs_d += d.rhs_evals;
        steps_d += d.steps;
      }
      sink += d.x_end[0];
    }
    td.push_back(seconds_since(t0) / x0s.size());
  }
  const double n = static_cast<double>(x0s.size());
  std::printf("\n%-34s %12s %10s %12s\n", "per trajectory (median of 15)", "wall (us)", "steps",
              "rhs evals");
  std::printf("%-34s %12.1f %10.0f %12.0f\n", "CVODE (engine integrator)", median(tc) * 1e6,
              steps_c / n, rhs_c / n);
  char name[64];
  std::snprintf(name, sizeof name, "DP5 fixed h = %g ms", h_star * 1e3);
  std::printf("%-34s %12.1f %10.0f %12.0f\n", name, median(td) * 1e6, steps_d / n, rhs_d / n);
  std::printf("ratio CVODE / DP5 = %.3f  (target <= 2)\n", median(tc) / median(td));
  std::printf("(checksum %.3g)\n", sink);
  return 0;
}

int engine(const std::vector<double>& agree_mm, const std::vector<double>& work_mm, int reps,
           const IntegratorOptions& base, bool with_roa, const std::string& medium, double beta,
           bool early_stop) {
  const auto loop = rb::pm_loop(medium, beta);
  Integrator integ;
  IntegratorOptions def = base;  // the engine's defaults: 10 s horizon, early stop
  std::printf("{\n  \"tool\": \"roasweep (%s)\",\n  \"agree\": [",
              roasweep::method_name(Integrator::choose_method(*loop, def)));
  for (std::size_t i = 0; i < agree_mm.size(); ++i) {
    const RunResult r = integ.run_displacement(*loop, agree_mm[i] * 1e-3, def);
    std::printf("%s{\"x0_mm\": %.6g, \"outcome\": \"%s\", \"t_end_s\": %.6g}", i ? ", " : "",
                agree_mm[i], std::string(roasweep::outcome_name(r.outcome)).c_str(), r.t_end);
  }
  std::printf("],\n");
  IntegratorOptions o = equal_work_options();
  o.early_stop = early_stop;
  o.method = base.method;
  o.adams_fixed_point = base.adams_fixed_point;
  o.fused_vector_ops = base.fused_vector_ops;
  o.small_vector_ops = base.small_vector_ops;
  o.small_dense_lu = base.small_dense_lu;
  o.max_order = base.max_order;
  o.use_restart_events = base.use_restart_events;
  std::vector<double> tw;
  long rhs = 0, steps = 0, jacs = 0;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    for (double x : work_mm) {
      const RunResult rr = integ.run_displacement(*loop, x * 1e-3, o);
      if (r == 0) {
        rhs += rr.rhs_evals;
        steps += rr.steps;
        jacs += rr.jac_evals;
      }
    }
    tw.push_back(seconds_since(t0) / work_mm.size());
  }
  double total = 0;
  for (double x : tw) total += x;
  // The mean over all repetitions: one long window, as the floor program times itself.
  std::printf("  \"work_mean_per_trajectory_s\": %.9g,\n", total / tw.size());
  std::printf("  \"work_per_trajectory_s\": %.9g,\n  \"work_rhs_evals_per_trajectory\": %.1f,\n"
              "  \"work_steps_per_trajectory\": %.1f,\n  \"work_jac_evals_per_trajectory\": %.1f%s\n",
              median(tw), static_cast<double>(rhs) / work_mm.size(),
              static_cast<double>(steps) / work_mm.size(), static_cast<double>(jacs) / work_mm.size(),
              with_roa ? "," : "\n}");
  if (!with_roa) return 0;
  roasweep::RoaOptions ro = roasweep::bench::plain_roa();  // tol 0.01 mm, scan 0.25 mm, max 50 mm
  ro.check_interval = false;
  std::vector<double> tr;
  roasweep::RoaResult roa;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    roa = roasweep::find_roa(*loop, integ, def, ro);
    tr.push_back(seconds_since(t0));
  }
  std::printf("  \"roa\": {\"x_L_mm\": %.9g, \"x_H_mm\": %.9g, \"simulations\": %ld, \"wall_s\": %.9g}\n}\n",
              roa.low.boundary * 1e3, roa.high.boundary * 1e3, roa.simulations(), median(tr));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "dp-floor") == 0) return dp_floor();
  if (argc >= 2 && std::strcmp(argv[1], "engine") == 0) {
    std::vector<double> agree, work;
    int reps = 5;
    IntegratorOptions base;
    bool with_roa = true, early = false;
    std::string medium = "vacuum";
    double beta = 1e-6;
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      if (a.rfind("--agree=", 0) == 0) agree = rb::parse_list(a.substr(8));
      else if (a == "--bdf") base.method = roasweep::Method::bdf;
      else if (a == "--adams") base.method = roasweep::Method::adams;
      else if (a == "--dopri5") base.method = roasweep::Method::dopri5;
      else if (a == "--no-fused") base.fused_vector_ops = false;
      else if (a == "--no-small-ops") base.small_vector_ops = false;
      else if (a == "--no-small-lu") base.small_dense_lu = false;
      else if (a == "--fixed-point") base.adams_fixed_point = true;
      else if (a == "--no-restart") base.use_restart_events = false;
      else if (a.rfind("--max-order=", 0) == 0) base.max_order = std::stoi(a.substr(12));
      else if (a.rfind("--work=", 0) == 0) work = rb::parse_list(a.substr(7));
      else if (a.rfind("--reps=", 0) == 0) reps = std::stoi(a.substr(7));
      else if (a == "--no-roa") with_roa = false;
      else if (a == "--early-stop") early = true;
      else if (a.rfind("--medium=", 0) == 0) medium = a.substr(9);
      else if (a.rfind("--beta=", 0) == 0) beta = std::stod(a.substr(7));
      else {
        std::fprintf(stderr, "unknown argument %s\n", a.c_str());
        return 2;
      }
    }
    if (work.empty() || reps < 1) {
      std::fprintf(stderr, "engine: --work=LIST is required\n");
      return 2;
    }
    return engine(agree, work, reps, base, with_roa, medium, beta, early);
  }
  std::fprintf(stderr,
               "usage: %s dp-floor | engine --agree=MM,... --work=MM,... [--reps=N] [--bdf|--adams|--dopri5] "
               "[--fixed-point] [--no-fused] [--no-small-ops] [--no-small-lu] [--max-order=Q] "
               "[--no-restart] [--no-roa] [--medium=NAME] [--beta=B] [--early-stop]\n", argv[0]);
  return 2;
}
