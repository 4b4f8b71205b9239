#include "sweeps/cli_common.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include "engine/error.h"
#include "models/registry.h"

namespace roasweep {

double parse_number(const std::string& text, const std::string& what) {
  const char* s = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !std::isfinite(v) || errno == ERANGE)
    throw InputError(what + ": '" + text + "' is not a finite number");
  return v;
}

void add_model_options(CLI::App& app, ModelArgs& args) {
  std::ostringstream names;
  for (const ModelSpec* m : models()) names << (names.tellp() > 0 ? ", " : "") << m->name;
  app.add_option("--model", args.model, "model: " + names.str())->capture_default_str();
  // One flag per distinct parameter name over all models, grouped in --help by the set of
  // models that have it (so each group heading says exactly which models accept it).
  std::set<std::string> seen;
  for (const ModelSpec* m : models()) {
    for (const ParamSpec& p : m->params) {
      const std::string flag = p.cli_flag();
      if (!seen.insert(flag).second) continue;
      std::string owners;
      for (const ModelSpec* o : models())
        for (const ParamSpec& q : o->params)
          if (q.cli_flag() == flag) owners += (owners.empty() ? "" : ", ") + o->name;
      std::string help = p.help;
      if (p.kind == ParamSpec::Kind::number) {
        help += " [" + (p.unit.empty() ? std::string("dimensionless") : p.unit) + "; range " +
                p.range_text();
        if (!std::isnan(p.default_value)) {
          std::ostringstream d;
          d << p.default_value;
          help += "; default " + d.str();
        }
        help += "]";
      } else {
        help += " [default " + p.default_text + "]";
      }
      std::string metavar = p.unit.empty() ? "VALUE" : p.unit;
      if (p.kind == ParamSpec::Kind::text) metavar = "TEXT";
      app.add_option_function<std::string>(
             flag, [&args, flag](const std::string& v) { args.raw[flag] = v; }, help)
          ->type_name(metavar)
          ->group("Model parameters of " + owners);
    }
  }
}

ParamValues resolve_model_args(const ModelArgs& args, const ModelSpec& spec) {
  ParamValues v = default_params(spec);
  for (const auto& [flag, text] : args.raw) {
    const ParamSpec* p = nullptr;
    for (const ParamSpec& q : spec.params)
      if (q.cli_flag() == flag) p = &q;
    if (!p) throw InputError(flag + " is not a parameter of model '" + spec.name + "'");
    if (p->kind == ParamSpec::Kind::text) {
      if (text.empty()) throw InputError(flag + ": empty value");
      v.set_text(p->name, text);
      continue;
    }
    const double user = parse_number(text, flag);
    if (!p->in_range(user)) {
      std::ostringstream os;
      os << flag << " = " << text << " is out of range; allowed " << p->range_text();
      throw InputError(os.str());
    }
    v.set_number(p->name, user * p->si_per_unit);
  }
  return v;
}

void add_solver_options(CLI::App& app, SolverArgs& a) {
  const std::string g = "Simulation and search";
  app.add_option("--rtol", a.rtol, "CVODE relative tolerance")->capture_default_str()->group(g)
      ->check(CLI::Range(1e-14, 1e-1));
  app.add_option("--atol", a.atol, "CVODE absolute tolerance (SI units of the state)")
      ->capture_default_str()->group(g)->check(CLI::Range(1e-20, 1.0));
  app.add_option("--horizon", a.horizon_s, "simulation horizon, s (undecided beyond)")
      ->capture_default_str()->group(g)->check(CLI::Range(1e-6, 1e6));
  app.add_option("--method", a.method, "integration method: auto, bdf, adams")
      ->capture_default_str()->group(g)->check(CLI::IsMember({"auto", "bdf", "adams"}));
  app.add_option("--max-steps", a.max_steps, "CVODE internal step budget per simulation")
      ->capture_default_str()->group(g)->check(CLI::Range(1L, 1000000000L));
  app.add_option("--tol-mm", a.tol_mm, "ROA' bisection tolerance, mm [model default: 0.01]")
      ->group(g)->check(CLI::Range(1e-9, 1e3));
  app.add_option("--scan-step-mm", a.scan_step_mm, "ROA' scan resolution, mm [model default: 0.25]")
      ->group(g)->check(CLI::Range(1e-9, 1e3));
  app.add_option("--scan-max-mm", a.scan_max_mm, "largest displacement tried per side, mm [model default: 50]")
      ->group(g)->check(CLI::Range(1e-9, 1e4));
  const std::string t = "Controller tuning";
  app.add_option("--beta", a.tuning_text, "fixed tuning parameter beta of the LQR cost (8), > 0")
      ->group(t);
  app.add_flag("--optimize-beta", a.optimize_flag,
               "maximise P = min(x_L, x_H) over beta subject to the settling time (default)")
      ->group(t);
  app.add_option("--beta-min", a.tuning_min, "lower bound of the beta search")
      ->capture_default_str()->group(t)->check(CLI::Range(1e-300, 1e300));
  app.add_option("--beta-max", a.tuning_max, "upper bound of the beta search")
      ->capture_default_str()->group(t)->check(CLI::Range(1e-300, 1e300));
  app.add_option("--settling-max", a.settling_max_s, "settling-time constraint T_s, s")
      ->capture_default_str()->group(t)->check(CLI::Range(1e-6, 1e6));
  app.add_option("--settling-x0-mm", a.settling_x0_mm,
                 "initial displacement of the settling-time run, mm")
      ->capture_default_str()->group(t)->check(CLI::Range(1e-9, 1e3));
}

SolveSettings resolve_solver_args(const SolverArgs& a, const ModelSpec& spec, const CLI::App&) {
  SolveSettings s = default_settings(spec);
  s.integ.rtol = a.rtol;
  s.integ.atol = a.atol;
  s.integ.horizon_s = a.horizon_s;
  s.integ.max_steps = a.max_steps;
  s.integ.method = a.method == "bdf" ? Method::bdf : a.method == "adams" ? Method::adams : Method::automatic;
  if (a.tol_mm > 0) s.roa.tol = a.tol_mm * 1e-3;
  if (a.scan_step_mm > 0) s.roa.scan_step = a.scan_step_mm * 1e-3;
  if (a.scan_max_mm > 0) s.roa.scan_max = a.scan_max_mm * 1e-3;
  if (s.roa.scan_step > s.roa.scan_max)
    throw InputError("--scan-step-mm must not exceed --scan-max-mm");
  if (!(a.tuning_min < a.tuning_max))
    throw InputError("--beta-min must be below --beta-max");
  s.tuning.lo = a.tuning_min;
  s.tuning.hi = a.tuning_max;
  s.tuning.settling_max_s = a.settling_max_s;
  s.tuning.settling.x0 = a.settling_x0_mm * 1e-3;
  if (!a.tuning_text.empty()) {
    if (a.optimize_flag) throw InputError("give either --beta or --optimize-beta, not both");
    const double b = parse_number(a.tuning_text, "--beta");
    if (!(b > 0)) throw InputError("--beta = " + a.tuning_text + " must be > 0");
    s.optimize = false;
    s.fixed_tuning = b;
  }
  return s;
}

}  // namespace roasweep
