// The other side of each library comparison (bench/README.md, "Libraries"), so that
// bench/micro.cpp times library and hand-written code side by side in one run
// (bench/README.md, "Libraries"): the hand-written code a library replaced (verbatim from
// the engine before the change), and the library candidates that were not adopted. Not
// used by the program.
#pragma once
#include <boost/math/tools/toms748_solve.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string_view>

namespace roasweep::bench::alt {

// outputs/journal.cpp before commit 7e9b266: table-driven CRC-32 (reflected 0xEDB88320).
inline std::uint32_t crc32_table(std::string_view data) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Candidate for engine/roots.cpp brent_root, not adopted (slower, bench/README.md): the
// same contract by Boost.Math's TOMS Algorithm 748 (Alefeld, Potra & Shi 1995), with the
// bracket's width as the stopping test and its midpoint as the root.
inline double toms748_root(const std::function<double(double)>& f, double a, double b, double xtol) {
  const double fa = f(a), fb = f(b);
  if (fa == 0) return a;
  if (fb == 0) return b;
  if (fa * fb > 0) throw std::invalid_argument("toms748_root: root not bracketed");
  std::uintmax_t iterations = 200;
  const auto r = boost::math::tools::toms748_solve(
      std::cref(f), a, b, fa, fb, [xtol](double lo, double hi) { return std::abs(hi - lo) <= xtol; },
      iterations);
  return 0.5 * (r.first + r.second);
}

}  // namespace roasweep::bench::alt
