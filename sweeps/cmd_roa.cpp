// `roasweep roa`: ROA' of one configuration, human-readable or --json.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "engine/error.h"
#include "models/registry.h"
#include "sweeps/commands.h"
#include "sweeps/data_files.h"
#include "sweeps/json.h"

namespace roasweep {

namespace {

struct RoaCmd {
  ModelArgs model;
  SolverArgs solver;
  bool json = false;
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string side_note(const RoaSide& s) {
  std::string n;
  if (s.limited) n += " (converged up to the scan limit: a lower bound)";
  if (s.interval && !*s.interval)
    n += " (NOT an interval: x0 = " + fmt("%.3f", s.first_gap * 1e3) + " mm breaks it)";
  return n;
}

}  // namespace

void print_point_json(const ModelSpec& spec, const ParamValues& params, const PointResult& r,
                      std::ostream& os) {
  json::Object o;
  o.str("model", spec.name);
  for (const auto& [k, v] : params.texts())
    if (k != "field_data") o.str(k, v);
  for (const Quantity& q : r.derived) o.num(q.key, q.value * q.display_scale);
  o.nums("gains", r.gains);
  o.num("beta", r.tunable ? r.tuning : NAN);
  o.boolean("beta_optimized", r.optimized);
  o.str("tuning_name", r.tunable ? r.tuning_name : "");
  o.num("x_L_mm", r.roa.low.boundary * 1e3);
  o.num("x_H_mm", r.roa.high.boundary * 1e3);
  o.num("P_mm", r.roa.payoff() * 1e3);
  o.raw("interval", r.roa.low.interval && r.roa.high.interval
                        ? std::string(*r.roa.low.interval && *r.roa.high.interval ? "true" : "false")
                        : "null");
  o.num("settling_time_s", r.settling_s);
  o.boolean("settling_feasible", r.feasible);
  o.integer("simulations", r.counts.total());
  json::Object oc;
  for (int i = 0; i < kNumOutcomes; ++i)
    oc.integer(std::string(outcome_name(static_cast<Outcome>(i))), r.counts.n[i]);
  o.raw("outcomes", oc.compact());
  o.str("status", status_text(r.status));
  if (!r.solver_message.empty()) o.str("solver_message", r.solver_message);
  if (r.paper) {
    o.num("paper_x_L_mm", r.paper->x_L * 1e3);
    o.num("paper_x_H_mm", r.paper->x_H * 1e3);
    o.str("paper_source", r.paper->source);
  }
  o.str("convergence", r.convergence);
  o.num("wall_s", r.wall_s);
  os << o.dump() << "\n";
}

void print_point_text(const ModelSpec& spec, const ParamValues& params, const PointResult& r,
                      const SolveSettings& st, std::ostream& os) {
  auto line = [&](const std::string& k, const std::string& v) {
    os << "  " << k << std::string(k.size() < 18 ? 18 - k.size() : 1, ' ') << v << "\n";
  };
  os << "roasweep roa: " << spec.name << " (" << spec.source << ")\n";
  for (const auto& [k, v] : params.texts())
    if (k != "field_data" || params.is_explicit(k)) line(k, v);
  for (const Quantity& q : r.derived)
    line(q.name, fmt("%.6g", q.value * q.display_scale) + " " + q.display_unit);
  if (r.tunable) {
    std::string how = st.optimize ? " (optimised over [" + fmt("%.3g", st.tuning.lo) + ", " +
                                        fmt("%.3g", st.tuning.hi) + "], T_s <= " +
                                        fmt("%.3g", st.tuning.settling_max_s) + " s)"
                                  : " (fixed)";
    line("beta", fmt("%.6g", r.tuning) + how);
  }
  std::string g;
  for (std::size_t i = 0; i < r.gains.size(); ++i)
    g += (i ? ", " : "") + fmt("%.10g", r.gains[i]);
  line("gains", "(" + g + ")");
  line("ROA'", "[-" + fmt("%.3f", r.roa.low.boundary * 1e3) + ", " +
                   fmt("%.3f", r.roa.high.boundary * 1e3) + "] mm  (tolerance " +
                   fmt("%.3g", st.roa.tol * 1e3) + " mm)");
  if (!side_note(r.roa.low).empty()) line("  x_L note", side_note(r.roa.low));
  if (!side_note(r.roa.high).empty()) line("  x_H note", side_note(r.roa.high));
  if (r.paper)
    line("paper", "[-" + fmt("%.1f", r.paper->x_L * 1e3) + ", " + fmt("%.1f", r.paper->x_H * 1e3) +
                      "] mm (" + r.paper->source + "; our magnet is RECONSTRUCTED)");
  line("settling time", fmt("%.4g", r.settling_s) + " s" +
                            (r.feasible ? "" : "  (ABOVE T_s: no beta met the constraint)"));
  std::string oc;
  for (int i = 0; i < kNumOutcomes; ++i)
    if (r.counts.n[i]) oc += (oc.empty() ? "" : ", ") + std::string(outcome_name(static_cast<Outcome>(i))) + " " + std::to_string(r.counts.n[i]);
  line("simulations", std::to_string(r.counts.total()) + " (" + oc + ")");
  line("status", status_text(r.status));
  if (!r.solver_message.empty()) line("solver failure", r.solver_message + " (the first)");
  line("wall time", fmt("%.3f", r.wall_s) + " s");
}

void add_roa_command(CLI::App& app, std::function<int()>& action) {
  auto cmd = std::make_shared<RoaCmd>();
  CLI::App* sub = app.add_subcommand(
      "roa", "ROA' = [-x_L, x_H] of one configuration (beta optimised unless --beta is given)");
  add_model_options(*sub, cmd->model);
  add_solver_options(*sub, cmd->solver);
  sub->add_flag("--json", cmd->json, "print one JSON object instead of text");
  sub->footer(
      "Units: lengths in mm, slew rate in mm/s, viscosity in Pa*s on the command line; SI "
      "inside.\nExit status: 0 ok, 1 a result with failures (solver failures or no feasible "
      "beta), 2 bad input.");
  sub->callback([cmd, &action, sub] {
    action = [cmd, sub]() -> int {
      const ModelSpec& spec = find_model(cmd->model.model);
      const ParamValues params = resolve_model_args(cmd->model, spec);
      const SolveSettings st = resolve_solver_args(cmd->solver, spec, *sub);
      FileDataSource data;
      Integrator integ;
      const PointResult r = solve_point(spec, params, data, st, integ);
      if (cmd->json)
        print_point_json(spec, params, r, std::cout);
      else
        print_point_text(spec, params, r, st, std::cout);
      return (r.status & (kStatusSolverFailure | kStatusError)) ? 1 : 0;
    };
  });
}

}  // namespace roasweep
