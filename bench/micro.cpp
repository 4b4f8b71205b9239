// Google Benchmark microbenchmarks of the engine on seed 000 (bench/README.md).
//
//   build/release/bench/roasweep_micro [--benchmark_filter=REGEX] [--benchmark_repetitions=N]
//
// Set-up (data files, fit, LQR, closed loop, the Integrator) is outside the timed loops.
// Trajectory benchmarks report steps and rhs evaluations per run as counters.
#include <benchmark/benchmark.h>

#include <array>
#include <string>

#include "bench/common.h"
#include "bench/dp5.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "engine/tuning.h"
#include "models/pm_certificate.h"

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

// Exact Jacobian by forward-mode dual numbers (what CVODE's Newton iteration asks for).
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
  const RoaOptions ro;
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
  const RoaOptions ro;
  const TuningOptions to;
  TuningResult r;
  for (auto _ : st) {
    r = optimize_tuning(make, integ, io, ro, to);
    benchmark::DoNotOptimize(&r);
  }
  st.counters["simulations"] = static_cast<double>(r.counts.total());
  st.counters["beta"] = r.theta;
  st.counters["P_mm"] = r.roa.payoff() * 1e3;
}
BENCHMARK(BM_BetaOptimisation)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
