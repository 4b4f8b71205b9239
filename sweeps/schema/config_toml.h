// Reading the values of a TOML document (toml++) for the config reader
// (sweeps/schema/config.cpp): each value checked for its type, and every message naming the
// file, line, section and key ("FILE:LINE: [section] key: ...", InputError).
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "engine/error.h"

namespace roasweep::config_toml {

// Control characters and bytes that are not UTF-8 text, escaped (\n, \xHH): a message stays
// one readable line whatever the file held.
std::string printable(std::string_view in);

// Builds messages "FILE:LINE: [section] key: ...".
struct Ctx {
  std::string path;
  [[noreturn]] void fail(int line, const std::string& where, const std::string& msg) const {
    throw InputError(printable(path + ":" + std::to_string(line) + ": " + where + ": " + msg));
  }
};

// "a string", "an integer", ...: the node's TOML type for messages.
const char* type_name(const toml::node& n);
int line_of(const toml::node& n);

// A whole table's keys against the allowed set: an unknown key fails at its line, with the
// nearest allowed key and the allowed set.
void check_keys(const Ctx& c, const toml::table& t, const std::string& section,
                const std::vector<std::string>& allowed);

// A value of the expected type (a number: an integer or a finite float), else fails naming
// `where` and the type found.
double get_number(const Ctx& c, const toml::node& n, const std::string& where);
long get_integer(const Ctx& c, const toml::node& n, const std::string& where);
std::string get_string(const Ctx& c, const toml::node& n, const std::string& where);
bool get_bool(const Ctx& c, const toml::node& n, const std::string& where);

// The table [name] of `root`, null when absent; fails when `name` is not a table.
const toml::table* section(const Ctx& c, const toml::table& root, const std::string& name);

}  // namespace roasweep::config_toml
