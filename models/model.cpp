#include "models/model.h"

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

#include "engine/error.h"
#include "engine/text.h"

namespace roasweep {

std::string dashed(std::string name) {
  for (char& c : name)
    if (c == '_') c = '-';
  return name;
}

std::string Setting::cli_flag() const { return "--" + dashed(name); }

// A list's values may carry one unit per component ("mm, mm/s"): its one key is the name.
std::string Setting::qualified_key() const {
  return kind == SettingKind::numbers ? name : roasweep::qualified_key(name, unit);
}

bool Setting::matches(const std::string& key) const {
  if (key == name || key == qualified_key()) return true;
  for (const std::string& a : aliases)
    if (key == a) return true;
  return false;
}

std::string Setting::type_name() const {
  switch (kind) {
    case SettingKind::real: return unit.empty() ? "NUMBER" : unit;
    case SettingKind::integer: return "INTEGER";
    case SettingKind::boolean: return "";
    case SettingKind::choice: return join(choices, "|");
    case SettingKind::text: return is_path ? "PATH" : "TEXT";
    case SettingKind::tuning: return "NUMBER|optimize";
    case SettingKind::numbers: return "LIST";
  }
  return "";
}

std::string Setting::help_text() const {
  std::string h = help + " [";
  switch (kind) {
    case SettingKind::real:
    case SettingKind::integer:
    case SettingKind::tuning:
      h += (unit.empty() ? std::string("dimensionless") : unit) + "; " + range.text("");
      break;
    case SettingKind::boolean: h += "true|false"; break;
    case SettingKind::choice: h += join(choices, ", "); break;
    case SettingKind::text: h += is_path ? "path, relative to the config file" : "text"; break;
    case SettingKind::numbers:
      h += (unit.empty() ? std::string("dimensionless") : unit) + "; " +
           (count > 0 ? std::to_string(count) : std::string("a list of")) + " numbers, comma-separated, each of " +
           range.text("");
      break;
  }
  h += "; default " + (default_text.empty() ? std::string("unset") : default_text) + "]";
  return h;
}

void ParamValues::set_number(const std::string& name, double value_si, bool explicit_set) {
  num_[name] = value_si;
  if (explicit_set) explicit_.insert(name); else explicit_.erase(name);
}
void ParamValues::set_text(const std::string& name, const std::string& value, bool explicit_set) {
  text_[name] = value;
  if (explicit_set) explicit_.insert(name); else explicit_.erase(name);
}
double ParamValues::number(const std::string& name) const { return num_.at(name); }
const std::string& ParamValues::text(const std::string& name) const { return text_.at(name); }
bool ParamValues::has(const std::string& name) const {
  return num_.count(name) > 0 || text_.count(name) > 0;
}

int Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  throw InputError(path + ":1: missing column '" + name + "' in the header");
}

std::string Table::where(std::size_t row) const {
  return path + ":" + std::to_string(row < lines.size() ? lines[row] : 0);
}

double Table::number(std::size_t row, int col) const {
  const std::string& cell = rows.at(row).at(static_cast<std::size_t>(col));
  const std::string colname = header.at(static_cast<std::size_t>(col));
  if (cell.empty())
    throw InputError(where(row) + ": column '" + colname + "' is empty");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0')
    throw InputError(where(row) + ": column '" + colname + "': '" + cell + "' is not a number");
  if (!std::isfinite(v) || errno == ERANGE)
    throw InputError(where(row) + ": column '" + colname + "': '" + cell +
                     "' is not a finite number");
  return v;
}

std::vector<std::string> state_names_of(const std::vector<StateSpec>& states) {
  std::vector<std::string> v;
  for (const StateSpec& s : states) v.push_back(s.name);
  return v;
}

std::vector<std::string> state_units_of(const std::vector<StateSpec>& states) {
  std::vector<std::string> v;
  for (const StateSpec& s : states) v.push_back(s.unit);
  return v;
}

std::vector<std::vector<std::string>> state_aliases_of(const std::vector<StateSpec>& states) {
  std::vector<std::vector<std::string>> v;
  for (const StateSpec& s : states) v.push_back(s.aliases);
  return v;
}

std::vector<Perturbation> assumption_perturbations(const ModelSpec& spec, const ParamValues& values,
                                                   const DataSource& data, double tuning,
                                                   const IntegratorOptions& iopt,
                                                   const std::vector<double>* gains) {
  std::vector<Perturbation> out;
  for (const AssumptionSpec& a : spec.assumptions) {
    if (!values.has(a.param)) continue;
    const double v = values.number(a.param);
    if (a.skip_if_zero && v == 0.0) continue;
    for (double f : a.factors) {
      ParamValues pv = values;
      pv.set_number(a.param, v * f, values.is_explicit(a.param));
      const auto sys = spec.build(pv, data);
      out.push_back({a.param + " x" + fmt_num(f, "%g"), gains ? sys->close_gains(*gains) : sys->close(tuning), iopt});
    }
  }
  return out;
}

const Setting* ModelSpec::find(const std::string& param_name) const {
  for (const auto& p : params)
    if (p.name == param_name) return &p;
  return nullptr;
}

CellCertificate System::certify_cell(const ClosedLoop&, const std::vector<CellRange>&, bool, long) const {
  throw InputError("cell: this model has no certificate for parameter cells (pm_levitation has)");
}

}  // namespace roasweep
