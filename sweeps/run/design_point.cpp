#include "sweeps/run/design_point.h"

#include <omp.h>

#include <chrono>
#include <cmath>

#include "engine/error.h"
#include "engine/roa_search.h"
#include "engine/text.h"
#include "sweeps/run/analysis_run.h"

namespace roasweep {

const std::vector<DesignObjectiveInfo>& design_objectives() {
  static const std::vector<DesignObjectiveInfo> o = {
      {"P", AnalysisKind::roa, "sample",
       "P = min(x_L, x_H) of ROA' (the bisected boundaries: converging to within the bisection tolerance)"},
      {"slice_area", AnalysisKind::slice, "sample",
       "the area of the [analysis] ray slice's boundary polygon (rays' boundaries sampled; not a bound)"},
      {"min_lost_displacement", AnalysisKind::min_displacement, "upper_bound",
       "the [analysis] smallest lost displacement, scaled (an upper bound on the true smallest: sampled "
       "directions and local searches)"},
      {"basin_fraction", AnalysisKind::basin_fraction, "sample",
       "the [analysis] basin fraction (a Monte Carlo sample), in the tuned controller's box for every candidate"},
      {"certified", AnalysisKind::roa, "lower_bound",
       "the certified inner interval's min side (a proof by interval arithmetic: a lower bound on P)"},
  };
  return o;
}

const DesignObjectiveInfo& design_objective_info(const std::string& name, const std::string& key) {
  std::vector<std::string> names;
  for (const DesignObjectiveInfo& o : design_objectives()) {
    if (o.name == name) return o;
    names.push_back(o.name);
  }
  throw InputError(key + " = '" + name + "' is not one of: " + join(names));
}

void apply_design_objective(SolveSettings& st, const std::string& objective, const std::string& key) {
  const DesignObjectiveInfo& o = design_objective_info(objective, key);
  if (o.analysis != AnalysisKind::roa) {
    if (st.analysis.kind == AnalysisKind::roa) st.analysis.kind = o.analysis;
    if (st.analysis.kind != o.analysis)
      throw InputError(key + " = " + o.name + " is measured by analysis = " + analysis_name(o.analysis) +
                       " (or leave analysis out: roa, the default, becomes " + analysis_name(o.analysis) +
                       "); analysis = " + analysis_name(st.analysis.kind) + " is given");
  }
  if (o.name == "certified" && !st.roa.certify)
    throw InputError(key + " = certified maximises the certified interval: it needs certify = true (the default)");
}

std::optional<std::string> implied_analysis(const std::string& objective, bool analysis_given) {
  const DesignObjectiveInfo& o = design_objective_info(objective);
  if (o.analysis == AnalysisKind::roa || analysis_given) return std::nullopt;
  return std::string(analysis_name(o.analysis));
}

double objective_value(const std::string& objective, const PointResult& r) {
  if (objective == "P") return r.roa.payoff();
  if (objective == "certified") return r.roa.certified ? std::min(r.roa.certified->low, r.roa.certified->high) : 0.0;
  if (!r.region) return NAN;
  if (objective == "slice_area") return r.region->slice_area;
  if (objective == "min_lost_displacement") return r.region->min_displacement;
  if (objective == "basin_fraction") return r.region->basin_fraction;
  return NAN;
}

namespace {

// The value of the objective for a candidate loop, as the reported result measures it: the
// analysis of solve_point (run_point_analysis: classifying options, serially on the job's
// Integrator) or the certificate of find_roa.
DesignObjective objective_function(const std::string& objective, const SolveSettings& st) {
  if (objective == "certified") {
    const RoaOptions ro = st.roa;
    return [ro](const ClosedLoop& loop, Integrator&, OutcomeCounts&) {
      const std::optional<CertifiedInterval> c = certified_interval(loop, ro);
      return c ? std::min(c->low, c->high) : 0.0;
    };
  }
  const AnalysisSettings a = st.analysis;
  const IntegratorOptions iopt = classifying_options(st.integ, st.roa);
  return [a, iopt, objective](const ClosedLoop& loop, Integrator& integ, OutcomeCounts& counts) {
    const AnalysisRun run = run_analysis(loop, a, iopt, RegionExec{0, &integ});
    counts += run.summary.counts;
    PointResult p;
    p.region = run.summary;
    const double v = objective_value(objective, p);
    return std::isfinite(v) ? v : 0.0;
  };
}

// The margin's unit: what one tolerance of the measurement moves the objective by.
double objective_resolution(const std::string& objective, const SolveSettings& st, const PointResult& tuned) {
  if (objective == "certified") return st.roa.tol;
  if (objective == "min_lost_displacement") return st.analysis.search.tol;
  if (objective == "basin_fraction") return 1.0 / static_cast<double>(st.analysis.basin_samples);
  // slice_area: what a circle of the tuned slice's scaled area gains when its radius grows by
  // one ray tolerance, 2 sqrt(pi A) tol, in SI (x the two reference magnitudes).
  const double tol = st.analysis.search.tol;
  double a = tuned.region ? tuned.region->slice_area_scaled : NAN;
  if (!(a > 0) || !std::isfinite(a)) a = 0.0;
  const double scaled = std::max(2.0 * std::sqrt(M_PI * a) * tol, tol * tol);
  const double si_per_scaled = tuned.region && tuned.region->slice_area_scaled > 0
                                   ? tuned.region->slice_area / tuned.region->slice_area_scaled
                                   : 1.0;
  return scaled * si_per_scaled;
}

}  // namespace

RoaOptions design_inner_roa(const RoaOptions& roa) {
  RoaOptions r = roa;
  r.certify = false;
  r.check_interval = false;
  return r;
}

DesignReport design_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                          const SolveSettings& given, const DesignOptions& dopt) {
  return design_point(spec, *spec.build(params, data), params, data, given, dopt);
}

DesignReport design_point(const ModelSpec& spec, const System& system, const ParamValues& params,
                          const DataSource& data, const SolveSettings& given, const DesignOptions& dopt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!given.gains.empty()) throw InputError("design: gains are given; the design chooses them (leave gains out)");
  SolveSettings st = given;
  apply_design_objective(st, dopt.objective);
  const std::string& objective = dopt.objective;
  const bool by_p = objective == "P";
  DesignReport rep;
  rep.objective = objective;
  rep.threads = dopt.threads > 0 ? dopt.threads : omp_get_max_threads();
  Integrator integ;
  rep.tuned = solve_point(spec, system, params, data, st, integ);
  if (objective == "certified" && !rep.tuned.roa.certified)
    throw InputError("objective = certified: model " + spec.name + " proves no certified interval at this point");
  // Every candidate's basin fraction is measured in one box: the tuned controller's (its
  // default box from its ROA', or the one given).
  if (objective == "basin_fraction" && st.analysis.basin_low.empty() && rep.tuned.region &&
      !rep.tuned.region->basin_box_low.empty()) {
    st.analysis.basin_low = rep.tuned.region->basin_box_low;
    st.analysis.basin_high = rep.tuned.region->basin_box_high;
  }
  const std::optional<DesignSpace> space = system.design_space(rep.tuned.tunable ? rep.tuned.tuning : 0.0);
  if (!space) throw InputError("design: model " + spec.name + " has no controller design space");
  rep.space = *space;

  DesignProblem pb;
  pb.names = space->names;
  pb.lo = space->lo;
  pb.hi = space->hi;
  pb.start = space->start;
  // Seeds: the model's own family at tunings a half and a whole decade either side of the
  // tuned one (a design space contains the family: its start at that tuning). Near a
  // binding settling constraint the tuned point may have no improving direction, while a
  // faster member of the family does (corn syrup, docs/design.md).
  if (rep.tuned.tunable && spec.tuning)
    for (double f : {-1.0, -0.5, 0.5, 1.0}) {
      const double th = rep.tuned.tuning * std::pow(10.0, f);
      if (!(th > spec.tuning->min && th <= spec.tuning->max)) continue;
      if (const auto sp = system.design_space(th)) pb.seeds.push_back(sp->start);
    }
  pb.make = [&system](const std::vector<double>& z) { return system.close_gains(system.design_gains(z)); };
  if (!by_p) {
    pb.objective = objective_function(objective, st);
    pb.resolution = objective_resolution(objective, st, rep.tuned);
    rep.objective_resolution = pb.resolution;
  } else {
    rep.objective_resolution = st.roa.tol;
  }
  rep.search = optimize_design(pb, st.integ, design_inner_roa(st.roa), st.tuning, dopt);

  rep.kept_tuned = rep.search.z == pb.start;
  const std::vector<double>& tuned_gains = rep.tuned.gains;
  rep.gains = rep.kept_tuned ? tuned_gains : system.design_gains(rep.search.z);
  SolveSettings ds = st;
  ds.gains = rep.gains;
  rep.design = solve_point(spec, system, params, data, ds, integ);
  // Never worse than the tuned controller: a candidate that won on the inner search but not
  // on the full one (certified start, extended runs) gives way to the incumbent. A design
  // needs a feasible controller; the tuned one counts only when it is feasible.
  const bool tuned_ok = rep.tuned.feasible;
  auto value = [&](const PointResult& p) {
    const double v = objective_value(objective, p);
    return std::isfinite(v) ? v : -INFINITY;
  };
  if (!rep.kept_tuned && tuned_ok && (!rep.design.feasible || value(rep.design) <= value(rep.tuned))) {
    rep.fell_back = true;
    rep.gains = tuned_gains;
    ds.gains = rep.gains;
    rep.design = solve_point(spec, system, params, data, ds, integ);
  }
  rep.tuned_objective = objective_value(objective, rep.tuned);
  rep.design_objective = objective_value(objective, rep.design);
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep.design.wall_s = rep.wall_s;
  return rep;
}

void check_design_tolerances(const ClosedLoop& loop, const SolveSettings& st, Integrator& integ, PointResult& r) {
  if (!r.design) r.design.emplace();
  DesignSummary& d = *r.design;
  Perturbation p{"tolerances /100", nullptr, st.integ};
  p.iopt.rtol /= 100.0;
  p.iopt.atol /= 100.0;
  RoaOptions ro = design_inner_roa(st.roa);
  ro.tol = st.roa.tol / 100.0;
  const RoaSensitivity s = roa_sensitivity(loop, r.roa, integ, p.iopt, ro, {p});
  r.counts += s.counts;
  d.checked = true;
  d.check_x_L = s.perturbations.at(0).low.boundary;
  d.check_x_H = s.perturbations.at(0).high.boundary;
  // The reported boundary is the last converging displacement of a bracket of width tol,
  // so the finer one lies within tol of it when the tolerances do not matter; tol/100 of
  // slack for the finer bracket itself.
  const double slack = st.roa.tol * 1.01;
  d.check_agrees = std::fabs(d.check_x_L - r.roa.low.boundary) <= slack &&
                   std::fabs(d.check_x_H - r.roa.high.boundary) <= slack;
}

PointResult solve_design_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                               const SolveSettings& st, Integrator& integ) {
  return solve_design_point(spec, *spec.build(params, data), params, data, st, integ);
}

PointResult solve_design_point(const ModelSpec& spec, const System& system, const ParamValues& params,
                               const DataSource& data, const SolveSettings& st, Integrator& integ) {
  SolveSettings inner = st;
  inner.design = false;
  const DesignReport rep = design_point(spec, system, params, data, inner, st.design_options);
  PointResult r = rep.design;
  DesignSummary d;
  d.objective = rep.objective;
  d.objective_is = design_objective_info(rep.objective).is;
  d.objective_value = rep.design_objective;
  d.tuned_objective_value = rep.tuned_objective;
  d.names = rep.space.names;
  d.z = rep.kept_tuned || rep.fell_back ? rep.space.start : rep.search.z;
  d.tuned_tuning = rep.tuned.tunable ? rep.tuned.tuning : std::nan("");
  d.tuned_feasible = rep.tuned.feasible;
  d.tuned_x_L = rep.tuned.roa.low.boundary;
  d.tuned_x_H = rep.tuned.roa.high.boundary;
  d.tuned_settling_s = rep.tuned.settling_s;
  d.tuned_status = rep.tuned.status;
  d.tuned_gains = rep.tuned.gains;
  d.candidates = static_cast<long>(rep.search.evaluations.size());
  d.rounds = static_cast<long>(rep.search.rounds.size());
  d.search_simulations = rep.search.counts.total();
  d.kept_tuned = rep.kept_tuned;
  d.fell_back = rep.fell_back;
  r.design = d;
  r.counts += rep.tuned.counts;
  r.counts += rep.search.counts;
  check_design_tolerances(*system.close_gains(rep.gains), st, integ, r);
  r.wall_s = rep.wall_s;
  return r;
}

PointResult solve_any_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                            const SolveSettings& st, Integrator& integ) {
  return solve_any_point(spec, *spec.build(params, data), params, data, st, integ);
}

PointResult solve_any_point(const ModelSpec& spec, const System& system, const ParamValues& params,
                            const DataSource& data, const SolveSettings& st, Integrator& integ) {
  return st.design ? solve_design_point(spec, system, params, data, st, integ)
                   : solve_point(spec, system, params, data, st, integ);
}

void refuse_design_tuning(const SolveSettings& st, const std::string& command, const std::string& instead) {
  if (st.design)
    throw InputError(command + ": tuning = design applies to roa, run and Python roa() (a designed point); " + instead);
}

}  // namespace roasweep
