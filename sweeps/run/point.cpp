#include "sweeps/run/point.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "engine/error.h"
#include "engine/text.h"
#include "sweeps/run/analysis_run.h"

namespace roasweep {

const std::vector<StatusBitInfo>& status_bits() {
  static const std::vector<StatusBitInfo> bits = {
      {kStatusSettlingInfeasible, "settling_infeasible",
       "no tuning in the bounds met the settling-time constraint"},
      {kStatusNotInterval, "not_interval", "the converging set along the line is not an interval"},
      {kStatusScanLimit, "scan_limit", "a side converged up to scan_max: its boundary is a lower bound"},
      {kStatusSolverFailure, "solver_failure", "some simulations ended in solver_failure (see message)", true},
      {kStatusError, "error", "the point could not be evaluated (see message)", true},
      {kStatusHorizonLimited, "horizon_limited",
       "a boundary was decided by a run still undecided at the horizon, or [analysis] runs ended undecided "
       "(counted as not converging; try extend_undecided or a longer horizon)"},
      {kStatusThresholdLimited, "threshold_limited",
       "a boundary was decided by a stop threshold (a distance cut, a travel bound), not by the closed loop"},
      {kStatusExtrapolated, "extrapolated",
       "a run inside ROA' left the model's valid range: the convergence claimed there rests on an extrapolated model"},
      {kStatusAssumptionSensitive, "assumption_sensitive",
       "a boundary moved by more than the bisection tolerance under a perturbed assumption"},
      {kStatusRegionLimited, "region_limited",
       "an [analysis] result is limited by what it looked at, not by the region: a slice ray converged up to "
       "ray_scan_max (the area is a lower bound), the grid's converged set reaches its box (the areas are of "
       "the part inside), no lost start up to ray_scan_max (min_displacement), or the basin box does not "
       "contain ROA' along the line"},
  };
  return bits;
}

int failing_status_bits() {
  int m = 0;
  for (const StatusBitInfo& b : status_bits())
    if (b.fails) m |= b.bit;
  return m;
}

int parse_fail_on(const std::string& text, const std::string& flag) {
  std::vector<std::string> names{"any"};
  for (const StatusBitInfo& b : status_bits()) names.push_back(b.name);
  int m = 0;
  if (text.empty()) return 0;  // not given: the failing flags alone
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    std::string name = text.substr(start, comma - start);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    start = comma + 1;
    if (name == "any") {
      for (const StatusBitInfo& b : status_bits()) m |= b.bit;
      continue;
    }
    const auto it = std::find_if(status_bits().begin(), status_bits().end(),
                                 [&](const StatusBitInfo& b) { return name == b.name; });
    if (it == status_bits().end())
      throw InputError(flag + " '" + text + "': '" + name + "' is not a status flag" + did_you_mean(name, names) +
                       "; allowed: " + join(names));
    m |= it->bit;
  }
  return m;
}

int exit_status_for(int status, int fail_on) { return (status & (failing_status_bits() | fail_on)) != 0 ? 1 : 0; }

std::string status_exit_help() {
  std::vector<std::string> fail, info;
  std::string t = "Status flags of a point (in the result's status; '" + std::string("exit 1") +
                  "': the point has no valid result):";
  for (const StatusBitInfo& b : status_bits()) {
    (b.fails ? fail : info).push_back(b.name);
    t += "\n  " + std::string(b.name) + (b.fails ? " (exit 1)" : "") + ": " + b.meaning;
  }
  return t + "\nExit status: 0 completed (flags that qualify a valid result are information: " + join(info) +
         "), 1 a point has no valid result (" + join(fail) +
         ") or carries a flag named by --fail-on, 2 bad input, 3 internal error.";
}

std::string status_text(int s) {
  if (s == kStatusOk) return "ok";
  std::string t;
  for (const StatusBitInfo& b : status_bits())
    if (s & b.bit) t += (t.empty() ? "" : "+") + std::string(b.name);
  return t;
}

const std::vector<OptionField<SolveSettings>>& SolveSettings::fields() {
  static const std::vector<OptionField<SolveSettings>> f = {
      {"max_simulations", &SolveSettings::max_simulations, {1, 1e15}},
  };
  return f;
}

std::optional<OptionViolation> SolveSettings::IsValid() const {
  if (auto v = check_fields(*this, fields(), "SolveSettings")) return v;
  if (auto v = integ.IsValid()) return v->within("SolveSettings", "integ");
  if (auto v = roa.IsValid()) return v->within("SolveSettings", "roa");
  if (auto v = tuning.IsValid()) return v->within("SolveSettings", "tuning");
  if (design)
    if (auto v = design_options.IsValid()) return v->within("SolveSettings", "design_options");
  return std::nullopt;
}

SolveSettings default_settings(const ModelSpec& spec) {
  SolveSettings s;
  s.roa.scan_step = spec.default_scan_step;
  s.roa.scan_max = spec.default_scan_max;
  s.roa.tol = spec.default_tol;
  if (spec.tuning) {
    s.tuning.lo = spec.tuning->default_lo;
    s.tuning.hi = spec.tuning->default_hi;
  }
  return s;
}

PointResult solve_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                        const SolveSettings& st, Integrator& integ) {
  return solve_point(spec, *spec.build(params, data), params, data, st, integ);
}

PointResult solve_point(const ModelSpec& spec, const System& system, const ParamValues& params,
                        const DataSource& data, const SolveSettings& st, Integrator& integ) {
  const auto t0 = std::chrono::steady_clock::now();
  PointResult pr;
  pr.derived = system.derived();
  if (pr.derived.size() != spec.derived.size())
    throw std::logic_error("model " + spec.name + ": System::derived() gives " + std::to_string(pr.derived.size()) +
                           " values for the " + std::to_string(spec.derived.size()) + " quantities of ModelSpec::derived");
  pr.paper = system.paper_roa();
  const auto& tspec = spec.tuning;
  pr.tunable = tspec.has_value();
  // A tuning value the controller cannot be built for (e.g. no stabilising LQR solution)
  // is the user's input, named with its value.
  LoopFactory make = [&](double th) -> std::shared_ptr<const ClosedLoop> {
    try {
      return system.close(th);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError((tspec ? tspec->name : std::string("tuning")) + " = " + fmt_num(th, "%g") +
                       ": no controller for this value (" + e.what() + ")");
    }
  };
  TuningResult tr;
  if (!st.gains.empty()) {  // the controller given by its gains: no tuning
    const auto loop = system.close_gains(st.gains);
    make = [loop](double) { return loop; };
    pr.tunable = false;
  }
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
  pr.gains = st.gains.empty() ? system.gains(tr.theta) : st.gains;
  if (!st.gains.empty()) pr.tuning = std::nan("");
  {
    const auto loop = make(tr.theta);
    pr.convergence = loop->describe_convergence();
    pr.valid_range = loop->describe_valid_range();
  }
  if (!tr.feasible) pr.status |= kStatusSettlingInfeasible;
  if ((pr.roa.low.interval && !*pr.roa.low.interval) || (pr.roa.high.interval && !*pr.roa.high.interval))
    pr.status |= kStatusNotInterval;
  if (pr.roa.low.limited || pr.roa.high.limited) pr.status |= kStatusScanLimit;
  if (pr.roa.horizon_limited()) pr.status |= kStatusHorizonLimited;
  if (pr.roa.threshold_limited()) pr.status |= kStatusThresholdLimited;
  // The interval's claim (these displacements converge) rests on the model outside its valid
  // range when a run inside it left the range. A deciding run that left it on its way to a
  // capture is reported per side (x_L_extrapolated), not flagged: sensitivity to the capture
  // threshold tests that decision.
  for (const RoaSide* s : {&pr.roa.low, &pr.roa.high})
    if (s->inside_left_valid_range) pr.status |= kStatusExtrapolated;
  if (st.sensitivity) {
    std::vector<Perturbation> perturb = solver_perturbations(st.integ);
    for (Perturbation& p : assumption_perturbations(spec, params, data, tr.theta, st.integ,
                                                          st.gains.empty() ? nullptr : &st.gains)) perturb.push_back(p);
    RoaOptions ro = st.roa;
    ro.certify = false;
    pr.sensitivity = roa_sensitivity(*make(tr.theta), pr.roa, integ, st.integ, ro, perturb);
    pr.counts += pr.sensitivity->counts;
    if (pr.sensitivity->assumption_sensitive) pr.status |= kStatusAssumptionSensitive;
  }
  if (pr.counts[Outcome::solver_failure] > 0) {
    pr.status |= kStatusSolverFailure;
    pr.solver_message = pr.counts.first_failure;
  }
  run_point_analysis(*make(tr.theta), st, integ, pr);  // [analysis] at the tuning used
  pr.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return pr;
}

}  // namespace roasweep
