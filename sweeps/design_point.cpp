#include "sweeps/design_point.h"

#include <omp.h>

#include <chrono>
#include <cmath>

#include "engine/error.h"
#include "engine/roa_search.h"

namespace roasweep {

RoaOptions design_inner_roa(const RoaOptions& roa) {
  RoaOptions r = roa;
  r.certify = false;
  r.check_interval = false;
  return r;
}

DesignReport design_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                          const SolveSettings& st, const DesignOptions& dopt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!st.gains.empty()) throw InputError("design: gains are given; the design chooses them (leave gains out)");
  const auto system = spec.build(params, data);
  DesignReport rep;
  rep.threads = dopt.threads > 0 ? dopt.threads : omp_get_max_threads();
  Integrator integ;
  rep.tuned = solve_point(spec, params, data, st, integ);
  const std::optional<DesignSpace> space = system->design_space(rep.tuned.tunable ? rep.tuned.tuning : 0.0);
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
      if (const auto sp = system->design_space(th)) pb.seeds.push_back(sp->start);
    }
  const System& sys = *system;
  pb.make = [&sys](const std::vector<double>& z) { return sys.close_gains(sys.design_gains(z)); };
  rep.search = optimize_design(pb, st.integ, design_inner_roa(st.roa), st.tuning, dopt);

  rep.kept_tuned = rep.search.z == pb.start;
  const std::vector<double>& tuned_gains = rep.tuned.gains;
  rep.gains = rep.kept_tuned ? tuned_gains : system->design_gains(rep.search.z);
  SolveSettings ds = st;
  ds.gains = rep.gains;
  rep.design = solve_point(spec, params, data, ds, integ);
  // Never worse than the tuned controller: a candidate that won on the inner search but not
  // on the full one (certified start, extended runs) gives way to the incumbent. A design
  // needs a feasible controller; the tuned one counts only when it is feasible.
  const bool tuned_ok = rep.tuned.feasible;
  if (!rep.kept_tuned && tuned_ok &&
      (!rep.design.feasible || rep.design.roa.payoff() <= rep.tuned.roa.payoff())) {
    rep.fell_back = true;
    rep.gains = tuned_gains;
    ds.gains = rep.gains;
    rep.design = solve_point(spec, params, data, ds, integ);
  }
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
  SolveSettings inner = st;
  inner.design = false;
  const DesignReport rep = design_point(spec, params, data, inner, st.design_options);
  PointResult r = rep.design;
  DesignSummary d;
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
  {
    const auto system = spec.build(params, data);
    check_design_tolerances(*system->close_gains(rep.gains), st, integ, r);
  }
  r.wall_s = rep.wall_s;
  return r;
}

PointResult solve_any_point(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                            const SolveSettings& st, Integrator& integ) {
  return st.design ? solve_design_point(spec, params, data, st, integ) : solve_point(spec, params, data, st, integ);
}

void refuse_design_tuning(const SolveSettings& st, const std::string& command, const std::string& instead) {
  if (st.design)
    throw InputError(command + ": tuning = design applies to roa, run and Python roa() (a designed point); " + instead);
}

}  // namespace roasweep
