// `roasweep require`: the smallest (or largest) value of one model parameter for which a
// required interval [-a, b] lies inside ROA', the tuning optimised at each trial
// (sweeps/run/require.h, docs/design.md).
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "engine/text.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/data_files.h"
#include "sweeps/cli/design_cli.h"
#include "sweeps/run/design_point.h"
#include "sweeps/run/require.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

RequireSpec require_spec(const ModelSpec& spec, const RequireRequest& q) {
  const Setting* ps = spec.find(q.param);
  if (!ps || ps->kind == SettingKind::text) {
    std::vector<std::string> names;
    for (const Setting& p : spec.params)
      if (p.kind != SettingKind::text) names.push_back(p.name);
    throw InputError("param '" + q.param + "' is not a numeric parameter of model " + spec.name +
                     did_you_mean(q.param, names) + " (known: " + join(names) + ")");
  }
  // need "a,b" or "a" (symmetric), in the line's unit.
  std::vector<double> need;
  {
    std::string item;
    for (char ch : q.need + ",") {
      if (ch == ',') {
        need.push_back(parse_number(item, "need"));
        item.clear();
      } else if (ch != ' ') {
        item += ch;
      }
    }
  }
  if (need.size() == 1) need.push_back(need[0]);
  if (need.size() != 2 || need[0] < 0 || need[1] < 0)
    throw InputError("need '" + q.need + "': give a,b (x_L >= a and x_H >= b, " + spec.line_unit +
                     ", each >= 0) or one value for both");
  if (!std::isfinite(q.from) || !std::isfinite(q.to)) throw InputError("from and to: the bracket must be given");
  RequireSpec r;
  r.param = ps->name;
  const double f = ps->si_per_unit, lsi = spec.line_si_per_unit;
  r.need_low = need[0] * lsi;
  r.need_high = need[1] * lsi;
  r.from = q.from * f;
  r.to = q.to * f;
  r.smallest = !q.largest;
  r.tol = std::isnan(q.tol) ? (q.to - q.from) * 1e-3 * f : q.tol * f;
  r.scan_points = q.scan_points;
  r.design = q.design;
  r.design_options = q.design_options;
  r.threads = q.design_options.threads;
  return r;
}

std::string require_answer(const ModelSpec& spec, const RequireSpec& r, const RequireResult& res) {
  const Setting& ps = *spec.find(r.param);
  const double f = ps.si_per_unit;
  if (!res.found)
    return "not met anywhere in [" + fmt_num(r.from / f, "%g") + ", " + fmt_num(r.to / f, "%g") + "] " + ps.unit;
  std::string a = ps.name + (r.smallest ? " >= " : " <= ") + fmt_num(res.value / f, "%.6g") + " " + ps.unit;
  if (res.at_bracket_end)
    a += std::string(" (met already at the bracket's ") + (r.smallest ? "lower" : "upper") +
         " end: the true limit may lie beyond it; widen the bracket)";
  else
    a += " (not met at " + fmt_num(res.other / f, "%.6g") + " " + ps.unit +
         (std::isfinite(res.resolution)
              ? "; resolution about " + fmt_num(res.resolution / f, "%.2g") + " " + ps.unit + " from the ROA' tolerance"
              : std::string()) +
         ")";
  if (!res.monotone) a += " (NOT MONOTONE along the bracket: see the notes)";
  return a;
}

nlohmann::ordered_json require_report_json(const ModelSpec& spec, const RequireSpec& r, const RequireResult& res) {
  const Setting& ps = *spec.find(r.param);
  const double f = ps.si_per_unit, u = 1.0 / spec.line_si_per_unit;
  nlohmann::ordered_json j;
  j["model"] = spec.name;
  j["param"] = ps.name;
  j["unit"] = ps.unit;
  j[qualified_key("need_low", spec.line_unit)] = r.need_low * u;
  j[qualified_key("need_high", spec.line_unit)] = r.need_high * u;
  j["from"] = r.from / f;
  j["to"] = r.to / f;
  j["direction"] = r.smallest ? "smallest" : "largest";
  j["controller"] = r.design ? "design" : "tuned";
  j["found"] = res.found;
  j["value"] = res.found ? nlohmann::ordered_json(res.value / f) : nlohmann::ordered_json();
  j["not_met_at"] = res.found && !res.at_bracket_end ? nlohmann::ordered_json(res.other / f) : nlohmann::ordered_json();
  j["at_bracket_end"] = res.at_bracket_end;
  j["resolution"] = std::isfinite(res.resolution) ? nlohmann::ordered_json(res.resolution / f) : nlohmann::ordered_json();
  j["monotone"] = res.monotone;
  j["monotonicity_notes"] = res.monotonicity_notes;
  j["status"] = res.status;
  j["answer"] = require_answer(spec, r, res);
  nlohmann::ordered_json tr = nlohmann::ordered_json::array();
  for (const RequireTrial& t : res.trials) {
    nlohmann::ordered_json o;
    o["value"] = t.value / f;
    o["stage"] = t.scan ? "scan" : "bisection";
    o["met"] = t.met;
    if (t.error.empty()) {
      o[qualified_key("x_L", spec.line_unit)] = t.x_L * u;
      o[qualified_key("x_H", spec.line_unit)] = t.x_H * u;
      o[qualified_key("margin", spec.line_unit)] = t.margin * u;
      if (std::isfinite(t.tuning) && spec.tuning) o[spec.tuning->name] = t.tuning;
      o["gains"] = t.gains;
      o["status"] = t.status;
      o["simulations"] = t.simulations;
    } else {
      o["error"] = t.error;
    }
    tr.push_back(o);
  }
  j["trials"] = tr;
  j["simulations"] = res.simulations;
  j["wall_s"] = res.wall_s;
  return j;
}

namespace {

struct RequireCmd {
  SettingsArgs settings;
  RequireRequest q;
  bool json = false;
};

int run_require(RequireCmd& c, const cli::App& sub, const ModelSpec& spec) {
  const RequireSpec r = require_spec(spec, c.q);
  const Configured conf = resolve_settings(c.settings, sub);
  refuse_design_tuning(conf.solve, "require", "give --design to design the controller at every trial");
  FileDataSource data;
  const RequireResult res = require_parameter(spec, conf.params, data, conf.solve, r);
  const Setting& ps = *spec.find(r.param);
  const double f = ps.si_per_unit, u = 1.0 / spec.line_si_per_unit;
  if (c.json) {
    std::cout << require_report_json(spec, r, res).dump(2) << "\n";
  } else {
    std::ostream& os = std::cout;
    os << "roasweep require: " << spec.name << ", ROA' >= [-" << fmt_num(r.need_low * u, "%g") << ", "
       << fmt_num(r.need_high * u, "%g") << "] " << spec.line_unit << ", " << (r.design ? "designed" : "tuned")
       << " controller at each trial\n";
    os << "  answer                " << require_answer(spec, r, res) << "\n";
    os << "  monotone              " << (res.monotone ? "yes (the margin min(x_L - a, x_H - b) along every pair of trials)" : "NO") << "\n";
    for (const std::string& n : res.monotonicity_notes) os << "    not monotone: " << n << "\n";
    os << "  trials:  " << ps.name << " [" << ps.unit << "]  stage      met  x_L, x_H [" << spec.line_unit << "]\n";
    for (const RequireTrial& t : res.trials) {
      char buf[400];
      if (t.error.empty())
        std::snprintf(buf, sizeof buf, "           %-12.6g  %-9s  %-3s  %.4f, %.4f  %s\n", t.value / f,
                      t.scan ? "scan" : "bisection", t.met ? "yes" : "no", t.x_L * u, t.x_H * u,
                      status_text(t.status).c_str());
      else
        std::snprintf(buf, sizeof buf, "           %-12.6g  %-9s  no   (%s)\n", t.value / f, t.scan ? "scan" : "bisection",
                      t.error.c_str());
      os << buf;
    }
    os << "  simulations           " << res.simulations << ", wall " << fmt_num(res.wall_s, "%.3g") << " s\n";
  }
  const bool flagged = !res.found || res.at_bracket_end || !res.monotone || res.status != 0;
  return flagged ? 1 : 0;
}

}  // namespace

void add_require_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec) {
  auto cmd = std::make_shared<RequireCmd>();
  cli::App* sub = app.add_subcommand(
      "require", "the smallest (or --largest) value of one model parameter for which ROA' contains a required "
                 "interval [-a, b], the tuning optimised (or --design'ed) at each trial value");
  sub->allow_extras();
  add_settings_options(*sub, cmd->settings, spec);
  const std::string g = "Requirement";
  sub->add_option("--param", cmd->q.param, "the model parameter to size (slew_rate, magnet_scale, radius, viscosity, ...)")
      ->required()->group(g);
  sub->add_option("--need", cmd->q.need, "the required interval a,b (x_L >= a and x_H >= b), or one value for both, in " +
                                           spec.line_unit)
      ->required()->group(g);
  sub->add_option("--from", cmd->q.from, "lower end of the bracket searched, in the parameter's unit")->required()->group(g);
  sub->add_option("--to", cmd->q.to, "upper end of the bracket searched, in the parameter's unit")->required()->group(g);
  sub->add_flag("--largest", cmd->q.largest, "the largest value that meets it (default: the smallest)")->group(g);
  sub->add_option("--param-tol", cmd->q.tol, "bisection tolerance on the parameter, in its unit [default: (to - from)/1000]")
      ->check(cli::PositiveNumber)->group(g);
  sub->add_option("--scan-points", cmd->q.scan_points,
                  "values scanned across the bracket before the bisection (monotonicity check) [default: 5]")
      ->check(cli::Range(2, 1000))->group(g);
  sub->add_flag("--design", cmd->q.design, "design the controller at each trial (roasweep design) instead of tuning it")
      ->group(g);
  add_design_options(*sub, cmd->q.design_options, "Design (with --design)");
  sub->add_flag("--json", cmd->json, "print one JSON object")->group(g);
  sub->footer("Exit status: 0 found (monotone, within the bracket, no status flag), 1 not found, at a bracket end, "
              "not monotone or flagged, 2 bad input.");
  sub->callback([cmd, &action, sub, &spec] {
    action = [cmd, sub, &spec]() -> int { return run_require(*cmd, *sub, spec); };
  });
}

}  // namespace roasweep
