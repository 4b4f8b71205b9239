// The Python entry points of `design` and `require` (python/src/core.cpp): settings as
// name -> text, as roa_json takes them, plus the command's own options under their flag
// names (global_points, step, min_step, restarts, max_evaluations, threads, design's objective; param, need, from, to,
// largest, param_tol, scan_points, design). Same validation, same JSON as --json.
#include "sweeps/api/design_api.h"

#include <cmath>

#include "engine/error.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "sweeps/cli/design_cli.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

namespace {

// Removes `key` from `kv` and returns its text ("" when absent).
bool take(std::map<std::string, std::string>& kv, const std::string& key, std::string& out) {
  const auto it = kv.find(key);
  if (it == kv.end()) return false;
  out = it->second;
  kv.erase(it);
  return true;
}

bool parse_bool(const std::string& key, const std::string& v) {
  if (v == "true" || v == "1" || v == "True") return true;
  if (v == "false" || v == "0" || v == "False") return false;
  throw InputError(key + " = '" + v + "': expected true or false");
}

int parse_int(const std::string& key, const std::string& v, int lo, int hi) {
  const double d = parse_number(v, key);
  if (d != std::floor(d) || d < lo || d > hi)
    throw InputError(key + " = " + v + " is out of range; allowed whole numbers in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return static_cast<int>(d);
}

DesignOptions take_design_options(std::map<std::string, std::string>& kv) {
  DesignOptions d;
  std::string v;
  if (take(kv, "global_points", v)) d.global_points = parse_int("global_points", v, 0, 100000);
  if (take(kv, "step", v)) d.initial_step = parse_number(v, "step");
  if (take(kv, "min_step", v)) d.min_step = parse_number(v, "min_step");
  if (take(kv, "restarts", v)) d.restarts = parse_int("restarts", v, 0, 1000);
  if (take(kv, "max_evaluations", v)) d.max_evaluations = parse_int("max_evaluations", v, 1, 1000000);
  if (take(kv, "threads", v)) d.threads = parse_int("threads", v, 1, 4096);
  if (!(d.initial_step > 0) || !(d.min_step > 0)) throw InputError("step and min_step must be > 0");
  return d;
}

const ModelSpec& take_model(std::map<std::string, std::string>& kv) {
  std::string name = default_model().name;
  take(kv, "model", name);
  return find_model(name);
}

}  // namespace

std::string design_json(const std::map<std::string, std::string>& settings) {
  std::map<std::string, std::string> kv = settings;
  const ModelSpec& spec = take_model(kv);
  DesignOptions d = take_design_options(kv);
  if (std::string v; take(kv, "objective", v)) d.objective = design_objective_info(v).name;
  if (const auto kind = implied_analysis(d.objective, kv.count("analysis") > 0)) kv.emplace("analysis", *kind);
  Configured conf = configure_from_text(spec, kv);
  apply_design_objective(conf.solve, d.objective);
  FileDataSource data;
  const DesignReport r = design_point(spec, conf.params, data, conf.solve, d);
  std::string given;
  for (const auto& [k, v] : kv) {  // the flags of the replay line: keys dashed, values as given
    if (spec.tuning && k == spec.tuning->name) continue;
    given += (given.empty() ? "--" : " --") + dashed(k) + " " + v;
  }
  return design_report_json(spec, conf, r, given).dump(2);
}

std::string require_json(const std::map<std::string, std::string>& settings) {
  std::map<std::string, std::string> kv = settings;
  const ModelSpec& spec = take_model(kv);
  RequireRequest q;
  std::string v;
  if (!take(kv, "param", q.param)) throw InputError("require: param is required (e.g. param=\"slew_rate\")");
  if (!take(kv, "need", q.need)) throw InputError("require: need is required (a,b in " + spec.line_unit + ")");
  if (take(kv, "from", v)) q.from = parse_number(v, "from");
  if (take(kv, "to", v)) q.to = parse_number(v, "to");
  if (take(kv, "largest", v)) q.largest = parse_bool("largest", v);
  if (take(kv, "param_tol", v)) q.tol = parse_number(v, "param_tol");
  if (take(kv, "scan_points", v)) q.scan_points = parse_int("scan_points", v, 2, 1000);
  if (take(kv, "design", v)) q.design = parse_bool("design", v);
  q.design_options = take_design_options(kv);
  const RequireSpec r = require_spec(spec, q);
  const Configured conf = configure_from_text(spec, kv);
  FileDataSource data;
  const RequireResult res = require_parameter(spec, conf.params, data, conf.solve, r);
  return require_report_json(spec, r, res).dump(2);
}

}  // namespace roasweep
