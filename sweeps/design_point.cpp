#include "sweeps/design_point.h"

#include <omp.h>

#include <chrono>
#include <cmath>

#include "engine/error.h"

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

}  // namespace roasweep
