// The one file that includes CLI11 (sweeps/cli/cli.h): each call forwards to CLI11's.
#include "sweeps/cli/cli.h"

#include <CLI/CLI.hpp>
#include <iostream>

#include "engine/message.h"
#include "engine/text.h"

namespace roasweep::cli {

Check::Check(std::function<std::string(std::string&)> fn, const std::string& description)
    : v_(std::make_shared<const CLI::Validator>(std::move(fn), description)) {}

Check Range(int lo, int hi) { return Check(std::make_shared<const CLI::Validator>(CLI::Range(lo, hi))); }
Check Range(double lo, double hi) { return Check(std::make_shared<const CLI::Validator>(CLI::Range(lo, hi))); }
const Check PositiveNumber(std::make_shared<const CLI::Validator>(CLI::PositiveNumber));

Option* Option::required() {
  o_->required();
  return this;
}
Option* Option::check(const Check& c) {
  o_->check(c.validator());
  return this;
}
Option* Option::group(const std::string& name) {
  o_->group(name);
  return this;
}
Option* Option::type_name(const std::string& name) {
  o_->type_name(name);
  return this;
}
Option* Option::each(std::function<void(const std::string&)> f) {
  o_->each([f = std::move(f)](const std::string& v) { f(v); });
  return this;
}
Option* Option::expected(int min, int max) {
  o_->expected(min, max);
  return this;
}
Option* Option::default_str(const std::string& text) {
  o_->default_str(text);
  return this;
}
Option* Option::capture_default_str() {
  o_->capture_default_str();
  return this;
}

App* App::add_subcommand(const std::string& name, const std::string& description) {
  subcommands_.push_back(std::make_unique<App>(a_->add_subcommand(name, description)));
  return subcommands_.back().get();
}
void App::allow_extras() { a_->allow_extras(); }
void App::footer(const std::string& text) { a_->footer(text); }
void App::callback(std::function<void()> f) { a_->callback(std::move(f)); }

Option* App::keep(CLI::Option* o) {
  options_.emplace_back(o);
  return &options_.back();
}
Option* App::add_option(const std::string& name, std::string& value, const std::string& help) {
  return keep(a_->add_option(name, value, help));
}
Option* App::add_option(const std::string& name, int& value, const std::string& help) {
  return keep(a_->add_option(name, value, help));
}
Option* App::add_option(const std::string& name, double& value, const std::string& help) {
  return keep(a_->add_option(name, value, help));
}
Option* App::add_option(const std::string& name, std::vector<std::string>& values, const std::string& help) {
  return keep(a_->add_option(name, values, help));
}
Option* App::add_flag(const std::string& name, bool& value, const std::string& help) {
  return keep(a_->add_flag(name, value, help));
}
Option* App::add_option_function(const std::string& name, std::function<void(const std::string&)> f,
                                 const std::string& help) {
  return keep(a_->add_option_function<std::string>(name, std::move(f), help));
}
Option* App::add_flag_function(const std::string& name, std::function<void(std::int64_t)> f, const std::string& help) {
  return keep(a_->add_flag_function(name, std::move(f), help));
}

std::vector<std::string> App::remaining() const { return a_->remaining(); }
std::string App::get_name() const { return a_->get_name(); }
std::vector<std::string> App::long_names() const {
  std::vector<std::string> names;
  for (const CLI::Option* o : a_->get_options())
    for (const std::string& n : o->get_lnames()) names.push_back(n);
  return names;
}

namespace {

// CLI11's parse errors in the project's own words: one line naming the flag and the value
// and what is allowed (CLI11's texts such as "At Most 1 required but received 2" are for
// programmers).
std::string parse_error_text(const CLI::ParseError& e, const std::vector<std::string>& commands) {
  const std::string m = e.what();
  const auto colon = m.find(": ");
  const std::string name = colon == std::string::npos ? "" : m.substr(0, colon);
  const std::string rest = colon == std::string::npos ? m : m.substr(colon + 2);
  auto number_after = [&](const std::string& key) -> std::string {
    const auto at = m.find(key);
    if (at == std::string::npos) return "";
    const auto b = at + key.size();
    return m.substr(b, m.find_first_not_of("0123456789", b) - b);
  };
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    if (m.find("At Most") != std::string::npos)
      return name + " is given " + number_after("received ") + " times; give it once (it takes one value)";
    if (m.find("At least") != std::string::npos || m.find("required") != std::string::npos)
      return (name.empty() ? m : name) + ": a value is missing (" + (name.empty() ? "" : name + " VALUE") + ")";
    const auto to = m.find("arguments to ");
    if (to != std::string::npos) {
      const std::string flag = m.substr(to + 13, m.find(',', to) - to - 13);
      return flag + " takes " + number_after("exactly ") + " value(s), got " + number_after("got ");
    }
  }
  if (dynamic_cast<const CLI::ValidationError*>(&e)) {
    if (rest.rfind("= ", 0) == 0) return name + " " + rest;  // the range checks of cli_common.h
    return shown(m, 300);
  }
  if (dynamic_cast<const CLI::ConversionError*>(&e)) {
    if (m.find("too many inputs for a flag") != std::string::npos)
      return name + " is a flag: it takes no value (give " + name + " alone)";
    if (m.rfind("Could not convert: ", 0) == 0) return shown(m.substr(19), 300) + " is not a valid value";
    return shown(m, 300);
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    const auto list = m.find(": ");
    return "unexpected argument" + std::string(m.find("arguments were") != std::string::npos ? "s " : " ") +
           shown(list == std::string::npos ? m : m.substr(list + 2), 200) + " (roasweep SUBCOMMAND --help lists the flags)";
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e) && m.rfind("A subcommand", 0) == 0)
    return "a subcommand is required: " + join(commands) + " (roasweep --help)";
  return shown(m, 300);
}

}  // namespace

Program::Program(const std::string& description)
    : root_(std::make_unique<CLI::App>(description)), app_(std::make_unique<App>(root_.get())) {}
Program::~Program() = default;

void Program::require_subcommand(int n) { root_->require_subcommand(n); }
void Program::set_version_flag(const std::string& name, const std::string& text) { root_->set_version_flag(name, text); }
void Program::footer(const std::string& text) { root_->footer(text); }

void Program::parse(int argc, const char* const* argv) { root_->parse(argc, argv); }

int Program::parse_or_report(int argc, const char* const* argv, const std::vector<std::string>& commands) {
  try {
    root_->parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root_->exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root_->exit(e);
  } catch (const CLI::CallForVersion& e) {
    return root_->exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "roasweep: error: " << message_line(parse_error_text(e, commands)) << "\n";
    return 2;
  }
  return -1;
}

}  // namespace roasweep::cli
