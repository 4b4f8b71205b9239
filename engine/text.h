// Text helpers shared by every layer: the one number formatter, unit tokens for
// unit-qualified keys, and "did you mean" suggestions for names a user mistyped.
// (docs/architecture.md, "One schema, many views": every view formats numbers and
// spells unit-qualified keys through these, so they read the same everywhere.)
#pragma once
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace roasweep {


// printf-style formatting of one double, e.g. fmt_num(x, "%.3f"). Default "%.10g": the
// shortest text that names a user-typed value exactly enough for messages.
inline std::string fmt_num(double v, const char* printf_format = "%.10g");

// The identifier form of a unit, appended to a quantity's name where the value crosses a
// text interface without unit metadata (JSON keys, unit-qualified config keys):
//   "mm" -> "mm", "mm/s" -> "mm_per_s", "Pa*s" -> "pa_s", "1/s" -> "per_s",
//   "kg/m^3" -> "kg_per_m3", "m/(s^2*A)" -> "m_per_s2_a", "" -> "".
std::string unit_token(std::string_view unit);

// name, or name + "_" + unit_token(unit) when the unit is not empty.
std::string qualified_key(const std::string& name, std::string_view unit);

// The candidate closest to `word` (case-insensitive edit distance, with transpositions)
// when it is close enough to be a plausible typo, or a candidate `word` is a prefix of.
std::optional<std::string> closest_match(const std::string& word,
                                         const std::vector<std::string>& candidates);
// " (did you mean 'X'?)" or "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

// "a, b, c"
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");


// ---- definitions ----


inline std::string fmt_num(double v, const char* printf_format) {
  char b[64];
  std::snprintf(b, sizeof b, printf_format, v);
  return b;
}

inline std::string unit_token(std::string_view unit) {
  std::string u;
  for (char c : unit) u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (u.rfind("1/", 0) == 0) u = "per_" + u.substr(2);
  std::string t;
  for (char c : u) {
    if (c == '/') t += "_per_";
    else if (c == '*' || c == ' ') t += '_';
    else if (c == '^' || c == '(' || c == ')') continue;
    else t += c;
  }
  return t;
}

inline std::string qualified_key(const std::string& name, std::string_view unit) {
  const std::string t = unit_token(unit);
  return t.empty() ? name : name + "_" + t;
}

namespace text_detail {

inline std::string lower(const std::string& s) {
  std::string r = s;
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

// Optimal string alignment distance (Levenshtein with adjacent transpositions).
inline std::size_t distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

}  // namespace text_detail

inline std::optional<std::string> closest_match(const std::string& word,
                                         const std::vector<std::string>& candidates) {
  const std::string w = text_detail::lower(word);
  if (w.empty()) return std::nullopt;
  std::optional<std::string> best;
  std::size_t best_d = 0;
  for (const std::string& c : candidates) {
    const std::string lc = text_detail::lower(c);
    std::size_t d = text_detail::distance(w, lc);
    // A prefix ("soybean" of "soybean_oil") counts as close.
    if (lc.size() > w.size() && lc.compare(0, w.size(), w) == 0 && w.size() >= 3) d = std::min<std::size_t>(d, 1);
    if (!best || d < best_d) {
      best = c;
      best_d = d;
    }
  }
  const std::size_t allowed = std::max<std::size_t>(2, w.size() / 3);
  if (best && best_d <= allowed && best_d < std::max(w.size(), best->size())) return best;
  return std::nullopt;
}

inline std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const auto m = closest_match(word, candidates);
  return m ? " (did you mean '" + *m + "'?)" : "";
}

inline std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? sep : "") + items[i];
  return s;
}

}  // namespace roasweep
