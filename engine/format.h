// The project's one number formatter for messages and text output: printf's %g with
// `digits` significant digits (C99 7.19.6.1). digits = 6 is what std::ostream prints by
// default; 17 round-trips any double.
#pragma once
#include <cstdio>
#include <string>

namespace roasweep {

inline std::string format_g(double v, int digits = 6) {
  char b[40];  // "%.17g" needs at most 24 characters ("-1.2345678901234567e-308")
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace roasweep
