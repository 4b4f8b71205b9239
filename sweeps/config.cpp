#include "sweeps/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <cstdio>
#include <toml++/toml.h>

#include "engine/error.h"
#include "models/registry.h"

namespace roasweep {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

// Control characters and bytes that are not UTF-8 text, escaped (\n, \xHH): a message stays
// one readable line whatever the file held.
std::string printable(std::string_view in) {
  std::string s;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto c = static_cast<unsigned char>(in[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    bool ok = len > 0 && i + len <= in.size();
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(in[i + k]) >> 6) == 0x2;
    if (len == 1 && (c < 0x20 || c == 0x7f)) ok = false;
    if (ok) {
      s.append(in.substr(i, len));
      i += len - 1;
      continue;
    }
    char b[8];
    if (c == '\n') std::snprintf(b, sizeof b, "\\n");
    else if (c == '\t') std::snprintf(b, sizeof b, "\\t");
    else std::snprintf(b, sizeof b, "\\x%02x", c);
    s += b;
  }
  return s;
}

// Builds messages "FILE:LINE: [section] key: ...".
struct Ctx {
  std::string path;
  [[noreturn]] void fail(int line, const std::string& where, const std::string& msg) const {
    throw InputError(printable(path + ":" + std::to_string(line) + ": " + where + ": " + msg));
  }
};

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// A whole table's keys against the allowed set.
void check_keys(const Ctx& c, const toml::table& t, const std::string& section,
                const std::vector<std::string>& allowed) {
  for (auto&& [k, v] : t) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k.str();
    if (ok) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    c.fail(static_cast<int>(k.source().begin.line), section + " " + std::string(k.str()),
           "unknown key; allowed keys here: " + list);
  }
}

double get_number(const Ctx& c, const toml::node& n, const std::string& where) {
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  if (auto f = n.as_floating_point()) {
    if (!std::isfinite(f->get())) c.fail(line_of(n), where, "must be a finite number");
    return f->get();
  }
  c.fail(line_of(n), where, std::string("wrong type: expected a number, got ") + type_name(n));
}

long get_integer(const Ctx& c, const toml::node& n, const std::string& where) {
  if (auto i = n.as_integer()) return static_cast<long>(i->get());
  c.fail(line_of(n), where, std::string("wrong type: expected an integer, got ") + type_name(n));
}

std::string get_string(const Ctx& c, const toml::node& n, const std::string& where) {
  if (auto s = n.as_string()) return s->get();
  c.fail(line_of(n), where, std::string("wrong type: expected a string, got ") + type_name(n));
}

bool get_bool(const Ctx& c, const toml::node& n, const std::string& where) {
  if (auto b = n.as_boolean()) return b->get();
  c.fail(line_of(n), where, std::string("wrong type: expected true or false, got ") + type_name(n));
}

// A number in [lo, hi] (or (lo, hi] when lo_open).
double get_ranged(const Ctx& c, const toml::node& n, const std::string& where, double lo,
                  double hi, bool lo_open, const std::string& unit) {
  const double v = get_number(c, n, where);
  if ((lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi))
    c.fail(line_of(n), where,
           num(v) + " is out of range; allowed " + (lo_open ? "(" : "[") + num(lo) + ", " +
               num(hi) + "]" + (unit.empty() ? "" : " " + unit));
  return v;
}

const toml::table* section(const Ctx& c, const toml::table& root, const std::string& name) {
  const toml::node* n = root.get(name);
  if (!n) return nullptr;
  if (!n->is_table())
    c.fail(line_of(*n), name, std::string("must be a table [") + name + "], got " + type_name(*n));
  return n->as_table();
}

// One model parameter value from the config (user units) into SI, range-checked.
void set_param(const Ctx& c, const ParamSpec& p, const toml::node& n, const std::string& where,
               ParamValues& v) {
  if (p.kind == ParamSpec::Kind::text) {
    const std::string s = get_string(c, n, where);
    if (s.empty()) c.fail(line_of(n), where, "must not be empty");
    v.set_text(p.name, s);
    return;
  }
  const double u = get_number(c, n, where);
  if (!p.in_range(u))
    c.fail(line_of(n), where, num(u) + " is out of range; allowed " + p.range_text());
  v.set_number(p.name, u * p.si_per_unit);
}

std::string si_unit_of(const ParamSpec& p) {
  if (p.kind == ParamSpec::Kind::text) return "";
  return p.si_unit.empty() ? "1" : p.si_unit;
}

SweepAxis parse_axis(const Ctx& c, const toml::table& t, const ModelSpec& spec,
                     std::size_t number) {
  const std::string sec = "[[sweep.axis]] #" + std::to_string(number);
  check_keys(c, t, sec, {"key", "values", "start", "stop", "count", "spacing"});
  SweepAxis a;
  a.line = static_cast<int>(t.source().begin.line);
  const toml::node* kn = t.get("key");
  if (!kn) c.fail(a.line, sec, "missing 'key' (a [model] parameter key, or beta)");
  a.key = get_string(c, *kn, sec + " key");
  const std::string where = sec + " (" + a.key + ")";
  if (a.key == "beta") {
    a.name = "beta";
    a.si_unit = "1";
    a.description = "controller tuning parameter (beta of the LQR cost), fixed per point";
  } else {
    for (const ParamSpec& p : spec.params)
      if (p.config_key() == a.key) a.param = &p;
    if (!a.param) {
      std::string list;
      for (const ParamSpec& p : spec.params)
        if (p.sweepable) list += (list.empty() ? "" : ", ") + p.config_key();
      c.fail(line_of(*kn), sec + " key",
             "'" + a.key + "' is not a parameter of model '" + spec.name +
                 "'; sweepable keys: " + list + ", beta");
    }
    if (!a.param->sweepable) c.fail(line_of(*kn), sec + " key", "'" + a.key + "' cannot be swept");
    a.name = a.param->name;
    a.is_text = a.param->kind == ParamSpec::Kind::text;
    a.si_unit = si_unit_of(*a.param);
    a.description = a.param->help;
  }
  auto check_value = [&](double u, const toml::node& n) {
    if (a.param) {
      if (!a.param->in_range(u))
        c.fail(line_of(n), where, num(u) + " is out of range; allowed " + a.param->range_text());
      a.user.push_back(u);
      a.si.push_back(u * a.param->si_per_unit);
    } else {
      if (!(u > 0)) c.fail(line_of(n), where, num(u) + " is out of range; allowed (0, inf)");
      a.user.push_back(u);
      a.si.push_back(u);
    }
  };
  const toml::node* vn = t.get("values");
  const bool ranged = t.get("start") || t.get("stop") || t.get("count") || t.get("spacing");
  if (vn && ranged)
    c.fail(a.line, where, "give either 'values' or 'start', 'stop', 'count' (and 'spacing'), not both");
  if (vn) {
    a.spacing = "list";
    const toml::array* arr = vn->as_array();
    if (!arr) c.fail(line_of(*vn), where + " values", std::string("wrong type: expected an array, got ") + type_name(*vn));
    if (arr->empty()) c.fail(line_of(*vn), where + " values", "empty axis: give at least one value");
    for (const toml::node& e : *arr) {
      if (a.is_text) {
        const std::string s = get_string(c, e, where + " values");
        if (s.empty()) c.fail(line_of(e), where + " values", "empty name");
        if (std::find(a.texts.begin(), a.texts.end(), s) != a.texts.end())
          c.fail(line_of(e), where + " values", "'" + s + "' appears twice");
        a.texts.push_back(s);
      } else {
        check_value(get_number(c, e, where + " values"), e);
      }
    }
    return a;
  }
  if (!ranged)
    c.fail(a.line, where, "needs 'values = [...]' or 'start', 'stop' and 'count'");
  if (a.is_text) c.fail(a.line, where, "a text parameter takes an explicit list: values = [\"...\"]");
  for (const char* k : {"start", "stop", "count"})
    if (!t.get(k)) c.fail(a.line, where, std::string("missing '") + k + "' of the range");
  a.spacing = "linear";
  if (const toml::node* sn = t.get("spacing")) {
    a.spacing = get_string(c, *sn, where + " spacing");
    if (a.spacing != "linear" && a.spacing != "log")
      c.fail(line_of(*sn), where + " spacing", "'" + a.spacing + "' is not one of: linear, log");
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
  if (count == 1 && start != stop)
    c.fail(line_of(cn), where + " count", "count = 1 needs start = stop (or use values = [...])");
  const auto vals = a.spacing == "log" ? log_range(start, stop, static_cast<std::size_t>(count))
                                       : linear_range(start, stop, static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < vals.size(); ++i) check_value(vals[i], i + 1 == vals.size() ? n1 : n0);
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

SweepConfig parse_config(const std::string& text, const std::string& path) {
  const Ctx c{path};
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw InputError(path + ":" + std::to_string(e.source().begin.line) + ": TOML syntax error: " +
                     printable(e.description()));
  }
  check_keys(c, root, "top level", {"model", "controller", "roa", "simulation", "sweep", "output"});
  SweepConfig cfg;
  cfg.path = path;
  cfg.text = text;

  // [model]
  const toml::table* model = section(c, root, "model");
  std::string model_name = "pm_levitation";
  if (model) {
    if (const toml::node* n = model->get("name")) {
      model_name = get_string(c, *n, "[model] name");
      try {
        cfg.spec = &find_model(model_name);
      } catch (const InputError& e) {
        c.fail(line_of(*n), "[model] name", e.what());
      }
    }
  }
  if (!cfg.spec) cfg.spec = &find_model(model_name);
  const ModelSpec& spec = *cfg.spec;
  cfg.base = default_params(spec);
  if (model) {
    cfg.model_line = static_cast<int>(model->source().begin.line);
    std::vector<std::string> allowed = {"name"};
    for (const ParamSpec& p : spec.params) allowed.push_back(p.config_key());
    check_keys(c, *model, "[model]", allowed);
    for (const ParamSpec& p : spec.params)
      if (const toml::node* n = model->get(p.config_key()))
        set_param(c, p, *n, "[model] " + p.config_key(), cfg.base);
  }

  // [controller], [roa], [simulation]
  SolveSettings& st = cfg.settings;
  st = default_settings(spec);
  if (const toml::table* t = section(c, root, "controller")) {
    check_keys(c, *t, "[controller]", {"beta", "beta_min", "beta_max", "settling_max_s", "settling_x0_mm"});
    if (const toml::node* n = t->get("beta")) {
      if (n->is_string()) {
        const std::string s = get_string(c, *n, "[controller] beta");
        if (s != "optimize")
          c.fail(line_of(*n), "[controller] beta", "'" + s + "': give \"optimize\" or a number > 0");
        st.optimize = true;
      } else {
        st.fixed_tuning = get_ranged(c, *n, "[controller] beta", 0, 1e300, true, "");
        st.optimize = false;
      }
    }
    if (const toml::node* n = t->get("beta_min"))
      st.tuning.lo = get_ranged(c, *n, "[controller] beta_min", 0, 1e300, true, "");
    if (const toml::node* n = t->get("beta_max"))
      st.tuning.hi = get_ranged(c, *n, "[controller] beta_max", 0, 1e300, true, "");
    if (!(st.tuning.lo < st.tuning.hi))
      c.fail(static_cast<int>(t->source().begin.line), "[controller]",
             "beta_min = " + num(st.tuning.lo) + " must be below beta_max = " + num(st.tuning.hi));
    if (const toml::node* n = t->get("settling_max_s"))
      st.tuning.settling_max_s = get_ranged(c, *n, "[controller] settling_max_s", 0, 1e6, true, "s");
    if (const toml::node* n = t->get("settling_x0_mm"))
      st.tuning.settling.x0 = 1e-3 * get_ranged(c, *n, "[controller] settling_x0_mm", 0, 1e3, true, "mm");
  }
  if (const toml::table* t = section(c, root, "roa")) {
    check_keys(c, *t, "[roa]", {"tol_mm", "scan_step_mm", "scan_max_mm", "check_interval"});
    // Lower bounds keep every search finite: a bisection tolerance below the floating-point
    // resolution of the boundary would never be reached, and the scan is bounded below.
    if (const toml::node* n = t->get("tol_mm"))
      st.roa.tol = 1e-3 * get_ranged(c, *n, "[roa] tol_mm", 1e-6, 1e3, false, "mm");
    if (const toml::node* n = t->get("scan_step_mm"))
      st.roa.scan_step = 1e-3 * get_ranged(c, *n, "[roa] scan_step_mm", 0, 1e3, true, "mm");
    if (const toml::node* n = t->get("scan_max_mm"))
      st.roa.scan_max = 1e-3 * get_ranged(c, *n, "[roa] scan_max_mm", 0, 1e4, true, "mm");
    if (const toml::node* n = t->get("check_interval"))
      st.roa.check_interval = get_bool(c, *n, "[roa] check_interval");
    if (st.roa.scan_step > st.roa.scan_max)
      c.fail(static_cast<int>(t->source().begin.line), "[roa]",
             "scan_step_mm = " + num(st.roa.scan_step * 1e3) + " must not exceed scan_max_mm = " +
                 num(st.roa.scan_max * 1e3));
    if (st.roa.scan_max / st.roa.scan_step > 1e6)
      c.fail(static_cast<int>(t->source().begin.line), "[roa]",
             "scan_max_mm / scan_step_mm = " + num(st.roa.scan_max / st.roa.scan_step) +
                 " scan points per side; allowed at most 1000000 (raise scan_step_mm)");
  }
  if (const toml::table* t = section(c, root, "simulation")) {
    check_keys(c, *t, "[simulation]", {"rtol", "atol", "horizon_s", "method", "max_steps"});
    if (const toml::node* n = t->get("rtol"))
      st.integ.rtol = get_ranged(c, *n, "[simulation] rtol", 1e-14, 1e-1, false, "");
    if (const toml::node* n = t->get("atol"))
      st.integ.atol = get_ranged(c, *n, "[simulation] atol", 1e-20, 1.0, false, "(SI units of the state)");
    if (const toml::node* n = t->get("horizon_s"))
      st.integ.horizon_s = get_ranged(c, *n, "[simulation] horizon_s", 1e-6, 1e6, false, "s");
    if (const toml::node* n = t->get("method")) {
      const std::string m = get_string(c, *n, "[simulation] method");
      if (m == "auto") st.integ.method = Method::automatic;
      else if (m == "bdf") st.integ.method = Method::bdf;
      else if (m == "adams") st.integ.method = Method::adams;
      else c.fail(line_of(*n), "[simulation] method", "'" + m + "' is not one of: auto, bdf, adams");
    }
    if (const toml::node* n = t->get("max_steps")) {
      const long v = get_integer(c, *n, "[simulation] max_steps");
      if (v < 1 || v > 1000000000L)
        c.fail(line_of(*n), "[simulation] max_steps", std::to_string(v) + " is out of range; allowed [1, 1000000000]");
      st.integ.max_steps = v;
    }
  }

  // [sweep]
  const toml::table* sw = section(c, root, "sweep");
  if (!sw) throw InputError(path + ":1: [sweep]: missing section; a sweep needs at least one [[sweep.axis]]");
  check_keys(c, *sw, "[sweep]", {"mode", "axis"});
  if (const toml::node* n = sw->get("mode")) {
    const std::string m = get_string(c, *n, "[sweep] mode");
    if (m == "grid") cfg.mode = SweepConfig::Mode::grid;
    else if (m == "zip") cfg.mode = SweepConfig::Mode::zip;
    else c.fail(line_of(*n), "[sweep] mode", "'" + m + "' is not one of: grid, zip");
  }
  const toml::node* an = sw->get("axis");
  if (!an) c.fail(static_cast<int>(sw->source().begin.line), "[sweep]", "no axes: add at least one [[sweep.axis]]");
  const toml::array* axes = an->as_array();
  if (!axes || !axes->is_array_of_tables())
    c.fail(line_of(*an), "[sweep] axis", "must be an array of tables: [[sweep.axis]] sections");
  if (axes->empty()) c.fail(line_of(*an), "[sweep] axis", "no axes: add at least one [[sweep.axis]]");
  std::set<std::string> seen;
  for (const toml::node& e : *axes) {
    SweepAxis a = parse_axis(c, *e.as_table(), spec, cfg.axes.size() + 1);
    if (!seen.insert(a.name).second)
      c.fail(a.line, "[[sweep.axis]] (" + a.key + ")", "the parameter is swept twice");
    cfg.axes.push_back(std::move(a));
  }
  std::size_t total = 1;
  if (cfg.mode == SweepConfig::Mode::zip) {
    for (const SweepAxis& a : cfg.axes)
      if (a.size() != cfg.axes.front().size())
        c.fail(a.line, "[[sweep.axis]] (" + a.key + ")",
               "mode = \"zip\" needs axes of equal length: " + std::to_string(a.size()) +
                   " values here, " + std::to_string(cfg.axes.front().size()) + " in axis '" +
                   cfg.axes.front().key + "'");
    total = cfg.axes.front().size();
    cfg.shape = {total};
  } else {
    for (const SweepAxis& a : cfg.axes) {
      cfg.shape.push_back(a.size());
      total *= a.size();  // each axis has <= 1e6 values: checking every step cannot overflow
      if (total > 10000000)
        c.fail(a.line, "[[sweep.axis]] (" + a.key + ")",
               "the grid has more than 10000000 points up to this axis; allowed at most 10000000");
    }
  }

  // [output]
  cfg.output = [&] {
    std::string stem = path;
    const auto slash = stem.find_last_of('/');
    if (slash != std::string::npos) stem = stem.substr(slash + 1);
    const auto dot = stem.find_last_of('.');
    if (dot != std::string::npos && dot > 0) stem = stem.substr(0, dot);
    return stem + ".h5";
  }();
  if (const toml::table* t = section(c, root, "output")) {
    check_keys(c, *t, "[output]", {"path"});
    if (const toml::node* n = t->get("path")) {
      cfg.output = get_string(c, *n, "[output] path");
      cfg.output_line = line_of(*n);
      if (cfg.output.empty()) c.fail(line_of(*n), "[output] path", "must not be empty");
    }
  }

  // Points.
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

std::string describe_point(const SweepConfig& cfg, const SweepPoint& p) {
  std::string s;
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) {
    const SweepAxis& a = cfg.axes[k];
    s += (k ? ", " : "") + a.key + " = " +
         (a.is_text ? a.texts[p.coords[k]] : num(a.user[p.coords[k]]));
  }
  return s;
}

void check_points_buildable(const SweepConfig& cfg, const DataSource& data) {
  const ModelSpec& spec = *cfg.spec;
  // The base parameters alone, then each distinct axis value alone over them: an error
  // there is the value's own and is reported at its axis, unless the base alone fails the
  // same way (then it is [model]'s).
  std::string base_error;
  try {
    spec.build(cfg.base, data);
  } catch (const InputError& e) {
    base_error = e.what();
  }
  for (const SweepAxis& a : cfg.axes) {
    if (!a.param) continue;
    for (std::size_t j = 0; j < a.size(); ++j) {
      ParamValues v = cfg.base;
      if (a.is_text) v.set_text(a.name, a.texts[j]);
      else v.set_number(a.name, a.si[j]);
      try {
        spec.build(v, data);
      } catch (const InputError& e) {
        if (e.what() == base_error)
          throw InputError(cfg.path + ":" + std::to_string(cfg.model_line) + ": [model]: " + base_error);
        throw InputError(cfg.path + ":" + std::to_string(a.line) + ": [[sweep.axis]] (" + a.key +
                         "): value " + (a.is_text ? "'" + a.texts[j] + "'" : num(a.user[j])) +
                         ": " + e.what());
      }
    }
  }
  bool checked_tuning = false;
  for (const SweepPoint& p : cfg.points) {
    std::unique_ptr<System> sys;
    try {
      sys = spec.build(p.params, data);
    } catch (const InputError& e) {
      throw InputError(cfg.path + ":" + std::to_string(cfg.model_line) + ": [model] with point " +
                       std::to_string(p.index) + " (" +
                       describe_point(cfg, p) + "): " + e.what());
    }
    if (!checked_tuning) {
      checked_tuning = true;
      const bool wants = !cfg.settings.optimize || p.fixed_tuning;
      if (wants && !sys->tuning())
        throw InputError(cfg.path + ": model '" + spec.name +
                         "' has no tuning parameter: remove [controller] beta and any beta axis");
    }
  }
}

}  // namespace roasweep
