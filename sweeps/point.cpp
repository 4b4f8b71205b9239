#include "sweeps/point.h"

#include <chrono>

#include "engine/error.h"

namespace roasweep {

std::string status_text(int s) {
  if (s == kStatusOk) return "ok";
  std::string t;
  auto add = [&](int bit, const char* name) {
    if (s & bit) t += (t.empty() ? "" : "+") + std::string(name);
  };
  add(kStatusSettlingInfeasible, "settling_infeasible");
  add(kStatusNotInterval, "not_interval");
  add(kStatusScanLimit, "scan_limit");
  add(kStatusSolverFailure, "solver_failure");
  add(kStatusError, "error");
  return t;
}

SolveSettings default_settings(const ModelSpec& spec) {
  SolveSettings s;
  s.roa.scan_step = spec.default_scan_step;
  s.roa.scan_max = spec.default_scan_max;
  s.roa.tol = spec.default_tol;
  return s;
}

PointResult solve_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                        const SolveSettings& st, Integrator& integ) {
  const auto t0 = std::chrono::steady_clock::now();
  PointResult pr;
  const auto system = spec.build(params, data);
  pr.derived = system->derived();
  pr.paper = system->paper_roa();
  const auto tspec = system->tuning();
  pr.tunable = tspec.has_value();
  LoopFactory make = [&](double th) { return system->close(th); };
  TuningResult tr;
  if (pr.tunable) pr.tuning_name = tspec->name;
  pr.optimized = pr.tunable && st.optimize;
  if (pr.tunable && st.optimize) {
    TuningOptions to = st.tuning;
    tr = optimize_tuning(make, integ, st.integ, st.roa, to);
  } else {
    const double th = pr.tunable ? (st.fixed_tuning > 0 ? st.fixed_tuning : tspec->default_fixed) : 0.0;
    tr = evaluate_fixed(make, th, integ, st.integ, st.roa, st.tuning);
  }
  pr.tuning = tr.theta;
  pr.feasible = tr.feasible;
  pr.settling_s = tr.settling_s;
  pr.roa = tr.roa;
  pr.counts = tr.counts;
  pr.gains = system->gains(tr.theta);
  pr.convergence = system->close(tr.theta)->describe_convergence();
  if (!tr.feasible) pr.status |= kStatusSettlingInfeasible;
  if ((pr.roa.low.interval && !*pr.roa.low.interval) || (pr.roa.high.interval && !*pr.roa.high.interval))
    pr.status |= kStatusNotInterval;
  if (pr.roa.low.limited || pr.roa.high.limited) pr.status |= kStatusScanLimit;
  if (pr.counts[Outcome::solver_failure] > 0) {
    pr.status |= kStatusSolverFailure;
    pr.solver_message = pr.counts.first_failure;
  }
  pr.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return pr;
}

}  // namespace roasweep
