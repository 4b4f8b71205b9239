// Command-line view of the settings schema (sweeps/schema/settings.h): one flag per setting of
// the chosen model (--slew-rate, --beta, --tol, --horizon ...), its help in one format
// ("help [unit; range; default]"), its value validated by the schema with the schema's
// message. Flags are registered for one model only — the one `--model` names (found in
// argv before the parser is built) — so `--help` is per model and a flag the model does
// not have is an error naming the model, with "did you mean" for typos. Legacy and
// unit-qualified spellings (--tol-mm) are accepted without cluttering --help.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "models/model.h"
#include "sweeps/cli/cli.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

// The value of `--model NAME` / `--model=NAME` in argv (the subcommand's arguments), or
// pm_levitation. Throws InputError (with "did you mean") for an unknown model.
const ModelSpec& model_from_args(const std::vector<std::string>& args);

// Help text for command options that are not settings, in the settings' format.
std::string option_help(const std::string& help, const std::string& unit, const std::string& range,
                        const std::string& default_text);

// --fail-on FLAG,...: the status flags that make the command exit 1 besides the failing
// ones (sweeps/run/point.h, status_bits). Help lists every flag and the exit rule.
void add_fail_on_option(cli::App& sub, std::string& text);

// A CLI11 check of a command option that is not a setting: a decimal number (an integer
// when `integer`) in [lo, hi]; the failure reads "FLAG = VALUE is out of range; allowed
// [lo, hi]" (sweeps/cli/main.cpp prints it).
cli::Check number_in(double lo, double hi, bool integer);

struct SettingsArgs {
  const ModelSpec* spec = nullptr;
  std::vector<Setting> table;
  std::map<const Setting*, std::string> raw;  // given on the command line, as typed
  std::map<const Setting*, std::string> flag;  // the spelling used, for messages
  bool optimize_flag = false;                 // --optimize-<tuning>
  std::string model_name;                     // --model (already resolved into spec)
  std::string command;                        // "simulate" refuses settings it does not use
};

// Registers --model and one flag per setting of `spec` on `sub` (which must allow extras:
// aliases and unknown flags are resolved by resolve_settings).
void add_settings_options(cli::App& sub, SettingsArgs& args, const ModelSpec& spec);

// Every given flag parsed and validated, aliases and unknown flags in sub.remaining()
// resolved or refused, then configured over the defaults. Throws InputError.
Configured resolve_settings(SettingsArgs& args, const cli::App& sub);

}  // namespace roasweep
