#include "sweeps/api/api.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/error.h"
#include "engine/text.h"
#include "engine/tuning.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/design_point.h"
#include "sweeps/run/analysis.h"
#include "sweeps/run/cell.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

Trajectory simulate_trajectory(const ModelSpec& spec, const Configured& conf, double x0, double sample_dt,
                               const SampleSink& on_sample, const std::string& state) {
  FileDataSource data;
  const auto system = spec.build(conf.params, data);
  Integrator integ;
  Trajectory t;
  if (spec.tuning && conf.solve.gains.empty()) {
    t.tuning = conf.solve.fixed_tuning;
    if (conf.solve.optimize) {
      const LoopFactory make = [&](double th) { return system->close(th); };
      t.tuning = optimize_tuning(make, integ, conf.solve.integ, conf.solve.roa, conf.solve.tuning).theta;
      t.tuning_optimized = true;
    }
  }
  const auto loop = conf.solve.gains.empty() ? system->close(t.tuning) : system->close_gains(conf.solve.gains);
  t.state_names = loop->state_names();
  t.state_units = loop->state_units();
  t.equilibrium.resize(static_cast<std::size_t>(loop->dim()));
  loop->equilibrium_state(t.equilibrium.data());
  t.initial_state.resize(t.equilibrium.size());
  if (!state.empty()) {
    t.initial_state = parse_state_assignments(layout_of(*loop), state, t.equilibrium, "--state");
    t.from_state = true;
  } else {
    loop->initial_state(x0, t.initial_state.data());
  }
  const IntegratorOptions& opt = conf.solve.integ;
  SampleObserver obs;
  obs.dt = sample_dt;
  if (on_sample) obs.on_sample = [&](double time, const double* x) { on_sample(*loop, time, x); };
  // The solver's first-run set-up (CVODE memory, the dense matrix) outside the timed run.
  IntegratorOptions warm = opt;
  warm.horizon_s = std::min(opt.horizon_s, 1e-6);
  integ.run(*loop, t.initial_state.data(), warm);
  const auto t0 = std::chrono::steady_clock::now();
  t.run = integ.run(*loop, t.initial_state.data(), opt, on_sample ? &obs : nullptr);
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

nlohmann::ordered_json trajectory_json(const ModelSpec& spec, const Configured& conf, double x0,
                                       const Trajectory& t, const std::string& out_path) {
  const IntegratorOptions& opt = conf.solve.integ;
  const RunResult& r = t.run;
  nlohmann::ordered_json o;
  o["model"] = spec.name;
  for (const Setting& p : spec.params)
    if (p.kind == SettingKind::text && !p.is_path) o[p.name] = conf.params.text(p.name);
  if (!t.from_state) o[qualified_key("x0", spec.line_unit)] = x0 / spec.line_si_per_unit;
  nlohmann::ordered_json init;
  for (std::size_t i = 0; i < t.initial_state.size() && i < t.state_names.size(); ++i)
    init[qualified_key(t.state_names[i], milli_unit(t.state_units[i]))] = t.initial_state[i] / kMilli;
  o["initial_state"] = init;
  o["state"] = state_assignments(t.state_names, t.state_units, t.initial_state);
  if (!conf.solve.gains.empty()) {
    o["gains"] = conf.solve.gains;
  } else if (spec.tuning) {
    o[spec.tuning->name] = t.tuning;
    o[spec.tuning->name + "_optimized"] = t.tuning_optimized;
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
  o["wall_time_s"] = t.wall_s;
  o["final_state"] = r.x_end;
  if (!r.message.empty()) o["message"] = r.message;
  if (!out_path.empty()) o["out"] = out_path;
  return o;
}

namespace {

// The model named by "model" and the other settings, configured as the CLI would.
std::pair<const ModelSpec*, Configured> configure_request(std::map<std::string, std::string> kv,
                                                          std::map<std::string, std::string>* extra,
                                                          const std::vector<std::string>& extra_keys,
                                                          const std::string& command = "") {
  const ModelSpec* spec = &default_model();
  if (auto it = kv.find("model"); it != kv.end()) {
    spec = &find_model(it->second);
    kv.erase(it);
  }
  for (const std::string& k : extra_keys)
    if (auto it = kv.find(k); it != kv.end()) {
      (*extra)[k] = it->second;
      kv.erase(it);
    }
  return {spec, configure_from_text(*spec, kv, "", command)};
}

// "threads" (an [analysis]'s worker threads, a whole number >= 1) taken out of `kv`; 0 if
// not given.
int take_threads(std::map<std::string, std::string>& kv) {
  const auto it = kv.find("threads");
  if (it == kv.end()) return 0;
  const Setting ts{.name = "threads", .kind = SettingKind::integer, .range = Range{1, 4096}};
  const int n = static_cast<int>(std::lround(parse_setting_text(ts, it->second, "threads").si));
  kv.erase(it);
  return n;
}

}  // namespace

std::string roa_json(const std::map<std::string, std::string>& settings) {
  std::map<std::string, std::string> kv = settings;
  const int threads = take_threads(kv);
  std::map<std::string, std::string> extra;
  auto [spec, conf] = configure_request(kv, &extra, {"cell", "cell_mismatch"});
  bool mismatch = false;
  if (auto it = extra.find("cell_mismatch"); it != extra.end()) {
    const Setting ms{.name = "cell_mismatch", .kind = SettingKind::boolean};
    mismatch = parse_setting_text(ms, it->second, "cell_mismatch").boolean;
  }
  std::vector<std::string> cell_items;
  if (auto it = extra.find("cell"); it != extra.end())
    for (std::size_t a = 0, b; a <= it->second.size(); a = b + 1) {  // NAME=LO:HI;...
      b = std::min(it->second.find(';', a), it->second.size());
      if (b > a) cell_items.push_back(it->second.substr(a, b - a));
    }
  const std::vector<CellRange> cells = parse_cells(*spec, cell_items, "cell");
  if (mismatch && cells.empty()) throw InputError("cell_mismatch needs cell");
  if (!cells.empty() && conf.solve.analysis.kind != AnalysisKind::roa)
    throw InputError("cell: certified for ROA' points only, not with an [analysis]");
  conf.solve.analysis_threads = threads;
  conf.solve.design_options.threads = threads;
  if (conf.solve.analysis.kind != AnalysisKind::roa && !conf.solve.design)
    return analysis_point_json(*spec, conf, threads);
  FileDataSource data;
  Integrator integ;
  // A designed point runs its [analysis] at the designed controller (solve_design_point:
  // the analysis summary columns are the designed controller's, as `roa --tuning design`).
  const PointResult r = solve_any_point(*spec, conf.params, data, conf.solve, integ);
  const ResultSchema schema = result_schema(*spec, conf.solve);
  nlohmann::ordered_json j = point_json(schema, PointView{*spec, conf.params, conf.solve, r});
  if (!cells.empty()) j["cell"] = cell_json(*spec, certify_point_cell(*spec, conf.params, data, r, cells, mismatch,
                                                                                   cell_corner_steps(conf.solve)));
  if (conf.solve.analysis.kind != AnalysisKind::roa) {
    // The analysis's details (rays, cells, samples) as `slice --json` gives them for the
    // designed gains: the replay of the designed controller, whose summary equals the
    // point's (the same loop, the same analysis; tested).
    Configured replay = conf;
    replay.solve.design = false;
    replay.solve.gains = r.gains;
    const nlohmann::ordered_json details = nlohmann::ordered_json::parse(analysis_point_json(*spec, replay, threads));
    for (const auto& [k, v] : details.items())
      if (!j.contains(k)) j[k] = v;
  }
  return j.dump(2);
}

std::string result_columns_json(const std::map<std::string, std::string>& settings) {
  std::map<std::string, std::string> kv = settings;
  take_threads(kv);
  std::map<std::string, std::string> cell;  // roa_json's "cell" adds no column
  const auto [spec, conf] = configure_request(kv, &cell, {"cell", "cell_mismatch"});
  nlohmann::ordered_json cols = nlohmann::ordered_json::array();
  for (const ResultColumn& c : result_schema(*spec, conf.solve).columns) {
    if (!(c.views & kViewJson)) continue;
    nlohmann::ordered_json o;
    o["key"] = c.key();
    o["group"] = c.json_group;
    o["name"] = c.name;
    o["unit"] = c.type == ColumnType::real || c.type == ColumnType::numbers ? c.unit : "";
    o["display_unit"] = c.shown_unit();
    o["display_per_si"] = c.display_per_si;
    o["description"] = c.description;
    cols.push_back(o);
  }
  return cols.dump();
}

SimulateOutput simulate(const std::map<std::string, std::string>& settings) {
  std::map<std::string, std::string> extra;
  const auto [spec, conf] = configure_request(settings, &extra, {"x0", "x0_" + unit_token((
      settings.count("model") ? find_model(settings.at("model")) : default_model()).line_unit), "sample_dt", "sample_dt_s", "state"}, "simulate");
  std::string x0_text, state_text;
  for (const auto& [k, v] : extra)
    if (k.rfind("x0", 0) == 0) x0_text = v;
  if (auto it = extra.find("state"); it != extra.end()) state_text = it->second;
  if (x0_text.empty() && state_text.empty())
    throw InputError("x0 or state: one is required (x0: the initial displacement along the ROA' line, " +
                     spec->line_unit + "; state: NAME=VALUE,... in the model's state names)");
  if (!x0_text.empty() && !state_text.empty()) throw InputError("give either x0 or state, not both");
  const Setting x0s{.name = "x0", .unit = spec->line_unit, .si_per_unit = spec->line_si_per_unit, .range = Range{-1e6, 1e6}};
  const double x0 = x0_text.empty() ? 0.0 : parse_setting_text(x0s, x0_text, "x0").si;
  std::string dt_text = "0.001";
  for (const auto& [k, v] : extra)
    if (k.rfind("sample_dt", 0) == 0) dt_text = v;
  const Setting dts{.name = "sample_dt", .unit = "s", .range = Range{1e-9, 1e6}};
  const double dt = parse_setting_text(dts, dt_text, "sample_dt").si;
  SimulateOutput out;
  const Trajectory t = simulate_trajectory(
      *spec, conf, x0, dt,
      [&](const ClosedLoop& loop, double time, const double* x) {
        out.t.push_back(time);
        out.states.insert(out.states.end(), x, x + loop.dim());
      },
      state_text);
  out.state_names = t.state_names;
  out.json = trajectory_json(*spec, conf, x0, t, "").dump(2);
  return out;
}

}  // namespace roasweep
