// Reading and checking values of the settings schema (sweeps/schema/settings.h): parsing a typed
// value, its range, the checks across settings and configure(); the table itself is in
// settings.cpp.
#include "sweeps/schema/settings.h"
#include "sweeps/run/work_estimate.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "engine/error.h"
#include "engine/message.h"
#include "engine/options.h"
#include "engine/text.h"
#include "sweeps/run/analysis.h"
#include "sweeps/run/design_point.h"

namespace roasweep {

double parse_number(const std::string& text, const std::string& where) {
  const char* s = text.c_str();
  char* end = nullptr;
  errno = 0;
  // Decimal only: strtod would also read hexadecimal ("0x10" as 16, "0x1p3" as 8).
  if (text.find("0x") != std::string::npos || text.find("0X") != std::string::npos)
    throw InputError(where + " = '" + shown(text) + "' is not a decimal number (hexadecimal is not accepted)");
  const double v = std::strtod(s, &end);
  if (text.empty() || end == s || *end != '\0' || !std::isfinite(v))
    throw InputError(where + " = '" + shown(text) + "' is not a finite number");
  if (errno == ERANGE) {
    if (std::fabs(v) >= 1.0) throw InputError(where + " = '" + shown(text) + "' is too large (beyond 1.8e308)");
    // Underflow: a subnormal such as 5e-324 is a finite value (the range check below judges
    // it); only a value that rounds to zero is refused.
    if (v == 0.0)
      throw InputError(where + " = '" + shown(text) + "' is below the smallest representable magnitude "
                       "(4.9e-324) and would read as 0");
  }
  return v;
}

SettingValue check_setting_number(const Setting& s, double v, const std::string& where) {
  if (s.kind == SettingKind::integer && v != std::floor(v))
    throw InputError(where + " = " + fmt_num(v) + " is not a whole number");
  if (!s.range.contains(v))
    throw InputError(where + " = " + fmt_num(v) + " is out of range; allowed " + s.range.text(s.unit));
  return SettingValue{.si = v * s.si_per_unit};
}

SettingValue check_setting_numbers(const Setting& s, const std::vector<double>& user, const std::string& where) {
  if (user.empty() || (s.count > 0 && user.size() != static_cast<std::size_t>(s.count)))
    throw InputError(where + ": " + std::to_string(user.size()) + " numbers given; allowed " +
                     (s.count > 0 ? "exactly " + std::to_string(s.count) : std::string("at least 1")) +
                     (s.unit.empty() ? std::string() : " (" + s.unit + ")"));
  SettingValue v;
  for (std::size_t i = 0; i < user.size(); ++i) {
    if (!s.range.contains(user[i]))
      throw InputError(where + " value " + std::to_string(i + 1) + " = " + fmt_num(user[i]) +
                       " is out of range; allowed " + s.range.text(""));
    v.numbers.push_back(user[i] * s.si_per_unit);
  }
  return v;
}

namespace {

// "1, 10,1e-3" -> its numbers; an empty element is an error naming its position.
std::vector<double> parse_number_list(const std::string& text, const std::string& where) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    item = b == std::string::npos ? std::string() : item.substr(b, e - b + 1);
    if (item.empty())
      throw InputError(where + " = '" + text + "': value " + std::to_string(out.size() + 1) +
                       " is empty; give comma-separated numbers");
    out.push_back(parse_number(item, where + " value " + std::to_string(out.size() + 1)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

SettingValue parse_setting_text(const Setting& s, const std::string& text, const std::string& where,
                                const std::string& base_dir) {
  switch (s.kind) {
    case SettingKind::numbers:
      return check_setting_numbers(s, parse_number_list(text, where), where);
    case SettingKind::real:
    case SettingKind::integer:
      return check_setting_number(s, parse_number(text, where), where);
    case SettingKind::tuning:
      if (text == "optimize") return SettingValue{.optimize = true};
      if (text.empty() || !(std::isdigit(static_cast<unsigned char>(text[0])) || text[0] == '.' ||
                            text[0] == '-' || text[0] == '+'))
        throw InputError(where + " = '" + text + "': give a number in " + s.range.text("") +
                         " or \"optimize\"" + did_you_mean(text, {"optimize"}));
      return check_setting_number(s, parse_number(text, where), where);
    case SettingKind::boolean:
      if (text == "true" || text == "1" || text == "yes" || text == "on") return SettingValue{.boolean = true};
      if (text == "false" || text == "0" || text == "no" || text == "off") return SettingValue{.boolean = false};
      throw InputError(where + " = '" + text + "' is not true or false");
    case SettingKind::choice:
      for (const std::string& c : s.choices)
        if (c == text) return SettingValue{.text = text};
      throw InputError(where + " = '" + text + "' is not one of: " + join(s.choices) +
                       did_you_mean(text, s.choices));
    case SettingKind::text: {
      if (text.empty()) throw InputError(where + ": must not be empty");
      std::string v = text;
      if (s.is_path && !base_dir.empty() && v[0] != '/' && v.rfind("data:", 0) != 0)
        v = base_dir + "/" + v;
      return SettingValue{.text = v};
    }
  }
  throw InputError(where + ": unsupported setting kind");
}

namespace {

// An options violation in the words of the settings: each member by its setting's name
// (as `name` calls it), each value in its setting's unit.
std::string settings_text(const OptionViolation& v, const std::vector<Setting>& table, const SettingNamer& name) {
  const auto row = [&](const std::string& option) -> const Setting* {
    for (const Setting& s : table)
      if (!s.option.empty() && s.option == option) return &s;
    return nullptr;
  };
  const Setting* r = row(v.field);
  return v.text([&](const std::string& f) { const Setting* s = row(f); return s ? name(*s) : "SolveSettings::" + f; },
                [&](const std::string& f, double si) {
                  const Setting* s = row(f);
                  return fmt_num(s ? si / s->si_per_unit : si);
                },
                r && v.rule == OptionViolation::Rule::range ? r->range.text(r->unit) : "");
}

}  // namespace

void check_settings(const ModelSpec& spec, const std::vector<Setting>& table, const Configured& c,
                    const SettingNamer& name) {
  auto row = [&](const std::string& n) -> const Setting& {
    const Setting* s = find_setting(table, n);
    if (!s) throw std::logic_error("settings table has no row " + n);
    return *s;
  };
  const SolveSettings& st = c.solve;
  if (const auto v = st.IsValid()) throw InputError(settings_text(*v, table, name));
  check_analysis_settings(spec, table, c, name);
  const WorkEstimate w = estimate_work(st, spec.tuning.has_value());
  if (w.per_point > st.max_simulations)
    throw InputError((w.setting.empty() ? std::string("the ROA' search") : name(row(w.setting)) + " = " + fmt_num(w.value)) +
                     ": " + simulations_text(w.per_point) + ", above " + name(row("max_simulations")) +
                     " = " + fmt_num(st.max_simulations) + "; lower it, or raise " + name(row("max_simulations")) +
                     " to allow it");
}

namespace {

// A given setting the configured run does not use: an error naming where it applies.
void check_applicable(const std::vector<Setting>& table, const std::map<const Setting*, SettingValue>& given,
                      const Configured& c, const SettingNamer& name, const std::string& command) {
  const std::string kind = analysis_name(c.solve.analysis.kind);
  for (const Setting& row : table) {
    if (!given.count(&row)) continue;
    const Setting* s = &row;
    if (s->sweep_only && command != "run")
      throw InputError(name(*s) + " applies only to sweeps (roasweep run: one cell between each two adjacent values "
                       "of an axis); for one point give the cell itself (roa --cell NAME=LO:HI, Python roa(cell=...))");
    if (command == "simulate" && !s->simulate)
      throw InputError(name(*s) + " does not apply to simulate (one trajectory, no [analysis]); it applies to " +
                       (s->analyses.empty() ? std::string("roa, slice and run")
                                            : "slice and run with analysis " + join(s->analyses, " or ")));
    if (s->analyses.empty() ||
        std::find(s->analyses.begin(), s->analyses.end(), kind) != s->analyses.end())
      continue;
    throw InputError(name(*s) + " applies only to analysis " + join(s->analyses, " or ") + ", not to analysis " +
                     kind + (kind == "roa" ? " (the default: the ROA' line alone; choose one with the analysis "
                                             "setting, or run 'roasweep slice')"
                                           : ""));
  }
}

}  // namespace

Configured configure(const ModelSpec& spec, const std::vector<Setting>& table,
                     const std::map<const Setting*, SettingValue>& given, const SettingNamer& name,
                     const std::string& command) {
  Configured c;
  c.solve = default_settings(spec);
  for (const Setting& s : table) {
    const auto it = given.find(&s);
    if (it != given.end()) setting_hooks(s).apply(c, it->second, true);
    else if (s.default_value) setting_hooks(s).apply(c, *s.default_value, false);
  }
  // A design objective measured by an analysis makes analysis = roa that analysis (so its
  // settings apply); another analysis given is refused, naming both.
  if (c.solve.design)
    if (const Setting* d = find_setting(table, "design_objective", "controller"))
      apply_design_objective(c.solve, c.solve.design_options.objective, name(*d));
  check_applicable(table, given, c, name, command);
  const Setting* gains = find_setting(table, "gains", "controller");
  const Setting* tuning = spec.tuning ? find_setting(table, spec.tuning->name, "controller") : nullptr;
  if (gains && tuning && given.count(gains) && given.count(tuning))
    throw InputError("give either " + name(*gains) + " or " + name(*tuning) + ", not both (the gains are the whole controller)");
  if (gains && c.solve.design && given.count(gains))
    throw InputError("give either " + name(*gains) + " or " + name(*find_setting(table, "tuning", "controller")) +
                     " = design, not both (the design chooses the gains)");
  if (!c.solve.design)
    for (const char* k : {"design_max_evaluations", "design_global_points", "design_objective"})
      if (const Setting* d = find_setting(table, k, "controller"); d && given.count(d))
        throw InputError(name(*d) + " applies only with " + name(*find_setting(table, "tuning", "controller")) +
                         " = design");
  check_settings(spec, table, c, name);
  return c;
}

Configured configure_from_text(const ModelSpec& spec, const std::map<std::string, std::string>& kv,
                               const std::string& base_dir, const std::string& command) {
  const std::vector<Setting> table = settings_for(spec);
  std::map<const Setting*, SettingValue> given;
  std::vector<std::string> names;
  for (const Setting& s : table) names.push_back(s.name);
  for (const auto& [k, v] : kv) {
    const Setting* s = find_setting(table, k);
    if (!s)
      throw InputError("'" + k + "' is not a setting of model '" + spec.name + "'" +
                       did_you_mean(k, names));
    if (given.count(s)) throw InputError(k + ": " + s->name + " is given twice");
    given[s] = parse_setting_text(*s, v, k, base_dir);
  }
  return configure(spec, table, given, [](const Setting& s) { return s.name; }, command);
}

}  // namespace roasweep
