// One row of the settings schema (docs/architecture.md, "One schema, many views"): a value
// a user can give — a model's parameter, the controller tuning, a ROA' search or solver
// option — with its name, unit, range, default, help and where it goes. A model declares
// its parameters as these rows (ModelSpec::params), each pointing at the member of the
// model's Params struct it fills, so the default is the struct's in-class one and build()
// reads the struct filled through the rows (params_from, models/model.h), never a value by
// its name; sweeps/schema/settings.h adds the rows of the controller, the search and the solver.
//
// Names: a setting has one name everywhere — the TOML key in its section, the CLI flag
// (--scan-step; underscores become dashes), the Python keyword, the HDF5 axis when it is
// swept. Its value is in the setting's user unit (mm, mm/s, s), stated once in its row. The
// unit-qualified key (scan_step_mm, slew_rate_mm_per_s: the form JSON output uses) is
// accepted as the same setting, and so are the legacy names listed in `aliases`.
#pragma once
#include <any>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/options.h"
#include "engine/text.h"

namespace roasweep {

// A name as the CLI spells it: underscores become dashes ("slew_rate" -> "slew-rate"); a
// setting's flag is "--" + dashed(name).
std::string dashed(std::string name);

enum class SettingKind {
  real,     // a finite number in the user unit
  integer,  // a whole number
  boolean,  // true/false (CLI: --name / --no-name)
  choice,   // one of `choices`
  text,     // free text (a model's text parameter; a path when is_path)
  tuning,   // the controller's tuning parameter: a number in range, or "optimize"
  numbers,  // a list of finite numbers in the user unit, each in range (TOML: an array;
            // CLI, Python, TOML string: comma-separated text "1, 10, 1, 10")
};

// A validated value of one setting.
struct SettingValue {
  double si = 0;          // real (SI), integer
  bool boolean = false;
  bool optimize = false;  // tuning: "optimize"
  std::string text;       // choice, text (paths resolved)
  std::vector<double> numbers;  // numbers (SI)
};

// Where a model parameter's value goes: the member of the model's struct P it sets.
template <class P>
using ParamStore = std::function<void(P&, const SettingValue&)>;

struct Setting {
  std::string section;  // TOML section: "model", "controller", "roa", "simulation"
  std::string name;     // the one name (see above)
  SettingKind kind = SettingKind::real;
  std::string unit;     // user unit; "" dimensionless
  std::string si_unit;  // the SI unit of a model parameter ("" dimensionless or text)
  double si_per_unit = 1.0;
  Range range;          // user units (real, integer)
  std::optional<SettingValue> default_value;  // exact; none = unset unless given
  std::string default_text;  // the default as a user would read it in --help and docs
  std::vector<std::string> choices;
  int count = 0;        // numbers: exactly this many values (0: any number >= 1)
  std::string help;
  std::vector<std::string> aliases;  // legacy keys, accepted (the qualified key always is)
  bool sweepable = false;            // may be a [[sweep.axis]] key
  bool is_path = false;              // text naming a file, relative to the config's folder
  // Where the setting applies, checked in one place (configure): the [analysis] analyses
  // that use it (empty: all, or not an analysis setting), and whether `simulate` (one
  // trajectory, no analysis) does. A given setting that does not apply is an error.
  std::vector<std::string> analyses;
  bool simulate = true;
  bool sweep_only = false;  // only a sweep (`roasweep run`) uses it: the other commands refuse it
  // What the value does to a configuration, and for a solver option the value a
  // configuration holds: hooks of the layer that configures (SettingHooks,
  // sweeps/schema/settings.h, reached through setting_hooks), so that this layer names none
  // of its types. A model's parameter rows leave it empty; settings_for sets it (the value
  // goes into the configuration's parameters under the row's name).
  std::any hooks;
  // A setting of the solver's options: the member it sets, as its path in the solve
  // settings ("roa.tol", "tuning.settling.x0"; "" for the model's parameters, the tuning
  // and the gains). The row's range is the member's (OptionField, in the user unit) and
  // its default is read from default_settings(spec): the structs' in-class defaults with
  // the model's scale, written once in the struct. An [analysis] setting of an engine
  // region option: the member it becomes ("RaySearchOptions::tol"), its range and default
  // that struct's.
  std::string option;
  // A model parameter: a ParamStore<P> for the model's struct P (empty: the model reads the
  // value itself, a special case its build() states).
  std::any store;

  std::string cli_flag() const;                     // "--scan-step"
  std::string qualified_key() const;                // "scan_step_mm"
  bool matches(const std::string& key) const;       // name, qualified key or alias
  std::string help_text() const;                    // help + " [unit; range; default]"
  std::string type_name() const;                    // metavar in --help: the unit, TEXT, ...
};

// ---- A model's parameter rows (section "model", sweepable unless marked).

// A user unit: its name, the SI unit and the factor (SI value = user value x si_per_unit).
struct Unit {
  std::string name;     // "" dimensionless
  std::string si;
  double si_per_unit = 1.0;
};
inline const Unit dimensionless{};
namespace units {
inline const Unit mm{"mm", "m", 1e-3};
inline const Unit per_s{"1/s", "1/s"};
inline const Unit gram{"g", "kg", 1e-3};
inline const Unit ohm{"ohm", "ohm"};
inline const Unit henry{"H", "H"};
inline const Unit volt{"V", "V"};
inline const Unit m_per_s2{"m/s^2", "m/s^2"};
inline const Unit coil_constant{"N*m^2/A^2", "N*m^2/A^2"};
}  // namespace units

// The shortest text of `si` in a unit (SI = user value x si_per_unit) that reads back as
// exactly `si`: 6 significant digits when they suffice ("81.62"), more when the value
// needs them ("3316.3309511447352", 4690/sqrt(2)), so a default shown in --help and docs,
// typed back, is the default.
inline std::string exact_text(double si, double si_per_unit) {
  const double user = si / si_per_unit;
  std::string text;
  for (int digits = 6; digits <= 17; ++digits) {
    char format[16];  // "%.17g" needs 6 bytes; room for any int keeps -Wformat-truncation quiet
    std::snprintf(format, sizeof format, "%%.%dg", digits);
    text = fmt_num(user, format);
    if (std::strtod(text.c_str(), nullptr) * si_per_unit == si) break;
  }
  return text;
}

// A number parameter stored in `member` of P; its default is defaults.*member (the struct's
// in-class default unless the model passes its own), read in the user unit for the docs.
template <class P>
Setting param(std::string name, double P::*member, const Unit& unit, Range range, std::string help,
              const P& defaults = P{}) {
  Setting s;
  s.section = "model";
  s.name = std::move(name);
  s.unit = unit.name;
  s.si_unit = unit.si;
  s.si_per_unit = unit.si_per_unit;
  s.range = range;
  s.help = std::move(help);
  s.sweepable = true;
  s.default_value = SettingValue{.si = defaults.*member};
  s.default_text = exact_text(defaults.*member, unit.si_per_unit);
  s.store = ParamStore<P>([member](P& p, const SettingValue& v) { p.*member = v.si; });
  return s;
}

// A whole-number parameter (dimensionless), e.g. a polynomial order.
template <class P>
Setting param(std::string name, int P::*member, Range range, std::string help, const P& defaults = P{}) {
  Setting s;
  s.section = "model";
  s.name = std::move(name);
  s.kind = SettingKind::integer;
  s.range = range;
  s.help = std::move(help);
  s.sweepable = true;
  s.default_value = SettingValue{.si = static_cast<double>(defaults.*member)};
  s.default_text = fmt_num(defaults.*member, "%g");
  s.store = ParamStore<P>([member](P& p, const SettingValue& v) { p.*member = static_cast<int>(std::lround(v.si)); });
  return s;
}

// A text parameter (a name, or a path when `is_path`).
template <class P>
Setting param(std::string name, std::string P::*member, std::string help, bool is_path = false,
              const P& defaults = P{}) {
  Setting s;
  s.section = "model";
  s.name = std::move(name);
  s.kind = SettingKind::text;
  s.help = std::move(help);
  s.sweepable = true;
  s.is_path = is_path;
  s.default_value = SettingValue{.text = defaults.*member};
  s.default_text = defaults.*member;
  s.store = ParamStore<P>([member](P& p, const SettingValue& v) { p.*member = v.text; });
  return s;
}

// The row without a default: unset unless given (the member keeps its in-class value).
inline Setting unset(Setting s) {
  s.default_value.reset();
  s.default_text.clear();
  return s;
}

// The row not sweepable (a [[sweep.axis]] may not name it).
inline Setting not_swept(Setting s) {
  s.sweepable = false;
  return s;
}

}  // namespace roasweep
