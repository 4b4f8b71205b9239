#include "sweeps/schema/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <cstdio>
#include <toml++/toml.h>

#include "engine/error.h"
#include "engine/text.h"
#include "models/registry.h"
#include "sweeps/schema/config_toml.h"
#include "sweeps/run/cell.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

namespace {

std::string num(double v) { return fmt_num(v); }

using config_toml::check_keys;
using config_toml::Ctx;
using config_toml::get_bool;
using config_toml::get_integer;
using config_toml::get_number;
using config_toml::get_string;
using config_toml::line_of;
using config_toml::printable;
using config_toml::section;
using config_toml::type_name;

// One setting's TOML value, validated by the settings schema.
SettingValue setting_value(const Ctx& c, const Setting& s, const toml::node& n, const std::string& where,
                           const std::string& base_dir) {
  const std::string at = c.path + ":" + std::to_string(line_of(n)) + ": " + where;
  try {
    switch (s.kind) {
      case SettingKind::real:
      case SettingKind::integer:
        if (s.kind == SettingKind::integer && n.is_floating_point())
          c.fail(line_of(n), where, std::string("wrong type: expected an integer, got ") + type_name(n));
        return check_setting_number(s, get_number(c, n, where), at);
      case SettingKind::tuning:
        if (n.is_string()) return parse_setting_text(s, get_string(c, n, where), at);
        return check_setting_number(s, get_number(c, n, where), at);
      case SettingKind::boolean:
        return SettingValue{.boolean = get_bool(c, n, where)};
      case SettingKind::choice:
      case SettingKind::text:
        return parse_setting_text(s, get_string(c, n, where), at, base_dir);
      case SettingKind::numbers: {
        if (n.is_string()) return parse_setting_text(s, get_string(c, n, where), at);
        const toml::array* arr = n.as_array();
        if (!arr)
          c.fail(line_of(n), where, std::string("wrong type: expected an array of numbers, got ") + type_name(n));
        std::vector<double> user;
        for (const toml::node& e : *arr) user.push_back(get_number(c, e, where));
        return check_setting_numbers(s, user, at);
      }
    }
  } catch (const InputError& e) {
    throw InputError(printable(e.what()));
  }
  c.fail(line_of(n), where, "unsupported setting");
}

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return "";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// The settings of one section: every key must be one of the section's settings.
void read_section(const Ctx& c, const toml::table& t, const std::string& section,
                  const std::vector<Setting>& table, const std::vector<std::string>& extra_keys,
                  std::map<const Setting*, SettingValue>& given, SweepConfig& cfg) {
  std::vector<std::string> allowed = extra_keys;
  for (const Setting& s : table)
    if (s.section == section) allowed.push_back(s.name);
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (std::find(extra_keys.begin(), extra_keys.end(), key) != extra_keys.end()) continue;
    const Setting* s = find_setting(table, key, section);
    const int line = static_cast<int>(k.source().begin.line);
    if (!s) {
      const Setting* elsewhere = find_setting(table, key);
      c.fail(line, "[" + section + "] " + key,
             elsewhere ? "belongs in [" + elsewhere->section + "]"
                       : "unknown key" + did_you_mean(key, allowed) + "; allowed keys here: " + join(allowed));
    }
    if (given.count(s)) c.fail(line, "[" + section + "] " + key, s->name + " is given twice");
    given[s] = setting_value(c, *s, v, "[" + section + "] " + key, dir_of(c.path));
    cfg.key_lines[s->name] = line;
  }
}

// Axis values: a list, or start/stop/count with linear or log spacing; each value checked
// by `check` (the setting's range).
void axis_values(const Ctx& c, const toml::table& t, const std::string& where, SweepAxis& a,
                 const std::function<void(double, const toml::node&)>& check) {
  const toml::node* vn = t.get("values");
  const bool ranged = t.get("start") || t.get("stop") || t.get("count") || t.get("spacing");
  if (vn && ranged)
    c.fail(a.line, where, "give either 'values' or 'start', 'stop', 'count' (and 'spacing'), not both");
  if (vn) {
    a.spacing = "list";
    const toml::array* arr = vn->as_array();
    if (!arr) c.fail(line_of(*vn), where + " values", std::string("wrong type: expected an array, got ") + type_name(*vn));
    if (arr->empty()) c.fail(line_of(*vn), where + " values", "empty axis: give at least one value");
    std::vector<double> seen;
    for (const toml::node& e : *arr) {
      if (!a.is_text) {
        const double v = get_number(c, e, where + " values");
        if (std::find(seen.begin(), seen.end(), v) != seen.end())
          c.fail(line_of(e), where + " values", num(v) + " appears twice");
        seen.push_back(v);
        check(v, e);
        continue;
      }
      const std::string s = get_string(c, e, where + " values");
      if (s.empty()) c.fail(line_of(e), where + " values", "empty name");
      if (std::find(a.texts.begin(), a.texts.end(), s) != a.texts.end())
        c.fail(line_of(e), where + " values", "'" + s + "' appears twice");
      a.texts.push_back(s);
    }
    return;
  }
  if (!ranged) c.fail(a.line, where, "needs 'values = [...]' or 'start', 'stop' and 'count'");
  if (a.is_text) c.fail(a.line, where, "a text parameter takes an explicit list: values = [\"...\"]");
  for (const char* k : {"start", "stop", "count"})
    if (!t.get(k)) c.fail(a.line, where, std::string("missing '") + k + "' of the range");
  a.spacing = "linear";
  if (const toml::node* sn = t.get("spacing")) {
    a.spacing = get_string(c, *sn, where + " spacing");
    if (a.spacing != "linear" && a.spacing != "log")
      c.fail(line_of(*sn), where + " spacing", "'" + a.spacing + "' is not one of: linear, log" +
                                                   did_you_mean(a.spacing, {"linear", "log"}));
  }
  const toml::node& cn = *t.get("count");
  const long count = get_integer(c, cn, where + " count");
  if (count < 1) c.fail(line_of(cn), where + " count", std::to_string(count) + " gives an empty axis; allowed [1, 1000000]");
  if (count > 1000000) c.fail(line_of(cn), where + " count", std::to_string(count) + " is out of range; allowed [1, 1000000]");
  const toml::node& n0 = *t.get("start");
  const toml::node& n1 = *t.get("stop");
  const double start = get_number(c, n0, where + " start");
  const double stop = get_number(c, n1, where + " stop");
  if (a.spacing == "log") {
    if (!(start > 0)) c.fail(line_of(n0), where + " start", num(start) + ": a log range needs start > 0");
    if (!(stop > 0)) c.fail(line_of(n1), where + " stop", num(stop) + ": a log range needs stop > 0");
  }
  if (count > 1 && start == stop)
    c.fail(line_of(cn), where + " count", "count = " + std::to_string(count) + " with start = stop gives " +
                                              std::to_string(count) + " equal values");
  if (count == 1 && start != stop)
    c.fail(line_of(cn), where + " count", "count = 1 needs start = stop (or use values = [...])");
  const auto vals = a.spacing == "log" ? log_range(start, stop, static_cast<std::size_t>(count))
                                       : linear_range(start, stop, static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < vals.size(); ++i) check(vals[i], i + 1 == vals.size() ? n1 : n0);
}

SweepAxis parse_axis(const Ctx& c, const toml::table& t, const ModelSpec& spec,
                     const std::vector<Setting>& table, std::size_t number) {
  const std::string sec = "[[sweep.axis]] #" + std::to_string(number);
  check_keys(c, t, sec, {"key", "values", "start", "stop", "count", "spacing"});
  SweepAxis a;
  a.line = static_cast<int>(t.source().begin.line);
  const toml::node* kn = t.get("key");
  if (!kn) c.fail(a.line, sec, "missing 'key' (a [model] parameter, or the controller's tuning)");
  a.key = get_string(c, *kn, sec + " key");
  const std::string where = sec + " (" + a.key + ")";
  std::vector<std::string> sweepable;
  for (const Setting& s : table)
    if (s.sweepable) sweepable.push_back(s.name);
  const Setting* setting = find_setting(table, a.key);
  if (!setting || !setting->sweepable)
    c.fail(line_of(*kn), sec + " key",
           "'" + a.key + "' " + (setting ? "cannot be swept" : "is not a setting of model '" + spec.name + "'") +
               did_you_mean(a.key, sweepable) + "; sweepable keys: " + join(sweepable));
  a.name = setting->name;
  a.param = spec.find(setting->name);
  a.is_text = setting->kind == SettingKind::text;
  a.unit = setting->unit;
  a.si_per_unit = setting->si_per_unit;
  a.si_unit = a.is_text ? "" : a.param ? (a.param->si_unit.empty() ? "1" : a.param->si_unit) : "1";
  a.description = a.param ? a.param->help : "controller tuning parameter " + a.name + ", fixed per point";
  axis_values(c, t, where, a, [&](double u, const toml::node& n) {
    a.si.push_back(check_setting_number(*setting, u, c.path + ":" + std::to_string(line_of(n)) + ": " + where).si);
    a.user.push_back(u);
  });
  return a;
}

}  // namespace

std::vector<double> linear_range(double start, double stop, std::size_t count) {
  std::vector<double> v(count);
  for (std::size_t i = 0; i < count; ++i)
    v[i] = count == 1 ? start
                      : start + (stop - start) * static_cast<double>(i) / static_cast<double>(count - 1);
  if (count > 1) v.back() = stop;
  return v;
}

std::vector<double> log_range(double start, double stop, std::size_t count) {
  std::vector<double> v(count);
  const double l0 = std::log(start), l1 = std::log(stop);
  for (std::size_t i = 0; i < count; ++i)
    v[i] = count == 1 ? start
                      : std::exp(l0 + (l1 - l0) * static_cast<double>(i) / static_cast<double>(count - 1));
  if (count >= 1) v.front() = start;
  if (count > 1) v.back() = stop;
  return v;
}

namespace {

const ModelSpec& read_model_name(const Ctx& c, const toml::table* model) {
  if (model)
    if (const toml::node* n = model->get("name")) {
      const std::string name = get_string(c, *n, "[model] name");
      try {
        return find_model(name);
      } catch (const InputError& e) {
        c.fail(line_of(*n), "[model] name", e.what());
      }
    }
  return default_model();
}

// [model], [controller], [roa], [simulation], [analysis]: every setting through the schema.
void read_settings(const Ctx& c, const toml::table& root, SweepConfig& cfg) {
  const toml::table* model = section(c, root, "model");
  cfg.spec = &read_model_name(c, model);
  const std::vector<Setting> table = settings_for(*cfg.spec);
  std::map<const Setting*, SettingValue> given;
  if (model) {
    cfg.model_line = static_cast<int>(model->source().begin.line);
    read_section(c, *model, "model", table, {"name"}, given, cfg);
  }
  int last_line = 1;
  for (const char* sec : {"controller", "roa", "simulation", "analysis"})
    if (const toml::table* t = section(c, root, sec)) {
      read_section(c, *t, sec, table, {}, given, cfg);
      last_line = static_cast<int>(t->source().begin.line);
    }
  // Checks across settings name the line of the first of them given (else the section's).
  const std::string path = c.path;
  const auto& lines = cfg.key_lines;
  const Configured conf = configure(*cfg.spec, table, given, [&](const Setting& s) {
    const auto it = lines.find(s.name);
    return path + ":" + std::to_string(it != lines.end() ? it->second : last_line) + ": [" + s.section +
           "] " + s.name;
  }, "run");
  cfg.base = conf.params;
  cfg.settings = conf.solve;
}

void read_axes(const Ctx& c, const toml::table& root, SweepConfig& cfg) {
  const toml::table* sw = section(c, root, "sweep");
  if (!sw) throw InputError(c.path + ":1: [sweep]: missing section; a sweep needs at least one [[sweep.axis]]");
  check_keys(c, *sw, "[sweep]", {"mode", "axis"});
  if (const toml::node* n = sw->get("mode")) {
    const std::string m = get_string(c, *n, "[sweep] mode");
    if (m == "grid") cfg.mode = SweepConfig::Mode::grid;
    else if (m == "zip") cfg.mode = SweepConfig::Mode::zip;
    else c.fail(line_of(*n), "[sweep] mode", "'" + m + "' is not one of: grid, zip" + did_you_mean(m, {"grid", "zip"}));
  }
  const toml::node* an = sw->get("axis");
  if (!an) c.fail(static_cast<int>(sw->source().begin.line), "[sweep]", "no axes: add at least one [[sweep.axis]]");
  const toml::array* axes = an->as_array();
  if (!axes || !axes->is_array_of_tables())
    c.fail(line_of(*an), "[sweep] axis", "must be an array of tables: [[sweep.axis]] sections");
  if (axes->empty()) c.fail(line_of(*an), "[sweep] axis", "no axes: add at least one [[sweep.axis]]");
  const std::vector<Setting> table = settings_for(*cfg.spec);
  std::set<std::string> seen;
  for (const toml::node& e : *axes) {
    SweepAxis a = parse_axis(c, *e.as_table(), *cfg.spec, table, cfg.axes.size() + 1);
    if (!seen.insert(a.name).second)
      c.fail(a.line, "[[sweep.axis]] (" + a.key + ")", "the parameter is swept twice");
    cfg.axes.push_back(std::move(a));
  }
  std::size_t total = 1;
  if (cfg.mode == SweepConfig::Mode::zip) {
    for (const SweepAxis& a : cfg.axes)
      if (a.size() != cfg.axes.front().size())
        c.fail(a.line, "[[sweep.axis]] (" + a.key + ")",
               "mode = \"zip\" needs axes of equal length: " + std::to_string(a.size()) + " values here, " +
                   std::to_string(cfg.axes.front().size()) + " in axis '" + cfg.axes.front().key + "'");
    cfg.shape = {cfg.axes.front().size()};
    return;
  }
  for (const SweepAxis& a : cfg.axes) {
    cfg.shape.push_back(a.size());
    total *= a.size();  // each axis has <= 1e6 values: checking every step cannot overflow
    if (total > 10000000)
      c.fail(a.line, "[[sweep.axis]] (" + a.key + ")",
             "the grid has more than 10000000 points up to this axis; allowed at most 10000000");
  }
}

void read_output(const Ctx& c, const toml::table& root, SweepConfig& cfg) {
  std::string stem = c.path;
  const auto slash = stem.find_last_of('/');
  if (slash != std::string::npos) stem = stem.substr(slash + 1);
  const auto dot = stem.find_last_of('.');
  if (dot != std::string::npos && dot > 0) stem = stem.substr(0, dot);
  cfg.output = stem + ".h5";
  if (const toml::table* t = section(c, root, "output")) {
    check_keys(c, *t, "[output]", {"path"});
    if (const toml::node* n = t->get("path")) {
      cfg.output = get_string(c, *n, "[output] path");
      cfg.output_line = line_of(*n);
      if (cfg.output.empty()) c.fail(line_of(*n), "[output] path", "must not be empty");
    }
  }
}

void expand_points(SweepConfig& cfg) {
  std::size_t total = 1;
  for (std::size_t s : cfg.shape) total *= s;
  cfg.points.resize(total);
  for (std::size_t i = 0; i < total; ++i) {
    SweepPoint& p = cfg.points[i];
    p.index = i;
    p.params = cfg.base;
    p.coords.resize(cfg.axes.size());
    std::size_t rest = i;
    for (std::size_t k = cfg.axes.size(); k-- > 0;) {
      if (cfg.mode == SweepConfig::Mode::zip) {
        p.coords[k] = i;
      } else {
        p.coords[k] = rest % cfg.axes[k].size();
        rest /= cfg.axes[k].size();
      }
    }
    for (std::size_t k = 0; k < cfg.axes.size(); ++k) {
      const SweepAxis& a = cfg.axes[k];
      const std::size_t j = p.coords[k];
      if (!a.param) {
        p.fixed_tuning = true;
        p.tuning = a.si[j];
      } else if (a.is_text) {
        p.params.set_text(a.name, a.texts[j]);
      } else {
        p.params.set_number(a.name, a.si[j]);
      }
    }
  }
}

}  // namespace

SweepConfig parse_config(const std::string& text, const std::string& path) {
  const Ctx c{path};
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw InputError(path + ":" + std::to_string(e.source().begin.line) + ": TOML syntax error: " +
                     printable(e.description()));
  }
  check_keys(c, root, "top level", {"model", "controller", "roa", "simulation", "analysis", "sweep", "output"});
  SweepConfig cfg;
  cfg.path = path;
  cfg.text = text;
  read_settings(c, root, cfg);
  read_axes(c, root, cfg);
  plan_sweep_cells(cfg);  // [roa] certify_cells: the cell axis (sweeps/run/cell.h)
  read_output(c, root, cfg);
  expand_points(cfg);
  return cfg;
}

SweepConfig load_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the config file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the config file");
  return parse_config(ss.str(), path);
}

}  // namespace roasweep
