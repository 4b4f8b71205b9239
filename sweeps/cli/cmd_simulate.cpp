// `roasweep simulate`: one closed-loop trajectory from the initial state of a displacement
// x0 along the ROA' line, e.g. (x0, 0, 0, 0) for pm_levitation, or from any initial state
// --state NAME=VALUE,... (the model's state names, milli units; what analyses print). It takes the same model,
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
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "engine/error.h"
#include "engine/text.h"
#include "engine/tuning.h"
#include "sweeps/run/analysis.h"
#include "sweeps/api/api.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/run_files.h"
#include "outputs/fault.h"
#include "outputs/file_io.h"

namespace roasweep {

namespace {

struct SimulateCmd {
  SettingsArgs settings;
  std::string x0_text;  // in the model's line unit
  std::string state_text;  // NAME=VALUE,... (milli units)
  std::string out;
  bool out_given = false;  // --out given (an empty --out is refused)
  bool force = false;
  std::string sample_dt_text = "0.001";
  bool json = false;
};

// CSV time series of the run, written to a temporary file created before the run (a bad
// path fails fast) and renamed to --out when complete (outputs/file_io.h): a full disk or an
// I/O error is an output error (exit 4) and leaves no partial CSV.
class CsvSeries {
 public:
  explicit CsvSeries(const SimulateCmd& c, const FileDataSource& data) {
    if (!c.out_given) return;
    std::vector<InputFile> inputs;
    for (const std::string& f : data.paths()) inputs.push_back({"a data file the run reads", f});
    check_output_path(c.out, inputs, "--out: ");
    if (file_exists(c.out) && !c.force)
      throw InputError("--out " + c.out + " exists; give --force to overwrite it");
    remove_dead_temporaries(c.out);
    try {
      file_ = std::make_unique<AtomicFile>(c.out);
    } catch (const std::runtime_error& e) {
      throw OutputError(std::string("cannot write the time series: ") + e.what());
    }
    buf_.precision(12);
  }
  SampleSink sink() {
    if (!file_) return nullptr;
    return [this](const ClosedLoop& loop, double t, const double* x) {
      if (!header_) {
        buf_ << "t";
        for (const auto& n : loop.state_names()) buf_ << "," << n;
        for (const auto& n : loop.signal_names()) buf_ << "," << n;
        buf_ << "\n";
        sig_.resize(loop.signal_names().size());
        header_ = true;
      }
      buf_ << t;
      for (int i = 0; i < loop.dim(); ++i) buf_ << "," << x[i];
      if (!sig_.empty()) {
        loop.signals(x, sig_.data());
        for (double v : sig_) buf_ << "," << v;
      }
      buf_ << "\n";
      if (buf_.tellp() > (1 << 20)) flush();
    };
  }
  void close() {
    if (!file_) return;
    try {
      flush();
      if (const int err = fault::results_write_errno()) file_->fail(err);  // injected (outputs/fault.h)
      file_->commit();
    } catch (const std::runtime_error& e) {
      throw OutputError(std::string("cannot write the time series: ") + e.what() + ". " + file_->path() +
                        " was not written (no partial file is left)");
    }
  }

 private:
  void flush() {
    file_->write(buf_.str());
    buf_.str("");
  }
  std::unique_ptr<AtomicFile> file_;
  std::ostringstream buf_;
  std::vector<double> sig_;
  bool header_ = false;
};

void print_text(const ModelSpec& spec, const Configured& conf, const Trajectory& t, double x0, double dt,
                const std::string& out) {
  const IntegratorOptions& opt = conf.solve.integ;
  const RunResult& r = t.run;
  auto line = [](const std::string& k, const std::string& v) {
    std::cout << "  " << k << std::string(k.size() < 14 ? 14 - k.size() : 1, ' ') << v << "\n";
  };
  std::cout << "roasweep simulate: " << spec.name << " (" << spec.source << ")\n";
  for (const Setting& p : spec.params)
    if (p.kind == SettingKind::text && !p.is_path) line(p.name, conf.params.text(p.name));
  if (!t.from_state) line("x0", fmt_num(x0 / spec.line_si_per_unit, "%.6g") + " " + spec.line_unit);
  std::string units;
  for (std::size_t i = 0; i < t.state_units.size(); ++i) units += (i ? ", " : "") + milli_unit(t.state_units[i]);
  line("initial state", "--state " + state_assignments(t.state_names, t.state_units, t.initial_state) + " (" + units + ")");
  line("equilibrium", state_assignments(t.state_names, t.state_units, t.equilibrium));
  if (!conf.solve.gains.empty()) {
    std::string g;
    for (double k : conf.solve.gains) g += (g.empty() ? "" : ", ") + fmt_num(k, "%.10g");
    line("gains", g + " (given)");
  } else if (spec.tuning) {
    line(spec.tuning->name, fmt_num(t.tuning, "%.6g") + (t.tuning_optimized ? " (optimised, as roa does)" : " (fixed)"));
  }
  line("solver", std::string(method_name(r.method)) + ", rtol " + fmt_num(opt.rtol, "%.3g") + ", atol " +
                     fmt_num(opt.atol, "%.3g") + ", horizon " + fmt_num(opt.horizon_s, "%.6g") + " s" +
                     (opt.early_stop ? ", early stop on convergence" : ", no early stop"));
  line("outcome", std::string(outcome_name(r.outcome)) + (r.event.empty() ? "" : " (" + r.event + ")") +
                      " at t = " + fmt_num(r.t_end, "%.6g") + " s");
  if (!r.message.empty()) line("message", r.message);
  const std::vector<std::string>& states = t.state_names;
  std::string fs;
  for (std::size_t i = 0; i < r.x_end.size(); ++i)
    fs += (i ? ", " : "") + (i < states.size() ? states[i] : "?") + " = " + fmt_num(r.x_end[i], "%.6g");
  line("final state", fs + " (SI)");
  line("steps", std::to_string(r.steps));
  line("rhs evals", std::to_string(r.rhs_evals));
  line("jac evals", std::to_string(r.jac_evals));
  line("restarts", std::to_string(r.restarts) + " (at kinks of f)");
  line("wall time", fmt_num(t.wall_s, "%.6f") + " s" + (out.empty() ? "" : " (including CSV output)"));
  if (!out.empty()) line("time series", out + " (every " + fmt_num(dt, "%g") + " s)");
}

int run_simulate(SimulateCmd& c, const cli::App& sub, const ModelSpec& spec) {
  const Configured conf = resolve_settings(c.settings, sub);
  const Setting x0s{.name = "x0", .unit = spec.line_unit, .si_per_unit = spec.line_si_per_unit,
                    .range = Range{-1e6, 1e6}};
  if (c.x0_text.empty() == c.state_text.empty())
    throw InputError(c.x0_text.empty() ? "give --x0 (a displacement along the ROA' line, " + spec.line_unit +
                                             ") or --state NAME=VALUE,... (any initial state)"
                                       : "give either --x0 or --state, not both");
  const double x0 = c.x0_text.empty() ? 0.0 : parse_setting_text(x0s, c.x0_text, "--x0").si;
  const Setting dts{.name = "sample_dt", .unit = "s", .range = Range{1e-9, 1e6}};
  const double dt = parse_setting_text(dts, c.sample_dt_text, "--sample-dt").si;
  FileDataSource data;
  if (c.out_given) spec.build(conf.params, data);  // the data files, for the output check
  CsvSeries csv(c, data);
  const Trajectory t = simulate_trajectory(spec, conf, x0, dt, csv.sink(), c.state_text);
  csv.close();
  if (c.json) std::cout << trajectory_json(spec, conf, x0, t, c.out).dump(2) << "\n";
  else print_text(spec, conf, t, x0, dt, c.out);
  return t.run.outcome == Outcome::solver_failure ? 1 : 0;
}

}  // namespace

void add_simulate_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec) {
  auto cmd = std::make_shared<SimulateCmd>();
  cli::App* sub = app.add_subcommand(
      "simulate", "one closed-loop trajectory from the initial state of displacement x0 (or any --state), "
                  "with the settings and tuning 'roa' would use");
  sub->allow_extras();
  cmd->settings.command = "simulate";
  add_settings_options(*sub, cmd->settings, spec);
  const std::string g = "Trajectory";
  sub->add_option("--x0", cmd->x0_text,
                  option_help("initial displacement along the ROA' line (pm_levitation: state (x0, 0, 0, 0)); "
                              "this or --state", spec.line_unit, "[-1e+06, 1e+06]", ""))
      ->type_name(spec.line_unit)->group(g);
  std::string state_help = "the initial state as NAME=VALUE,... in the model's state names and thousandths of "
                           "their SI units";
  if (const StateLayout* L = state_layout(spec)) {
    state_help += " (";
    for (std::size_t i = 0; i < L->names.size(); ++i)
      state_help += (i ? ", " : "") + L->names[i] + " in " + milli_unit(L->units[i]);
    state_help += ")";
  }
  state_help += "; components not named stay at the equilibrium. Every state `slice` reports (--state ...) "
                "replays here. This or --x0";
  sub->add_option("--state", cmd->state_text, state_help)->type_name("NAME=VALUE,...")->group(g);
  sub->add_option("--out", cmd->out, "write the time series (t, state, signals) to this CSV file")
      ->type_name("PATH")->group(g)->each([cmd](const std::string&) { cmd->out_given = true; });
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
