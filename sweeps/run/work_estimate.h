// The number of simulations a computation will take, estimated from its settings before it
// starts, so that `--dry-run` can print it and a mistyped size (basin_samples = 1e9, 10^6
// directions at 10^5 points) is refused with its cost instead of running for days
// ([simulation] max_simulations raises the limit; docs/failures.md). An estimate, not a
// bound: the ROA' scans and bisections are counted with the boundary at a tenth of scan_max,
// the tuning as its search typically costs, the analysis by its size (rays or directions ×
// one ray's scan, the grid's coarse vertices and its refinement along one boundary, the
// basin samples). It is meant to be right within a small factor, so that a limit of
// max_simulations refuses only what is really far too large.
#pragma once
#include <string>

#include "sweeps/run/point.h"

namespace roasweep {

struct WorkEstimate {
  double per_point = 0;   // simulations of one point (ROA', tuning, [analysis])
  double analysis = 0;    // of which [analysis]
  std::string setting;    // the setting that sizes [analysis] ("basin_samples"), "" for roa
  double value = 0;       // its value
};

WorkEstimate estimate_work(const SolveSettings& st, bool tunable);

// "about 1.2e+06 simulations" / "about 3400 simulations"
std::string simulations_text(double n);

}  // namespace roasweep
