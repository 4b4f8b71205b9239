// Google Benchmark microbenchmarks of the engine on seed 000 (bench/README.md).
//
//   build/release/bench/roasweep_micro [--benchmark_filter=REGEX] [--benchmark_repetitions=N]
//
// Set-up (data files, fit, LQR, closed loop, the Integrator) is outside the timed loops.
// Trajectory benchmarks report steps and rhs evaluations per run as counters.
#include <benchmark/benchmark.h>

#include <boost/math/tools/minima.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "bench/common.h"
#include "bench/dp5.h"
#include "bench/alternatives.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "engine/roots.h"
#include "engine/tuning.h"
#include "models/pm_certificate.h"
#include "outputs/journal.h"

namespace rb = roasweep::bench;
using namespace roasweep;

namespace {

const std::array<std::string, 3> kMedia = {"vacuum", "soybean_oil", "corn_syrup"};

// Closed-loop right-hand side with the control law (10), at a state off the equilibrium
// and inside the linear region of the saturation.
void BM_ClosedLoopRhs(benchmark::State& st) {
  const auto loop = rb::pm_loop("vacuum", 1e-6);
  double x[4] = {1e-3, 1e-3, 2e-4, 5e-3}, dx[4];
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    loop->rhs(x, dx);
    benchmark::DoNotOptimize(dx);
  }
}
BENCHMARK(BM_ClosedLoopRhs);

// Exact Jacobian by forward-mode automatic differentiation (engine/autodiff.h; what CVODE's
// Newton iteration asks for).
void BM_ClosedLoopJacobian(benchmark::State& st) {
  const auto loop = rb::pm_loop("vacuum", 1e-6);
  double x[4] = {1e-3, 1e-3, 2e-4, 5e-3}, J[16];
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    loop->jacobian(x, J);
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_ClosedLoopJacobian);

// The exact Jacobian of every model's closed loop (models/*.cpp jacobian(): the templated
// right-hand side on AutoDiff scalars), at a state off the equilibrium: the ROA' line's initial
// state at 0.1 mm plus a velocity of 1 mm/s. Arg: 0 pm_levitation (vacuum, β = 1e-6),
// 1 em1d, 2 em2d-vertical, 3 em2d-horizontal, 4 ce152 lqr, 5 ce152 fl (tuning at its default).
void BM_ModelJacobian(benchmark::State& st) {
  static const std::array<std::pair<const char*, const char*>, 6> kModels = {{
      {"pm_levitation", ""}, {"em1d", ""}, {"em2d-vertical", ""}, {"em2d-horizontal", ""},
      {"ce152", "lqr"}, {"ce152", "fl"}}};
  const auto& [name, controller] = kModels[st.range(0)];
  st.SetLabel(std::string(name) + (*controller ? std::string(" ") + controller : ""));
  const ModelSpec& spec = find_model(name);
  ParamValues v = default_params(spec);
  if (*controller) v.set_text("controller", controller);
  const auto system = spec.build(v, rb::data());
  const auto& tuning = spec.tuning;
  const auto loop = system->close(tuning ? tuning->default_fixed : 0.0);
  const int n = loop->dim();
  std::array<double, 8> x{};
  std::array<double, 64> J{};
  loop->initial_state(1e-4, x.data());
  x[1] += 1e-3;
  for (auto _ : st) {
    benchmark::DoNotOptimize(x.data());
    loop->jacobian(x.data(), J.data());
    benchmark::DoNotOptimize(J.data());
  }
  double sum = 0;  // a fingerprint of the values, the same for every implementation
  for (int i = 0; i < n * n; ++i) sum += std::abs(J[i]);
  st.counters["sum_abs_J"] = sum;
}
BENCHMARK(BM_ModelJacobian)->DenseRange(0, 5);

// Stop-condition root functions (evaluated by CVODE after every step).
void BM_EventFunctions(benchmark::State& st) {
  const auto loop = rb::pm_loop("vacuum", 1e-6);
  double x[4] = {1e-3, 1e-3, 2e-4, 5e-3}, g[8];
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    loop->event_functions(x, g);
    benchmark::DoNotOptimize(g);
  }
}
BENCHMARK(BM_EventFunctions);

void trajectory(benchmark::State& st, const IntegratorOptions& o) {
  const std::string& medium = kMedia[st.range(0)];
  st.SetLabel(medium);
  const auto loop = rb::pm_loop(medium, 1e-6);
  Integrator integ;
  RunResult r = integ.run_displacement(*loop, 1e-3, o);  // creates CVODE memory
  for (auto _ : st) {
    r = integ.run_displacement(*loop, 1e-3, o);
    benchmark::DoNotOptimize(r.x_end.data());
  }
  st.counters["steps"] = static_cast<double>(r.steps);
  st.counters["rhs_evals"] = static_cast<double>(r.rhs_evals);
  st.counters["converged"] = r.outcome == Outcome::converged;
}

// One trajectory from x0 = 1 mm with the engine's defaults (10 s horizon, stop as soon as
// convergence is certain), as in an ROA' search. Arg: 0 vacuum, 1 soybean oil, 2 corn syrup.
void BM_Trajectory(benchmark::State& st) { trajectory(st, IntegratorOptions{}); }
BENCHMARK(BM_Trajectory)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// The same with the equal-work settings of the peer comparison: 5 s, no early stop.
void BM_TrajectoryFullHorizon(benchmark::State& st) {
  IntegratorOptions o;
  o.horizon_s = 5.0;
  o.early_stop = false;
  trajectory(st, o);
}
BENCHMARK(BM_TrajectoryFullHorizon)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// Fixed-step Dormand–Prince 5(4), vacuum, x0 = 1 mm, 5 s. Arg: step in µs. The step that
// matches CVODE's accuracy is chosen by `roasweep_equal_work dp-floor`.
void BM_Dp5FixedStep(benchmark::State& st) {
  const auto loop = rb::pm_loop("vacuum", 1e-6);
  const double h = st.range(0) * 1e-6;
  double x0[4];
  loop->initial_state(1e-3, x0);
  rb::Dp5Result r;
  for (auto _ : st) {
    r = rb::dp5_fixed(*loop, x0, h, 5.0, [](long, double, const double*) {});
    benchmark::DoNotOptimize(&r);
  }
  st.counters["steps"] = static_cast<double>(r.steps);
  st.counters["rhs_evals"] = static_cast<double>(r.rhs_evals);
}
BENCHMARK(BM_Dp5FixedStep)->Arg(2500)->Arg(1000)->Arg(500)->Unit(benchmark::kMicrosecond);

// One ROA' search at fixed β = 1e-6 (plain scan + bisection, interval check on, as
// `roasweep roa --beta 1e-6`). Arg: medium.
void BM_RoaSearch(benchmark::State& st) {
  const std::string& medium = kMedia[st.range(0)];
  st.SetLabel(medium);
  const auto loop = rb::pm_loop(medium, 1e-6);
  Integrator integ;
  const IntegratorOptions io;
  const RoaOptions ro = bench::plain_roa();
  RoaResult r;
  for (auto _ : st) {
    r = find_roa(*loop, integ, io, ro);
    benchmark::DoNotOptimize(&r);  // the address: "+r" on a double member misbehaves with GCC 12
  }
  st.counters["simulations"] = static_cast<double>(r.simulations());
  st.counters["x_L_mm"] = r.low.boundary * 1e3;
  st.counters["x_H_mm"] = r.high.boundary * 1e3;
}
BENCHMARK(BM_RoaSearch)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The certified inner interval of one loop (models/pm_certificate.h: ellipsoid designs,
// Lyapunov proofs, level bisection with slab covers, line bounds), at β = 1e-6, computed
// afresh each iteration (PmClosedLoop caches it). Compare with BM_RoaSearch of the same
// medium in the same run. Arg: medium.
void BM_CertifiedInterval(benchmark::State& st) {
  const std::string& medium = kMedia[st.range(0)];
  st.SetLabel(medium);
  const auto loop = rb::pm_loop(medium, 1e-6);
  const auto& pm_loop = dynamic_cast<const pm::PmClosedLoop&>(*loop);
  std::optional<CertifiedInterval> ci;
  for (auto _ : st) {
    ci = pm::FlCertifier(pm_loop.plant(), pm_loop.gains()).certify();
    benchmark::DoNotOptimize(&ci);
  }
  st.counters["x_L_cert_mm"] = ci ? ci->low * 1e3 : 0.0;
  st.counters["x_H_cert_mm"] = ci ? ci->high * 1e3 : 0.0;
  st.counters["slabs"] = ci ? static_cast<double>(ci->boxes) : 0.0;
}
BENCHMARK(BM_CertifiedInterval)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// One β optimisation (grid + golden section, settling constraint, warm-started ROA'
// searches, final plain search), vacuum, S = 81.62 mm/s, as `roasweep roa`.
void BM_BetaOptimisation(benchmark::State& st) {
  const ModelSpec& spec = find_model("pm_levitation");
  const auto system = spec.build(rb::pm_params("vacuum"), rb::data());
  const LoopFactory make = [&](double b) { return system->close(b); };
  Integrator integ;
  const IntegratorOptions io;
  const RoaOptions ro = bench::plain_roa();
  const TuningOptions to;
  TuningResult r;
  for (auto _ : st) {
    r = optimize_tuning(make, integ, io, ro, to);
    benchmark::DoNotOptimize(&r);
  }
  st.counters["simulations"] = static_cast<double>(r.counts.total());
  st.counters["evaluations"] = static_cast<double>(r.evaluations.size());  // grid + golden
  st.counters["beta"] = r.theta;
  st.counters["P_mm"] = r.roa.payoff() * 1e3;
}
BENCHMARK(BM_BetaOptimisation)->Unit(benchmark::kMillisecond);

// ---- Libraries against the hand-written code they replaced (bench/README.md, Libraries) --

// CRC-32 of one journal record of the length a fig5 point has (1306 bytes, outputs/journal.h).
// Arg: 0 hand-written table (bench/alternatives.h), 1 zlib's crc32 (roasweep::crc32).
void BM_Crc32JournalRecord(benchmark::State& st) {
  std::string line;
  for (int i = 0; line.size() < 1306; ++i) line += "\tn:count_" + std::to_string(i) + "=0x1.98p+5";
  line.resize(1306);
  const bool zlib = st.range(0) == 1;
  st.SetLabel(zlib ? "zlib crc32" : "hand-written table");
  std::uint32_t c = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(line.data());
    c = zlib ? crc32(line) : rb::alt::crc32_table(line);
    benchmark::DoNotOptimize(c);
  }
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * 1306);
  st.counters["crc"] = c;  // the same for both
}
BENCHMARK(BM_Crc32JournalRecord)->Arg(0)->Arg(1);

// The equilibrium d of seed 000 (F_m(d)/m = g, models/pm_levitation.cpp make_plant) refined
// on the bracket that the 400-step scan finds, xtol 1e-12 m as there. Arg: 0 the engine's
// hand-written Brent (engine/roots.h), 1 Boost.Math TOMS 748 (bench/alternatives.h);
// range(1): magnet scale k ×10 (Fig. 7: 2 … 40).
void BM_EquilibriumRoot(benchmark::State& st) {
  pm::Params p;
  p.magnet_scale = st.range(1) / 10.0;
  const auto magnet = rb::pm_magnet(p);
  long evals = 0;
  const std::function<double(double)> f = [&](double w) {
    ++evals;
    return magnet->accel(w) - p.g_m_per_s2;
  };
  double a = magnet->w_min(), b = a;
  for (int i = 1; i <= 400; ++i) {  // the scan of first_root_in
    b = magnet->w_min() + (magnet->w_max() - magnet->w_min()) * i / 400;
    if (f(a) * f(b) <= 0) break;
    a = b;
  }
  const bool lib = st.range(0) == 1;
  st.SetLabel(lib ? "boost toms748" : "hand-written brent");
  double d = 0;
  evals = 0;
  for (auto _ : st) {
    d = lib ? rb::alt::toms748_root(f, a, b, 1e-12) : brent_root(f, a, b, 1e-12);
    benchmark::DoNotOptimize(d);
  }
  st.counters["f_evals"] = static_cast<double>(evals) / static_cast<double>(st.iterations());
  st.counters["d_mm"] = d * 1e3;
}
BENCHMARK(BM_EquilibriumRoot)->ArgsProduct({{0, 1}, {2, 10, 40}});

// The β refinement of optimize_tuning (engine/tuning.cpp): golden section against Boost.Math's
// brent_find_minima, on the real objective P(log10 β) = min(x_L, x_H) of seed 000 (−1 where
// T(β) > T_s), each evaluation a settling run plus an ROA' search without interval check,
// cold (no warm start), on the bracket [grid[best−1], grid[best+1]] of optimize_tuning's
// grid (2 per decade over [1e-10, 1e-2]). Golden section to a bracket of log10_tol = 0.02,
// as optimize_tuning; Brent in u = log10 β − (bracket centre) ∈ [−0.5, 0.5] with `bits`
// 8 or 9 (its final bracket is then at most 0.023 or 0.012 decades, at least 0.008 or
// 0.004). Reported only: the decision is the lead's (bench/README.md, Libraries).
// Arg 0: 0 golden section, 8 or 9 Brent with that many bits; Arg 1: medium.
struct BetaObjective {
  const System& system;
  Integrator integ;
  IntegratorOptions io;
  RoaOptions fast = bench::plain_roa();
  TuningOptions to;
  std::map<double, double> seen;  // log10 β → P; repeated points are not evaluated again
  explicit BetaObjective(const System& s) : system(s) { fast.check_interval = false; }
  double operator()(double lg) {
    if (const auto it = seen.find(lg); it != seen.end()) return it->second;
    const auto loop = system.close(std::pow(10.0, lg));
    double p = -1.0;
    if (settling_time(*loop, integ, io, to.settling) <= to.settling_max_s) {
      const RoaResult r = find_roa(*loop, integ, io, fast);
      p = std::min(r.low.boundary, r.high.boundary);
    }
    return seen[lg] = p;
  }
  // Best of everything evaluated (ties: the smaller β), as optimize_tuning.
  std::pair<double, double> best() const {
    std::pair<double, double> b{0.0, -2.0};
    for (const auto& [lg, p] : seen)
      if (p > b.second) b = {lg, p};
    return b;
  }
};

void BM_BetaRefinement(benchmark::State& st) {
  const std::string& medium = kMedia[st.range(1)];
  const int bits = static_cast<int>(st.range(0));
  st.SetLabel(medium + (bits ? ", boost brent_find_minima bits " + std::to_string(bits) : ", golden section"));
  const ModelSpec& spec = find_model("pm_levitation");
  const auto system = spec.build(rb::pm_params(medium), rb::data());
  const TuningOptions to;
  const double a = std::log10(to.lo), b = std::log10(to.hi);
  const int n = static_cast<int>(std::ceil((b - a) * to.grid_per_decade)) + 1;
  BetaObjective obj(*system);
  int best = 0;
  for (int i = 0; i < n; ++i)
    if (obj(a + (b - a) * i / (n - 1)) > obj(a + (b - a) * best / (n - 1))) best = i;
  const std::map<double, double> grid = obj.seen;
  const double lo0 = a + (b - a) * std::max(0, best - 1) / (n - 1);
  const double hi0 = a + (b - a) * std::min(n - 1, best + 1) / (n - 1);
  std::size_t evals = 0;
  std::pair<double, double> result;
  for (auto _ : st) {
    obj.seen = grid;  // the grid's evaluations, then the refinement's
    if (bits == 0) {
      const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
      double lo = lo0, hi = hi0, c = hi - gr * (hi - lo), d = lo + gr * (hi - lo);
      double pc = obj(c), pd = obj(d);
      while (hi - lo > to.log10_tol) {
        if (pc >= pd) {
          hi = d, d = c, pd = pc, c = hi - gr * (hi - lo), pc = obj(c);
        } else {
          lo = c, c = d, pc = pd, d = lo + gr * (hi - lo), pd = obj(d);
        }
      }
    } else {
      const double mid = 0.5 * (lo0 + hi0);
      std::uintmax_t iters = 100;
      boost::math::tools::brent_find_minima([&](double u) { return -obj(mid + u); }, lo0 - mid,
                                            hi0 - mid, bits, iters);
    }
    evals = obj.seen.size() - grid.size();
    result = obj.best();
  }
  st.counters["grid_evals"] = static_cast<double>(grid.size());
  st.counters["refine_evals"] = static_cast<double>(evals);
  st.counters["beta"] = std::pow(10.0, result.first);
  st.counters["P_mm"] = result.second * 1e3;
}
BENCHMARK(BM_BetaRefinement)
    ->ArgsProduct({{0, 8, 9}, {0, 1, 2}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
