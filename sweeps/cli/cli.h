// The command-line parser behind a small interface. CLI11 is header-only, and its header
// alone costs about 7 CPU seconds (Release) to 10 (sanitizers) in every file that includes
// it, most of it code for objects the header defines in each file; so only sweeps/cli/cli.cpp
// includes it, and the commands (sweeps/cmd_*.cpp, sweeps/cli/cli_common.cpp) register their
// flags through these classes. Each call forwards to the CLI11 call of the same name, with
// CLI11's semantics: parsing, help text and error messages are CLI11's
// (docs/architecture.md "Build and test layout").
#pragma once
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
class Validator;
}  // namespace CLI

namespace roasweep::cli {

// A check of an option's value (a CLI11 Validator).
class Check {
 public:
  // `fn` returns "" when the value is valid, otherwise the message; `description` is shown
  // in --help.
  Check(std::function<std::string(std::string&)> fn, const std::string& description);
  explicit Check(std::shared_ptr<const CLI::Validator> v) : v_(std::move(v)) {}
  const CLI::Validator& validator() const { return *v_; }

 private:
  std::shared_ptr<const CLI::Validator> v_;
};

Check Range(int lo, int hi);        // CLI::Range of an int option
Check Range(double lo, double hi);  // CLI::Range of a double option
extern const Check PositiveNumber;  // CLI::PositiveNumber

// One registered flag or positional argument (a CLI::Option); the setters return `this`
// for chaining, as CLI11's do.
class Option {
 public:
  explicit Option(CLI::Option* o) : o_(o) {}
  Option* required();
  Option* check(const Check& c);
  Option* group(const std::string& name);  // "" hides it from --help
  Option* type_name(const std::string& name);
  Option* each(std::function<void(const std::string&)> f);
  Option* expected(int min, int max);
  Option* default_str(const std::string& text);
  Option* capture_default_str();

 private:
  CLI::Option* o_;
};

// A command (a CLI::App: the program or one of its subcommands). Owns the wrappers of its
// options and subcommands; CLI11 owns the options and subcommands themselves.
class App {
 public:
  explicit App(CLI::App* a) : a_(a) {}
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  App* add_subcommand(const std::string& name, const std::string& description);
  void allow_extras();  // unknown flags are left in remaining()
  void footer(const std::string& text);
  void callback(std::function<void()> f);  // run when the command was given, after parsing it

  Option* add_option(const std::string& name, std::string& value, const std::string& help = "");
  Option* add_option(const std::string& name, int& value, const std::string& help = "");
  Option* add_option(const std::string& name, double& value, const std::string& help = "");
  Option* add_option(const std::string& name, std::vector<std::string>& values, const std::string& help = "");
  Option* add_flag(const std::string& name, bool& value, const std::string& help = "");
  Option* add_option_function(const std::string& name, std::function<void(const std::string&)> f,
                              const std::string& help = "");
  Option* add_flag_function(const std::string& name, std::function<void(std::int64_t)> f,
                            const std::string& help = "");

  std::vector<std::string> remaining() const;  // the arguments CLI11 did not match
  std::string get_name() const;
  std::vector<std::string> long_names() const;  // of every option, without the leading "--"

 private:
  Option* keep(CLI::Option* o);
  CLI::App* a_;
  std::deque<Option> options_;
  std::vector<std::unique_ptr<App>> subcommands_;
};

// The program: the root command, which owns the CLI11 parser.
class Program {
 public:
  explicit Program(const std::string& description);
  ~Program();
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  App& app() { return *app_; }
  void require_subcommand(int n);
  void set_version_flag(const std::string& name, const std::string& text);
  void footer(const std::string& text);

  // CLI11's parse: the chosen subcommand's callback runs; CLI11's errors (std::exception)
  // and the callback's propagate.
  void parse(int argc, const char* const* argv);
  // The program's parse: -1 when it goes on; after --help or --version (printed on stdout)
  // 0; after a parse error 2, the error printed on stderr in the project's words (one line
  // naming the flag, the value and what is allowed; `commands` are listed when none was
  // given). Errors thrown by a callback propagate.
  int parse_or_report(int argc, const char* const* argv, const std::vector<std::string>& commands);

 private:
  std::unique_ptr<CLI::App> root_;
  std::unique_ptr<App> app_;
};

}  // namespace roasweep::cli
