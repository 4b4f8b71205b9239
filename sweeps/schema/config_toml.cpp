// Reading the values of a TOML document with messages naming the file, line, section and
// key (sweeps/schema/config_toml.h).
#include "sweeps/schema/config_toml.h"

#include <cmath>
#include <cstdio>

#include "engine/text.h"

namespace roasweep::config_toml {

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

std::string printable(std::string_view in) {
  std::string s;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto c = static_cast<unsigned char>(in[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    bool ok = len > 0 && i + len <= in.size();
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(in[i + k]) >> 6) == 0x2;
    if (len == 1 && (c < 0x20 || c == 0x7f)) ok = false;
    if (ok) {
      s.append(in.substr(i, len));
      i += len - 1;
      continue;
    }
    char b[8];
    if (c == '\n') std::snprintf(b, sizeof b, "\\n");
    else if (c == '\t') std::snprintf(b, sizeof b, "\\t");
    else std::snprintf(b, sizeof b, "\\x%02x", c);
    s += b;
  }
  return s;
}

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

void check_keys(const Ctx& c, const toml::table& t, const std::string& section,
                const std::vector<std::string>& allowed) {
  for (auto&& [k, v] : t) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k.str();
    if (ok) continue;
    c.fail(static_cast<int>(k.source().begin.line), section + " " + std::string(k.str()),
           "unknown key" + did_you_mean(std::string(k.str()), allowed) + "; allowed keys here: " + join(allowed));
  }
}

double get_number(const Ctx& c, const toml::node& n, const std::string& where) {
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  if (auto f = n.as_floating_point()) {
    if (!std::isfinite(f->get())) c.fail(line_of(n), where, "must be a finite number");
    return f->get();
  }
  c.fail(line_of(n), where, std::string("wrong type: expected a number, got ") + type_name(n));
}

long get_integer(const Ctx& c, const toml::node& n, const std::string& where) {
  if (auto i = n.as_integer()) return static_cast<long>(i->get());
  c.fail(line_of(n), where, std::string("wrong type: expected an integer, got ") + type_name(n));
}

std::string get_string(const Ctx& c, const toml::node& n, const std::string& where) {
  if (auto s = n.as_string()) return s->get();
  c.fail(line_of(n), where, std::string("wrong type: expected a string, got ") + type_name(n));
}

bool get_bool(const Ctx& c, const toml::node& n, const std::string& where) {
  if (auto b = n.as_boolean()) return b->get();
  c.fail(line_of(n), where, std::string("wrong type: expected true or false, got ") + type_name(n));
}

const toml::table* section(const Ctx& c, const toml::table& root, const std::string& name) {
  const toml::node* n = root.get(name);
  if (!n) return nullptr;
  if (!n->is_table())
    c.fail(line_of(*n), name, std::string("must be a table [") + name + "], got " + type_name(*n));
  return n->as_table();
}

}  // namespace roasweep::config_toml
