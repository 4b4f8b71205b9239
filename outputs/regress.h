// Regression comparison of two results files (`roasweep regress`), point by point, with a
// tolerance per quantity. Pure data: it reads what the runner wrote and never simulates.
//
// Comparable files (otherwise exit status 2, nothing compared) have the same model, sweep
// mode, axis names, axis values (numbers to 1e-12 relative, texts exactly) and per-point
// shape, and neither is a single shard (merge shards first). Results format versions 1 and 2
// are comparable (the same data; 2 adds dimension scales): a different version is a note.
//
// A value is within tolerance when |candidate - baseline| <= max(abs, rel * |baseline|).
// NaN equals NaN, +inf equals +inf; NaN against a number, or a finite value against an
// infinite one, is always out of tolerance. Texts (the per-point message) must be equal.
//
// Default tolerances (regress_default_tolerance; docs/nightly.md):
//   results/x_L, x_H, P            abs = the baseline's bisection tolerance (root attribute
//                                  roa_tol_m), rel 0
//   results/beta                   rel 1e-2 (beta* of the optimiser; a fixed beta is exact)
//   results/settling_time          rel 1e-3
//   results/wall_time              ignored (a measurement)
//   derived/*                      rel 1e-9 (algebraic functions of the parameters)
//   everything else                exact: status bits, flags, simulation counts
//                                  (simulations, count_<outcome>), paper values, message
// Overrides: "QUANTITY=ABS[,REL]" or "QUANTITY=ignore", QUANTITY a dataset name (x_L,
// derived/d) or a prefix ending in '*' (count_*); the last matching override wins.
//
// Reported without failing: a different format version, program version or git commit, a
// changed config text (the changed lines), changed fixed model parameters (/model),
// bisection tolerance or beta mode, a quantity only in the candidate, a changed dataset type. A quantity of the
// baseline missing from the candidate is drift.
#pragma once
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "outputs/results_file.h"

namespace roasweep {

struct Tolerance {
  double abs = 0;       // in the quantity's SI unit
  double rel = 0;       // relative to |baseline|
  bool ignore = false;  // not compared
  // max(abs, rel |baseline|)
  double allowed(double baseline) const;
};

struct ToleranceOverride {
  std::string pattern;  // "x_L", "derived/d", "count_*"
  Tolerance tol;
};

// The default tolerance of "results/NAME" or "derived/NAME" for a baseline.
Tolerance regress_default_tolerance(const std::string& path, const ResultsFile& baseline);

struct QuantityReport {
  std::string path;          // "results/x_L", "derived/d"
  std::string units;
  Tolerance tol;
  bool is_text = false;
  std::size_t out_of_tolerance = 0;
  double max_abs_diff = 0;   // over the points (NaN mismatches excluded)
  double max_ratio = 0;      // max |diff| / allowed (inf when allowed is 0 and diff != 0)
  std::vector<double> diff;  // candidate - baseline per point (NaN: one side NaN / texts differ)
  std::vector<double> allowed;  // per point
};

struct Deviation {
  std::size_t point = 0;    // flat (row-major) index
  std::string quantity;     // "results/x_L"
  std::string baseline, candidate;  // as printed (%.9g or the text)
  bool text = false;                // a text quantity (message)
  double diff = 0;          // candidate - baseline (NaN for texts or NaN mismatches)
  double allowed = 0;
};

struct RegressReport {
  std::vector<std::string> incomparable;  // reasons; non-empty: exit status 2
  std::vector<std::string> notes;         // changes reported, not failing
  std::vector<std::string> missing;       // baseline quantities missing from the candidate
  std::vector<hsize_t> shape;
  std::vector<std::string> point_labels;  // "medium=vacuum, slew_rate_mm_per_s=30" per point
  std::vector<QuantityReport> quantities; // compared or ignored, in file order
  std::vector<Deviation> deviations;      // every point and quantity out of tolerance
  bool comparable() const { return incomparable.empty(); }
  bool drift() const { return !deviations.empty() || !missing.empty(); }
  // 0 within tolerance, 1 drift, 2 not comparable.
  int exit_status() const { return !comparable() ? 2 : drift() ? 1 : 0; }
};

RegressReport regress(const ResultsFile& baseline, const ResultsFile& candidate,
                      const std::vector<ToleranceOverride>& overrides);

// The label of flat point `index` from a file's axes ("key=value, ..." in config units).
std::vector<std::string> point_labels(const ResultsFile& f);

// The root attribute `name` as text ("" if absent; numbers with %.17g).
std::string root_attr_text(const ResultsFile& f, const std::string& name);
const ResultAttr* find_attr(const std::vector<ResultAttr>& attrs, const std::string& name);

}  // namespace roasweep
