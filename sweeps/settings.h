// The settings schema (docs/architecture.md, "One schema, many views"): one declarative
// table of every setting a user can give — the model's parameters (ParamSpec rows the
// model contributes), the controller tuning, the ROA' search and the solver — with its
// name, unit, range, default, help and where it goes. The TOML reader (sweeps/config.cpp),
// every CLI command (sweeps/cli_common.cpp), `--help`, the Python binding and the docs
// (`roasweep schema`) are views of this table: none of them lists a setting by hand, and
// every value is validated by the same code with the same message.
//
// Names: a setting has one name everywhere — the TOML key in its section, the CLI flag
// (--scan-step; underscores become dashes), the Python keyword, the HDF5 axis when it is
// swept. Its value is in the setting's user unit (mm, mm/s, s), stated once here. The
// unit-qualified key (scan_step_mm, slew_rate_mm_per_s: the form JSON output uses) is
// accepted as the same setting, and so are the legacy names listed in `aliases`.
#pragma once
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "models/model.h"
#include "sweeps/point.h"

namespace roasweep {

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

// What the settings configure: the model's parameters and how a point is solved.
struct Configured {
  ParamValues params;   // SI; given ones marked explicit
  SolveSettings solve;
};

struct Setting {
  std::string section;  // TOML section: "model", "controller", "roa", "simulation"
  std::string name;     // the one name (see above)
  SettingKind kind = SettingKind::real;
  std::string unit;     // user unit; "" dimensionless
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
  std::function<void(Configured&, const SettingValue&, bool given)> apply;
  // A setting of the solver's options: the member it sets, as its path in SolveSettings
  // ("roa.tol", "tuning.settling.x0"; "" for the model's parameters, the tuning and the
  // gains), and its value there. The row's range is the member's (OptionField, in the
  // user unit) and its default is read from default_settings(spec): the structs' in-class
  // defaults with the model's scale, written once in the struct.
  std::string option;
  std::function<SettingValue(const SolveSettings&)> read;

  std::string cli_flag() const;                     // "--scan-step"
  std::string qualified_key() const;                // "scan_step_mm"
  bool matches(const std::string& key) const;       // name, qualified key or alias
  std::string help_text() const;                    // help + " [unit; range; default]"
  std::string type_name() const;                    // metavar in --help: the unit, TEXT, ...
};

// All settings of a model, in documentation order: [model] parameters, [controller],
// [roa], [simulation].
std::vector<Setting> settings_for(const ModelSpec& spec);

// The setting a key means (name, qualified key or alias) within `section` ("" = any).
const Setting* find_setting(const std::vector<Setting>& table, const std::string& key,
                            const std::string& section = "");

// Parses one user-typed value (CLI, Python, a TOML string) of `s`; `where` prefixes every
// message ("--slew-rate", "fig5.toml:12: [model] slew_rate"). `base_dir` resolves relative
// paths (is_path). Throws InputError "WHERE = VALUE is out of range; allowed ...".
SettingValue parse_setting_text(const Setting& s, const std::string& text, const std::string& where,
                                const std::string& base_dir = "");
// Checks a number already parsed (TOML numbers) and converts it to SI.
SettingValue check_setting_number(const Setting& s, double user_value, const std::string& where);
// The same for a list of numbers (TOML arrays) of a numbers setting: the count, then every
// value's range ("WHERE value 2 = ... is out of range; allowed ...").
SettingValue check_setting_numbers(const Setting& s, const std::vector<double>& user_values,
                                   const std::string& where);

// Parses a whole string as a finite double; throws InputError "WHAT = 'TEXT' is not a
// finite number".
double parse_number(const std::string& text, const std::string& what);

// Names a setting in the style of the input it came from (for cross-setting messages).
using SettingNamer = std::function<std::string(const Setting&)>;

// Applies `given` (setting -> value) over the defaults of every setting, then the checks
// that involve several settings (scan_step <= scan_max, tuning_min < tuning_max, ...), so a
// configuration is valid before any work starts. Throws InputError naming the settings.
// `command`: the command the settings are for ("simulate" refuses the settings it does
// not use; "" = roa, slice, run, Python roa).
Configured configure(const ModelSpec& spec, const std::vector<Setting>& table,
                     const std::map<const Setting*, SettingValue>& given, const SettingNamer& name,
                     const std::string& command = "");

// The same checks on already-configured settings: SolveSettings::IsValid (each options
// struct's IsValid; a violation named by the settings' names, in their units), then the
// [analysis] settings and the work estimate.
void check_settings(const ModelSpec& spec, const std::vector<Setting>& table, const Configured& c,
                    const SettingNamer& name);

// Key -> text inputs (Python keywords, tests): every key resolved against the table (with
// "did you mean"), parsed, configured. Throws InputError.
Configured configure_from_text(const ModelSpec& spec, const std::map<std::string, std::string>& kv,
                               const std::string& base_dir = "", const std::string& command = "");

}  // namespace roasweep
