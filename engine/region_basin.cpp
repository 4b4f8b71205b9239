// Basin stability: Monte Carlo over a box of offsets with a counter-based generator
// (engine/region.h).
#include "engine/region.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/line_search.h"
#include "engine/region_jobs.h"

namespace roasweep {

using namespace region_detail;

namespace {

// ---- Philox-based uniform numbers.
double u01(std::uint32_t hi, std::uint32_t lo) {
  const std::uint64_t w = (static_cast<std::uint64_t>(hi) << 32) | lo;
  return static_cast<double>(w >> 11) * 0x1.0p-53;  // [0, 1), 53 bits
}

}  // namespace

// ----------------------------------------------------------- basin stability --

std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> c, std::array<std::uint32_t, 2> k) {
  constexpr std::uint32_t M0 = 0xD2511F53u, M1 = 0xCD9E8D57u, W0 = 0x9E3779B9u, W1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += W0;
      k[1] += W1;
    }
    const std::uint64_t p0 = static_cast<std::uint64_t>(M0) * c[0];
    const std::uint64_t p1 = static_cast<std::uint64_t>(M1) * c[2];
    const auto hi0 = static_cast<std::uint32_t>(p0 >> 32), lo0 = static_cast<std::uint32_t>(p0);
    const auto hi1 = static_cast<std::uint32_t>(p1 >> 32), lo1 = static_cast<std::uint32_t>(p1);
    c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
  }
  return c;
}

const std::vector<OptionField<BasinOptions>>& BasinOptions::fields() {
  using O = BasinOptions;
  static const std::vector<OptionField<O>> f = {
      {"samples", &O::samples, {1, 1e9}},
  };
  return f;
}

std::optional<OptionViolation> BasinOptions::IsValid() const { return check_fields(*this, fields(), "BasinOptions"); }

void BasinOptions::validate(int dim) const {
  require_valid(*this);
  if (static_cast<int>(low.size()) != dim || static_cast<int>(high.size()) != dim)
    throw InputError("basin box: " + std::to_string(low.size()) + " low and " + std::to_string(high.size()) +
                     " high values given, the model has " + std::to_string(dim) + " state components");
  bool volume = false;
  for (std::size_t i = 0; i < low.size(); ++i) {
    if (!std::isfinite(low[i]) || !std::isfinite(high[i]))
      throw InputError("basin box: component " + std::to_string(i) + " [" + num(low[i]) + ", " +
                       num(high[i]) + "] must be finite");
    if (low[i] > high[i])
      throw InputError("basin box: component " + std::to_string(i) + " low = " + num(low[i]) +
                       " > high = " + num(high[i]) + " (an empty box)");
    volume = volume || low[i] < high[i];
  }
  if (!volume)
    throw InputError("basin box: every component has low = high (an empty box: no volume to sample)");
}

void basin_sample(const BasinOptions& opt, long index, double* offset) {
  const std::array<std::uint32_t, 2> key = {static_cast<std::uint32_t>(opt.seed),
                                            static_cast<std::uint32_t>(opt.seed >> 32)};
  const auto k = static_cast<std::uint64_t>(index);
  std::array<std::uint32_t, 4> out{};
  for (std::size_t i = 0; i < opt.low.size(); ++i) {
    if (i % 2 == 0)
      out = philox4x32_10({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k >> 32),
                           static_cast<std::uint32_t>(i / 2), 0u},
                          key);
    const std::size_t w = 2 * (i % 2);
    const double u = u01(out[w], out[w + 1]);
    offset[i] = opt.low[i] == opt.high[i] ? opt.low[i] : opt.low[i] + u * (opt.high[i] - opt.low[i]);
  }
}

WilsonInterval wilson_interval(long successes, long n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(successes) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2 * nn)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denom;
  // The ends are exactly 0 and 1 when no / every sample succeeded (centre ∓ half analytically).
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half), successes == n ? 1.0 : std::min(1.0, centre + half)};
}

double BasinResult::fraction() const {
  return samples() > 0 ? static_cast<double>(converged()) / static_cast<double>(samples()) : kRegionNaN;
}
double BasinResult::wilson_low() const { return wilson_interval(converged(), samples()).low; }
double BasinResult::wilson_high() const { return wilson_interval(converged(), samples()).high; }

BasinResult basin_fraction(const ClosedLoop& loop, const IntegratorOptions& iopt, const BasinOptions& opt,
                           const RegionExec& exec, long begin, long end) {
  const int dim = loop.dim();
  opt.validate(dim);
  if (end < 0) end = opt.samples;
  if (begin < 0 || begin > end || end > opt.samples)
    throw InputError("basin sample range [" + std::to_string(begin) + ", " + std::to_string(end) +
                     "): must lie in [0, " + std::to_string(opt.samples) + "] with begin <= end");
  BasinResult b;
  b.opt = opt;
  b.begin = begin;
  b.end = end;
  b.outcome.resize(static_cast<std::size_t>(end - begin));
  // Blocks of samples aligned to multiples of kBlock of the sample index, so the work of a
  // sample never depends on the range it was asked with.
  constexpr long kBlock = 64;
  const long first_block = begin / kBlock, last_block = end == begin ? first_block : (end - 1) / kBlock + 1;
  const std::size_t nblocks = static_cast<std::size_t>(last_block - first_block);
  std::vector<OutcomeCounts> block_counts(nblocks);
  for_each_job(nblocks, exec, [&](std::size_t jb, Integrator& integ) {
    std::vector<double> offset(static_cast<std::size_t>(dim)), x0(static_cast<std::size_t>(dim));
    const long lo = std::max(begin, (first_block + static_cast<long>(jb)) * kBlock);
    const long hi = std::min(end, (first_block + static_cast<long>(jb) + 1) * kBlock);
    for (long k = lo; k < hi; ++k) {
      basin_sample(opt, k, offset.data());
      b.outcome[static_cast<std::size_t>(k - begin)] =
          simulate_offset(loop, integ, iopt, offset.data(), x0.data(), block_counts[jb]);
    }
  });
  for (const OutcomeCounts& c : block_counts) b.counts += c;
  return b;
}

BasinResult merge_basin(std::vector<BasinResult> parts) {
  std::sort(parts.begin(), parts.end(),
            [](const BasinResult& x, const BasinResult& y) { return x.begin < y.begin; });
  BasinResult m;
  if (parts.empty()) return m;
  m.opt = parts.front().opt;
  m.begin = m.end = parts.front().begin;
  for (const BasinResult& p : parts) {
    if (p.opt.low != m.opt.low || p.opt.high != m.opt.high || p.opt.samples != m.opt.samples ||
        p.opt.seed != m.opt.seed)
      throw InputError("basin merge: sample range [" + std::to_string(p.begin) + ", " + std::to_string(p.end) +
                       ") is of another box, sample count or seed (seed " + std::to_string(p.opt.seed) +
                       " vs " + std::to_string(m.opt.seed) + ")");
    if (p.begin != m.end)
      throw InputError("basin merge: sample range [" + std::to_string(p.begin) + ", " + std::to_string(p.end) +
                       ") does not start where the previous ends (" + std::to_string(m.end) +
                       "): a gap or an overlap");
    m.outcome.insert(m.outcome.end(), p.outcome.begin(), p.outcome.end());
    m.counts += p.counts;
    m.end = p.end;
  }
  return m;
}

}  // namespace roasweep
