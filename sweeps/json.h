// A minimal JSON writer for CLI output (no parsing needed anywhere in roasweep).
#pragma once
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace roasweep::json {

inline std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

inline std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Builds {"k": v, ...} preserving insertion order.
class Object {
 public:
  Object& raw(const std::string& k, const std::string& v) {
    items_.push_back(quote(k) + ": " + v);
    return *this;
  }
  Object& num(const std::string& k, double v) { return raw(k, number(v)); }
  Object& integer(const std::string& k, long v) { return raw(k, std::to_string(v)); }
  Object& str(const std::string& k, const std::string& v) { return raw(k, quote(v)); }
  Object& boolean(const std::string& k, bool v) { return raw(k, v ? "true" : "false"); }
  Object& nums(const std::string& k, const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + number(v[i]);
    return raw(k, s + "]");
  }
  std::string dump(int indent = 2) const {
    const std::string pad(indent, ' ');
    std::string s = "{\n";
    for (std::size_t i = 0; i < items_.size(); ++i)
      s += pad + items_[i] + (i + 1 < items_.size() ? ",\n" : "\n");
    return s + "}";
  }
  std::string compact() const {
    std::string s = "{";
    for (std::size_t i = 0; i < items_.size(); ++i) s += (i ? ", " : "") + items_[i];
    return s + "}";
  }

 private:
  std::vector<std::string> items_;
};

}  // namespace roasweep::json
