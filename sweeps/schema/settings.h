// The settings schema (docs/architecture.md, "One schema, many views"): one declarative
// table of every setting a user can give — the model's parameters (the rows the model
// declares, models/setting.h), the controller tuning, the ROA' search and the solver —
// with its name, unit, range, default, help and where it goes. The TOML reader
// (sweeps/schema/config.cpp), every CLI command (sweeps/cli/cli_common.cpp), `--help`, the Python
// binding and the docs (`roasweep schema`) are views of this table: none of them lists a
// setting by hand, and every value is validated by the same code with the same message.
// A setting's names and units: models/setting.h.
#pragma once
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "models/model.h"
#include "sweeps/run/point.h"

namespace roasweep {

// What the settings configure: the model's parameters and how a point is solved.
struct Configured {
  ParamValues params;   // SI; given ones marked explicit
  SolveSettings solve;
};

// What a row's value does (the hooks of a Setting, models/setting.h): `apply` sets it in a
// configuration (given: typed by the user, else its default); `read`, for a solver option
// (Setting::option), gives the value the solve settings hold (empty for the other rows).
struct SettingHooks {
  std::function<void(Configured&, const SettingValue&, bool given)> apply;
  std::function<SettingValue(const SolveSettings&)> read;
};

// The row's hooks, to set them (created empty on first use).
SettingHooks& setting_hooks(Setting& s);
// The row's hooks (both empty for a row that has none).
const SettingHooks& setting_hooks(const Setting& s);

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
// not use; "run" a sweep's config, the only one that takes sweep_only settings; "" = roa,
// slice, Python roa).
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
