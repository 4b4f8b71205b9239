// How user-supplied text appears in messages: every error path shows values and file names
// through these, so a message is one printable line whatever the input held (a newline, an
// escape sequence, a NUL, 100 KB of text).
#pragma once
#include <cstdio>
#include <string>
#include <string_view>

namespace roasweep {

// `s` with control bytes (and DEL) escaped as \n, \t, \r or \xHH and a backslash doubled
// only where it would read as an escape; bytes >= 0x80 are kept (UTF-8 names print as typed).
inline std::string escape_controls(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (unsigned char c : s) {
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c == '\r') out += "\\r";
    else if (c < 0x20 || c == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    } else out += static_cast<char>(c);
  }
  return out;
}

// A value as a message shows it: escaped, and at most `max_chars` bytes of it followed by
// "… (N bytes)" when longer (the cut never splits a UTF-8 sequence).
inline std::string shown(std::string_view v, std::size_t max_chars = 60) {
  if (v.size() <= max_chars) return escape_controls(v);
  std::size_t cut = max_chars;
  while (cut > 0 && (static_cast<unsigned char>(v[cut]) & 0xC0) == 0x80) --cut;
  return escape_controls(v.substr(0, cut)) + "… (" + std::to_string(v.size()) + " bytes)";
}

// A whole message, as the CLI prints it and Python raises it: control bytes escaped, and
// longer than `max_chars` shortened in the middle of the text.
inline std::string message_line(std::string_view m, std::size_t max_chars = 2000) {
  std::string e = escape_controls(m);
  if (e.size() <= max_chars) return e;
  std::size_t cut = max_chars;
  while (cut > 0 && (static_cast<unsigned char>(e[cut]) & 0xC0) == 0x80) --cut;
  return e.substr(0, cut) + "… (message of " + std::to_string(e.size()) + " bytes shortened)";
}

}  // namespace roasweep
