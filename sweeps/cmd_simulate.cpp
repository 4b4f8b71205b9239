// `roasweep simulate`: one closed-loop trajectory from the initial state of a displacement
// x0 along the ROA' line, e.g. (x0, 0, 0, 0) for pm_levitation. Prints the Outcome, the
// solver's work (steps, right-hand-side and Jacobian evaluations) and the wall time of the
// integration alone (model building excluded), as text or --json; optionally writes the
// time series (t, state, signals) as CSV from CVODE's dense output.
//
// With --no-early-stop the run integrates the whole horizon (its Outcome is then decided at
// the horizon), so its cost can be set beside a peer that does the same work.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <vector>

#include "engine/error.h"
#include "models/registry.h"
#include "sweeps/commands.h"
#include "sweeps/data_files.h"
#include "sweeps/json.h"

namespace roasweep {

namespace {

struct SimulateCmd {
  ModelArgs model;
  double x0 = 0.0;  // in the model's line unit (mm for pm_levitation)
  double horizon_s = 10.0;
  bool no_early_stop = false;
  double rtol = 1e-6, atol = 1e-9;
  std::string method = "auto";
  long max_steps = 500000;
  std::string beta_text;
  std::string out;
  bool force = false;
  double sample_dt_s = 1e-3;
  bool json = false;
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

int run_simulate(const SimulateCmd& c) {
  const ModelSpec& spec = find_model(c.model.model);
  const ParamValues params = resolve_model_args(c.model, spec);
  FileDataSource data;
  const auto system = spec.build(params, data);
  const auto tspec = system->tuning();
  double tuning = 0.0;
  if (tspec) {
    tuning = tspec->default_fixed;
    if (!c.beta_text.empty()) {
      tuning = parse_number(c.beta_text, "--beta");
      if (!(tuning > tspec->min))
        throw InputError("--beta = " + c.beta_text + " must be > " + fmt("%g", tspec->min));
    }
  } else if (!c.beta_text.empty()) {
    throw InputError("model '" + spec.name + "' has no tuning parameter: --beta does not apply");
  }
  const auto loop = system->close(tuning);

  IntegratorOptions opt;
  opt.rtol = c.rtol;
  opt.atol = c.atol;
  opt.horizon_s = c.horizon_s;
  opt.max_steps = c.max_steps;
  opt.early_stop = !c.no_early_stop;
  opt.method = c.method == "bdf" ? Method::bdf : c.method == "adams" ? Method::adams : Method::automatic;

  const double displacement = c.x0 / system->line_unit_per_si();

  // CSV output: open before the run so a bad path fails fast.
  std::ofstream csv;
  std::unique_ptr<SampleObserver> obs;
  const std::vector<std::string> states = loop->state_names();
  const std::vector<std::string> signals = loop->signal_names();
  std::vector<double> sig(signals.size());
  if (!c.out.empty()) {
    if (std::filesystem::exists(c.out) && !c.force)
      throw InputError("--out " + c.out + " exists; give --force to overwrite it");
    csv.open(c.out);
    if (!csv) throw InputError("--out " + c.out + ": cannot open for writing");
    csv.precision(12);
    csv << "t";
    for (const auto& n : states) csv << "," << n;
    for (const auto& n : signals) csv << "," << n;
    csv << "\n";
    obs = std::make_unique<SampleObserver>();
    obs->dt = c.sample_dt_s;
    const int n = loop->dim();
    obs->on_sample = [&, n](double t, const double* x) {
      csv << t;
      for (int i = 0; i < n; ++i) csv << "," << x[i];
      if (!sig.empty()) {
        loop->signals(x, sig.data());
        for (double v : sig) csv << "," << v;
      }
      csv << "\n";
    };
  }

  Integrator integ;
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = integ.run_displacement(*loop, displacement, opt, obs.get());
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (csv.is_open()) {
    csv.close();
    if (!csv) throw std::runtime_error("writing " + c.out + " failed");
  }

  if (c.json) {
    json::Object o;
    o.str("model", spec.name);
    o.num("x0", c.x0);
    o.str("x0_unit", system->line_unit());
    if (tspec) o.num(tspec->name, tuning);
    o.str("method", method_name(r.method));
    o.num("rtol", opt.rtol);
    o.num("atol", opt.atol);
    o.num("horizon_s", opt.horizon_s);
    o.boolean("early_stop", opt.early_stop);
    o.str("outcome", std::string(outcome_name(r.outcome)));
    o.str("event", r.event);
    o.num("t_end_s", r.t_end);
    o.integer("steps", r.steps);
    o.integer("rhs_evals", r.rhs_evals);
    o.integer("jac_evals", r.jac_evals);
    o.integer("restarts", r.restarts);
    o.num("wall_s", wall);
    o.nums("final_state", r.x_end);
    if (!r.message.empty()) o.str("message", r.message);
    if (!c.out.empty()) o.str("out", c.out);
    std::cout << o.dump() << "\n";
  } else {
    auto line = [](const std::string& k, const std::string& v) {
      std::cout << "  " << k << std::string(k.size() < 14 ? 14 - k.size() : 1, ' ') << v << "\n";
    };
    std::cout << "roasweep simulate: " << spec.name << " (" << spec.source << ")\n";
    line("x0", fmt("%.6g", c.x0) + " " + system->line_unit());
    if (tspec) line(tspec->name, fmt("%.6g", tuning));
    line("solver", std::string(method_name(r.method)) + ", rtol " + fmt("%.3g", opt.rtol) +
                       ", atol " + fmt("%.3g", opt.atol) + ", horizon " +
                       fmt("%.6g", opt.horizon_s) + " s" +
                       (opt.early_stop ? ", early stop on convergence" : ", no early stop"));
    line("outcome", std::string(outcome_name(r.outcome)) + (r.event.empty() ? "" : " (" + r.event + ")") +
                        " at t = " + fmt("%.6g", r.t_end) + " s");
    if (!r.message.empty()) line("message", r.message);
    std::string fs;
    for (std::size_t i = 0; i < r.x_end.size(); ++i)
      fs += (i ? ", " : "") + (i < states.size() ? states[i] : "?") + " = " + fmt("%.6g", r.x_end[i]);
    line("final state", fs + " (SI)");
    line("steps", std::to_string(r.steps));
    line("rhs evals", std::to_string(r.rhs_evals));
    line("jac evals", std::to_string(r.jac_evals));
    line("restarts", std::to_string(r.restarts) + " (at kinks of f)");
    line("wall time", fmt("%.6f", wall) + " s" + (c.out.empty() ? "" : " (including CSV output)"));
    if (!c.out.empty()) line("time series", c.out + " (every " + fmt("%g", c.sample_dt_s) + " s)");
  }
  return r.outcome == Outcome::solver_failure ? 1 : 0;
}

}  // namespace

void add_simulate_command(CLI::App& app, std::function<int()>& action) {
  auto cmd = std::make_shared<SimulateCmd>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "one closed-loop trajectory from the initial state of displacement x0");
  add_model_options(*sub, cmd->model);
  const std::string g = "Simulation";
  sub->add_option("--x0", cmd->x0,
                  "initial displacement along the ROA' line, in the model's line unit (mm for "
                  "pm_levitation: state (x0, 0, 0, 0))")
      ->required()->group(g)->check(CLI::Range(-1e6, 1e6));
  sub->add_option("--horizon", cmd->horizon_s, "simulation horizon, s (undecided beyond)")
      ->capture_default_str()->group(g)->check(CLI::Range(1e-6, 1e6));
  sub->add_flag("--no-early-stop", cmd->no_early_stop,
                "integrate the whole horizon even after convergence is certain")
      ->group(g);
  sub->add_option("--rtol", cmd->rtol, "CVODE relative tolerance")->capture_default_str()
      ->group(g)->check(CLI::Range(1e-14, 1e-1));
  sub->add_option("--atol", cmd->atol, "CVODE absolute tolerance (SI units of the state)")
      ->capture_default_str()->group(g)->check(CLI::Range(1e-20, 1.0));
  sub->add_option("--method", cmd->method, "integration method: auto, bdf, adams")
      ->capture_default_str()->group(g)->check(CLI::IsMember({"auto", "bdf", "adams"}));
  sub->add_option("--max-steps", cmd->max_steps, "CVODE internal step budget")
      ->capture_default_str()->group(g)->check(CLI::Range(1L, 1000000000L));
  sub->add_option("--beta", cmd->beta_text,
                  "tuning parameter of the controller (beta of the LQR cost (8)) [default: the "
                  "model's fixed default, 1e-6 for pm_levitation]")
      ->group(g);
  sub->add_option("--out", cmd->out, "write the time series (t, state, signals) to this CSV file")
      ->group(g);
  sub->add_flag("--force", cmd->force, "overwrite the --out file if it exists")->group(g);
  sub->add_option("--sample-dt", cmd->sample_dt_s, "sampling interval of --out, s")
      ->capture_default_str()->group(g)->check(CLI::Range(1e-9, 1e6));
  sub->add_flag("--json", cmd->json,
                "print one JSON object (keys outcome, steps, rhs_evals, wall_s, final_state, ...)");
  sub->footer("Exit status: 0 a run that ended in an Outcome other than solver_failure, "
              "1 solver_failure, 2 bad input.");
  sub->callback([cmd, &action] { action = [cmd]() -> int { return run_simulate(*cmd); }; });
}

}  // namespace roasweep
