// `roasweep simulate`: one closed-loop trajectory from the initial state of a displacement
// x0 along the ROA' line, e.g. (x0, 0, 0, 0) for pm_levitation. It takes the same model,
// controller and solver settings as `roa` (the settings schema), so the tuning is the one
// `roa` would use — optimised unless fixed. Prints the Outcome, the solver's work (steps,
// right-hand-side and Jacobian evaluations) and the wall time of the integration alone
// (model building, tuning and the first-run set-up of the solver excluded), as text or
// --json; optionally writes the time series (t, state, signals) as CSV.
//
// With --no-early-stop the run integrates the whole horizon (its Outcome is then decided at
// the horizon), so its cost can be set beside a peer that does the same work.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/error.h"
#include "engine/text.h"
#include "engine/tuning.h"
#include "sweeps/commands.h"
#include "sweeps/data_files.h"

namespace roasweep {

namespace {

struct SimulateCmd {
  SettingsArgs settings;
  std::string x0_text;  // in the model's line unit
  std::string out;
  bool force = false;
  std::string sample_dt_text = "0.001";
  bool json = false;
};

struct Tuned {
  double value = 0;
  bool optimized = false;
};

Tuned tuning_for(const ModelSpec& spec, const System& system, const Configured& c, Integrator& integ) {
  Tuned t;
  if (!spec.tuning) return t;
  if (!c.solve.optimize) {
    t.value = c.solve.fixed_tuning;
    return t;
  }
  const LoopFactory make = [&](double th) { return system.close(th); };
  const TuningResult tr = optimize_tuning(make, integ, c.solve.integ, c.solve.roa, c.solve.tuning);
  t.value = tr.theta;
  t.optimized = true;
  return t;
}

// CSV time series of the run, opened before it so a bad path fails fast.
class CsvSeries {
 public:
  CsvSeries(const SimulateCmd& c, const ClosedLoop& loop, double dt) : loop_(loop) {
    if (c.out.empty()) return;
    if (std::filesystem::exists(c.out) && !c.force)
      throw InputError("--out " + c.out + " exists; give --force to overwrite it");
    csv_.open(c.out);
    if (!csv_) throw InputError("--out " + c.out + ": cannot open for writing");
    csv_.precision(12);
    csv_ << "t";
    for (const auto& n : loop.state_names()) csv_ << "," << n;
    for (const auto& n : loop.signal_names()) csv_ << "," << n;
    csv_ << "\n";
    sig_.resize(loop.signal_names().size());
    obs_ = std::make_unique<SampleObserver>();
    obs_->dt = dt;
    obs_->on_sample = [this](double t, const double* x) {
      csv_ << t;
      for (int i = 0; i < loop_.dim(); ++i) csv_ << "," << x[i];
      if (!sig_.empty()) {
        loop_.signals(x, sig_.data());
        for (double v : sig_) csv_ << "," << v;
      }
      csv_ << "\n";
    };
  }
  const SampleObserver* observer() const { return obs_.get(); }
  void close(const std::string& path) {
    if (!csv_.is_open()) return;
    csv_.close();
    if (!csv_) throw std::runtime_error("writing " + path + " failed");
  }

 private:
  const ClosedLoop& loop_;
  std::ofstream csv_;
  std::vector<double> sig_;
  std::unique_ptr<SampleObserver> obs_;
};

void print_text(const ModelSpec& spec, const Configured& conf, const Tuned& tuned, double x0, double dt,
                const std::string& out, const ClosedLoop& loop, const RunResult& r, double wall) {
  const IntegratorOptions& opt = conf.solve.integ;
  auto line = [](const std::string& k, const std::string& v) {
    std::cout << "  " << k << std::string(k.size() < 14 ? 14 - k.size() : 1, ' ') << v << "\n";
  };
  std::cout << "roasweep simulate: " << spec.name << " (" << spec.source << ")\n";
  for (const ParamSpec& p : spec.params)
    if (p.kind == ParamSpec::Kind::text && !p.is_path) line(p.name, conf.params.text(p.name));
  line("x0", fmt_num(x0 / spec.line_si_per_unit, "%.6g") + " " + spec.line_unit);
  if (spec.tuning)
    line(spec.tuning->name, fmt_num(tuned.value, "%.6g") + (tuned.optimized ? " (optimised, as roa does)" : " (fixed)"));
  line("solver", std::string(method_name(r.method)) + ", rtol " + fmt_num(opt.rtol, "%.3g") + ", atol " +
                     fmt_num(opt.atol, "%.3g") + ", horizon " + fmt_num(opt.horizon_s, "%.6g") + " s" +
                     (opt.early_stop ? ", early stop on convergence" : ", no early stop"));
  line("outcome", std::string(outcome_name(r.outcome)) + (r.event.empty() ? "" : " (" + r.event + ")") +
                      " at t = " + fmt_num(r.t_end, "%.6g") + " s");
  if (!r.message.empty()) line("message", r.message);
  const std::vector<std::string> states = loop.state_names();
  std::string fs;
  for (std::size_t i = 0; i < r.x_end.size(); ++i)
    fs += (i ? ", " : "") + (i < states.size() ? states[i] : "?") + " = " + fmt_num(r.x_end[i], "%.6g");
  line("final state", fs + " (SI)");
  line("steps", std::to_string(r.steps));
  line("rhs evals", std::to_string(r.rhs_evals));
  line("jac evals", std::to_string(r.jac_evals));
  line("restarts", std::to_string(r.restarts) + " (at kinks of f)");
  line("wall time", fmt_num(wall, "%.6f") + " s" + (out.empty() ? "" : " (including CSV output)"));
  if (!out.empty()) line("time series", out + " (every " + fmt_num(dt, "%g") + " s)");
}

int run_simulate(SimulateCmd& c, const CLI::App& sub, const ModelSpec& spec) {
  const Configured conf = resolve_settings(c.settings, sub);
  const Setting x0s{.name = "x0", .unit = spec.line_unit, .si_per_unit = spec.line_si_per_unit,
                    .range = Range{-1e6, 1e6}};
  const double x0 = parse_setting_text(x0s, c.x0_text, "--x0").si;
  const Setting dts{.name = "sample_dt", .unit = "s", .range = Range{1e-9, 1e6}};
  const double dt = parse_setting_text(dts, c.sample_dt_text, "--sample-dt").si;
  FileDataSource data;
  const auto system = spec.build(conf.params, data);
  Integrator integ;
  const Tuned tuned = tuning_for(spec, *system, conf, integ);
  const auto loop = system->close(tuned.value);
  const IntegratorOptions& opt = conf.solve.integ;
  CsvSeries csv(c, *loop, dt);

  // The solver's first-run set-up (CVODE memory, the dense matrix) outside the timed run.
  IntegratorOptions warm = opt;
  warm.horizon_s = std::min(opt.horizon_s, 1e-6);
  integ.run_displacement(*loop, x0, warm);
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = integ.run_displacement(*loop, x0, opt, csv.observer());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  csv.close(c.out);

  nlohmann::ordered_json o;
  o["model"] = spec.name;
  for (const ParamSpec& p : spec.params)
    if (p.kind == ParamSpec::Kind::text && !p.is_path) o[p.name] = conf.params.text(p.name);
  o[qualified_key("x0", spec.line_unit)] = x0 / spec.line_si_per_unit;
  if (spec.tuning) {
    o[spec.tuning->name] = tuned.value;
    o[spec.tuning->name + "_optimized"] = tuned.optimized;
  }
  o["method"] = method_name(r.method);
  o["rtol"] = opt.rtol;
  o["atol"] = opt.atol;
  o["horizon_s"] = opt.horizon_s;
  o["early_stop"] = opt.early_stop;
  o["outcome"] = std::string(outcome_name(r.outcome));
  o["event"] = r.event;
  o["t_end_s"] = r.t_end;
  o["steps"] = r.steps;
  o["rhs_evals"] = r.rhs_evals;
  o["jac_evals"] = r.jac_evals;
  o["restarts"] = r.restarts;
  o["wall_time_s"] = wall;
  o["final_state"] = r.x_end;
  if (!r.message.empty()) o["message"] = r.message;
  if (!c.out.empty()) o["out"] = c.out;
  if (c.json) std::cout << o.dump(2) << "\n";
  else print_text(spec, conf, tuned, x0, dt, c.out, *loop, r, wall);
  return r.outcome == Outcome::solver_failure ? 1 : 0;
}

}  // namespace

void add_simulate_command(CLI::App& app, std::function<int()>& action, const ModelSpec& spec) {
  auto cmd = std::make_shared<SimulateCmd>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "one closed-loop trajectory from the initial state of displacement x0, with the "
                  "settings and tuning 'roa' would use");
  sub->allow_extras();
  add_settings_options(*sub, cmd->settings, spec);
  const std::string g = "Trajectory";
  sub->add_option("--x0", cmd->x0_text,
                  option_help("initial displacement along the ROA' line (pm_levitation: state (x0, 0, 0, 0)); "
                              "required", spec.line_unit, "[-1e+06, 1e+06]", ""))
      ->required()->type_name(spec.line_unit)->group(g);
  sub->add_option("--out", cmd->out, "write the time series (t, state, signals) to this CSV file")
      ->type_name("PATH")->group(g);
  sub->add_flag("--force", cmd->force, "overwrite the --out file if it exists")->group(g);
  sub->add_option("--sample-dt", cmd->sample_dt_text,
                  option_help("sampling interval of --out", "s", "[1e-09, 1e+06]", "0.001"))
      ->type_name("s")->group(g);
  sub->add_flag("--json", cmd->json,
                "print one JSON object (keys outcome, steps, rhs_evals, wall_time_s, final_state, ...)")
      ->group(g);
  sub->footer("--no-early-stop integrates the whole horizon (equal work for benchmarks).\n"
              "Exit status: 0 a run that ended in an Outcome other than solver_failure, "
              "1 solver_failure, 2 bad input.");
  sub->callback([cmd, &action, sub, &spec] {
    action = [cmd, sub, &spec]() -> int { return run_simulate(*cmd, *sub, spec); };
  });
}

}  // namespace roasweep
