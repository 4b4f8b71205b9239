#include "sweeps/cli/cli_common.h"

#include <cmath>
#include <set>

#include "engine/error.h"
#include "engine/message.h"
#include "engine/text.h"
#include "models/registry.h"
#include "sweeps/run/point.h"

namespace roasweep {

const ModelSpec& model_from_args(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--model" && i + 1 < args.size()) return find_model(args[i + 1]);
    if (args[i].rfind("--model=", 0) == 0) return find_model(args[i].substr(8));
  }
  return default_model();
}

std::string option_help(const std::string& help, const std::string& unit, const std::string& range,
                        const std::string& default_text) {
  std::string h = help + " [" + unit;
  if (!range.empty()) h += (unit.empty() ? "" : "; ") + range;
  return h + (unit.empty() && range.empty() ? "" : "; ") + "default " +
         (default_text.empty() ? std::string("unset") : default_text) + "]";
}

void add_fail_on_option(cli::App& sub, std::string& text) {
  std::vector<std::string> names;
  for (const StatusBitInfo& b : status_bits()) names.push_back(b.name);
  sub.add_option("--fail-on", text,
                 option_help("exit 1 also when a point carries one of these status flags (for CI): a "
                             "comma-separated list of " + join(names) + ", or any",
                             "", "", "only " + [] {
                               std::vector<std::string> f;
                               for (const StatusBitInfo& b : status_bits())
                                 if (b.fails) f.push_back(b.name);
                               return join(f);
                             }()))
      ->type_name("FLAG,...");
}

namespace {

std::string group_of(const Setting& s, const ModelSpec& spec) {
  if (s.section == "model") return "Model parameters of " + spec.name;
  if (s.section == "controller") return "Controller tuning";
  if (s.section == "roa") return "ROA' search";
  if (s.section == "analysis") return "Analysis beyond the line (slices, basins)";
  return "Simulation";
}

std::string undashed(std::string s) {
  for (char& c : s)
    if (c == '-') c = '_';
  return s;
}

// The models other than `spec` that have a setting spelled `key`.
std::vector<std::string> owners_of(const std::string& key, const ModelSpec& spec) {
  std::vector<std::string> owners;
  for (const ModelSpec* m : models()) {
    if (m == &spec) continue;
    if (find_setting(settings_for(*m), key)) owners.push_back(m->name);
  }
  return owners;
}

[[noreturn]] void unknown_flag(const std::string& token, const SettingsArgs& a, const cli::App& sub) {
  const std::string key = undashed(token.substr(2, token.find('=') == std::string::npos ? std::string::npos
                                                                                           : token.find('=') - 2));
  const std::vector<std::string> owners = owners_of(key, *a.spec);
  if (!owners.empty())
    throw InputError("--" + dashed(key) + " is not a setting of model '" + a.spec->name + "' (it is one of " +
                     join(owners) + "'s); see 'roasweep " + sub.get_name() + " --model " + a.spec->name +
                     " --help'");
  std::vector<std::string> flags;
  for (const std::string& n : sub.long_names()) flags.push_back("--" + n);
  throw InputError(token.substr(0, token.find('=')) + ": unknown flag" +
                   did_you_mean(token.substr(0, token.find('=')), flags) + "; see 'roasweep " + sub.get_name() +
                   " --help'");
}

}  // namespace

void add_settings_options(cli::App& sub, SettingsArgs& a, const ModelSpec& spec) {
  a.spec = &spec;
  a.table = settings_for(spec);
  std::vector<std::string> names;
  for (const ModelSpec* m : models()) names.push_back(m->name);
  sub.add_option("--model", a.model_name,
                 option_help("the system: " + join(names) + "; --help then lists its flags", "", "",
                             default_model().name))
      ->type_name("NAME");
  for (const Setting& s : a.table) {
    const Setting* sp = &s;
    // Settings the command does not use stay parseable (for the error naming where they
    // apply) but are hidden from its --help (CLI11: an empty group).
    const std::string group =
        (a.command == "simulate" && !s.simulate) || s.sweep_only ? std::string() : group_of(s, spec);
    if (s.kind == SettingKind::boolean) {
      // --name (true), --name true|false, --name=false, or --no-name.
      sub.add_option_function(
             s.cli_flag(),
             [&a, sp](const std::string& v) {
               a.raw[sp] = v.empty() ? "true" : v;
               a.flag[sp] = sp->cli_flag();
             },
             s.help_text())
          ->expected(0, 1)
          ->default_str("")
          ->type_name("[true|false]")
          ->group(group);
      const std::string no = "--no-" + dashed(s.name);
      sub.add_flag_function(no, [&a, sp, no](std::int64_t) { a.raw[sp] = "false"; a.flag[sp] = no; },
                            "the same as " + s.cli_flag() + " false")
          ->group(group);
      continue;
    }
    sub.add_option_function(
           s.cli_flag(), [&a, sp](const std::string& v) { a.raw[sp] = v; a.flag[sp] = sp->cli_flag(); },
           s.help_text())
        ->type_name(s.type_name())
        ->group(group);
    if (s.kind == SettingKind::tuning)
      sub.add_flag_function("--optimize-" + dashed(s.name), [&a](std::int64_t) { a.optimize_flag = true; },
                            "the same as " + s.cli_flag() + " optimize (the default)")
          ->group(group);
  }
}

Configured resolve_settings(SettingsArgs& a, const cli::App& sub) {
  // Aliases (--tol-mm, --slew-rate-mm-per-s) and unknown flags, from what CLI11 left over.
  const std::vector<std::string> rest = sub.remaining();
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const std::string& t = rest[i];
    if (t.rfind("--", 0) != 0) throw InputError("unexpected argument '" + t + "'; see 'roasweep " + sub.get_name() + " --help'");
    const auto eq = t.find('=');
    const std::string key = undashed(t.substr(2, eq == std::string::npos ? std::string::npos : eq - 2));
    const Setting* s = find_setting(a.table, key);
    if (!s || s->kind == SettingKind::boolean) unknown_flag(t, a, sub);
    std::string value;
    if (eq != std::string::npos) value = t.substr(eq + 1);
    else if (i + 1 < rest.size()) value = rest[++i];
    else throw InputError(t + ": needs a value");
    if (a.raw.count(s)) throw InputError(t + ": " + a.flag[s] + " is given twice");
    a.raw[s] = value;
    a.flag[s] = t.substr(0, eq);
  }
  std::map<const Setting*, SettingValue> given;
  for (const auto& [s, text] : a.raw) given[s] = parse_setting_text(*s, text, a.flag[s]);
  if (a.optimize_flag) {
    const Setting* t = a.spec->tuning ? find_setting(a.table, a.spec->tuning->name, "controller") : nullptr;
    if (t && a.raw.count(t) && !given[t].optimize)
      throw InputError("give either " + t->cli_flag() + " or --optimize-" + dashed(t->name) + ", not both");
    if (t) given[t] = SettingValue{.optimize = true};
  }
  return configure(*a.spec, a.table, given, [&a](const Setting& s) { return a.flag.count(&s) ? a.flag.at(&s) : s.cli_flag(); },
                   a.command);
}

cli::Check number_in(double lo, double hi, bool integer) {
  const std::string range = "[" + fmt_num(lo) + ", " + fmt_num(hi) + "]";
  return cli::Check(
      [=](std::string& v) -> std::string {
        double x = 0;
        try {
          x = parse_number(v, "");
        } catch (const InputError&) {
          return "= '" + shown(v) + "' is not " + (integer ? "an integer" : "a decimal number") + "; allowed " + range;
        }
        if (integer && x != std::floor(x)) return "= " + shown(v) + " is not an integer; allowed " + range;
        if (!(x >= lo && x <= hi)) return "= " + shown(v) + " is out of range; allowed " + range;
        return "";
      },
      (integer ? "INT in " : "NUMBER in ") + range);
}

}  // namespace roasweep
