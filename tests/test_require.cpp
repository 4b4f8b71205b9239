// Parameter requirements (sweeps/run/require.h; docs/design.md) against a brute-force loop of
// β-optimised ROA' evaluations over a grid of the parameter, and bad specifications.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/design.h"
#include "engine/error.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "sweeps/cli/design_cli.h"
#include "sweeps/run/design_point.h"
#include "sweeps/run/require.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/run/analysis_run.h"
#include "sweeps/api/api.h"
#include "sweeps/schema/config.h"
#include "engine/text.h"
#include "sweeps/run/runner.h"
#include "sweeps/schema/settings.h"
#include "test_design_support.h"
#include "test_support.h"

namespace roasweep {
namespace {

// ---------------------------------------------------------------------- require ----
TEST(RequireTest, AgainstBruteForce) {
  // Soybean oil, ROA' ⊇ [−2.5, 2.5] mm: the smallest slew rate in [20, 120] mm/s.
  static const FileDataSource data;
  const Configured c = pm_config({{"medium", "soybean_oil"}});
  RequireSpec req;
  req.param = "slew_rate";
  req.need_low = req.need_high = 2.5e-3;
  req.from = 20e-3;
  req.to = 120e-3;
  req.tol = 0.25e-3;
  req.scan_points = 5;
  const RequireResult r = require_parameter(pm(), c.params, data, c.solve, req);
  ASSERT_TRUE(r.found);
  ASSERT_FALSE(r.at_bracket_end);
  // Brute force: β-optimised ROA' on a 5 mm/s grid, independent of require's trials.
  Integrator integ;
  double prev = NAN, first = NAN;
  for (double s = 20; s <= 120 + 1e-9; s += 5) {
    ParamValues pv = c.params;
    pv.set_number("slew_rate", s * 1e-3);
    const PointResult p = solve_point(pm(), pv, data, c.solve, integ);
    const bool met = p.feasible && p.roa.low.boundary >= 2.5e-3 && p.roa.high.boundary >= 2.5e-3;
    if (met) {
      first = s * 1e-3;
      break;
    }
    prev = s * 1e-3;
  }
  ASSERT_TRUE(std::isfinite(first));
  ASSERT_TRUE(std::isfinite(prev));
  // The threshold lies in (prev, first]; require's answer is met and within its tolerance
  // above the threshold.
  EXPECT_GT(r.value, prev);
  EXPECT_LE(r.value, first + req.tol);
  EXPECT_LE(std::abs(r.value - r.other), req.tol);
  EXPECT_TRUE(r.monotone);
}

TEST(RequireTest, BadSpecificationsAreInputErrors) {
  static const FileDataSource data;
  const Configured c = pm_config({});
  RequireSpec req;
  req.param = "medium";
  req.from = 1;
  req.to = 2;
  req.tol = 0.1;
  EXPECT_THROW(require_parameter(pm(), c.params, data, c.solve, req), InputError);
  req.param = "slew_rate";
  req.from = 0.2;
  req.to = 0.1;
  EXPECT_THROW(require_parameter(pm(), c.params, data, c.solve, req), InputError);
  req.from = -1;
  req.to = 0.1;
  EXPECT_THROW(require_parameter(pm(), c.params, data, c.solve, req), InputError);
}

}  // namespace
}  // namespace roasweep
