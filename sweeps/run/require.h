// What a rig needs (docs/design.md, "Requirements"): the smallest (or largest) value of one
// model parameter for which a required interval [−a, b] lies inside ROA', with the tuning
// optimised at every trial value (the model's tuning search, or a full design).
//
// Method: a scan of `scan_points` values across the bracket [from, to] (logarithmic when
// to/from ≥ 10 and from > 0, else even), which finds the switch from not met to met and
// checks the margin m(v) = min(x_L − a, x_H − b) for monotonicity along the bracket; then
// bisection of the switch's scan cell to `tol`. Every pair of neighbouring trials (scan and
// bisection, in parameter order) whose margins run against the assumed direction by more
// than the ROA' tolerance is listed and flags the answer `not_monotone`.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "engine/design.h"
#include "sweeps/run/point.h"

namespace roasweep {

struct RequireSpec {
  std::string param;         // a numeric model parameter's name
  double need_low = 0.0;     // a (SI, ≥ 0): x_L ≥ a
  double need_high = 0.0;    // b (SI, ≥ 0): x_H ≥ b
  double from = 0.0, to = 0.0;  // the bracket (SI), from < to
  bool smallest = true;      // the smallest value that meets it (else the largest)
  double tol = 0.0;          // bisection tolerance on the parameter (SI, > 0)
  int scan_points = 5;       // ≥ 2
  bool design = false;       // design the controller at each trial (else the model's tuning)
  DesignOptions design_options;
  int threads = 0;           // scan trials in parallel (tuning only; a design uses the threads itself)
};

struct RequireTrial {
  double value = 0.0;        // SI
  bool scan = true;          // a scan point (else a bisection step)
  bool met = false;
  double x_L = 0.0, x_H = 0.0, margin = 0.0;  // SI
  double tuning = 0.0;       // the optimised tuning (NaN: a designed controller)
  std::vector<double> gains;
  int status = 0;            // the point's status bits
  long simulations = 0;
  std::string error;         // the model rejected the value (counted not met)
};

struct RequireResult {
  bool found = false;        // some trial value meets the requirement
  double value = 0.0;        // the answer: the met trial nearest the switch (SI)
  double other = 0.0;        // the not-met end of the final bracket (NaN when at a bracket end)
  bool at_bracket_end = false;  // met already at the end of [from, to] beyond which it may
                                // hold too: the answer is only a bound (from, or to)
  // The answer's resolution from the ROA' tolerance: tol / |dm/dv|, the margin's slope over
  // the scan cell that held the switch (NaN when unknown). x_L and x_H move in steps of the
  // bisection tolerance, so values of the parameter closer than this cannot be told apart.
  double resolution = std::nan("");
  bool monotone = true;
  std::vector<std::string> monotonicity_notes;
  std::vector<RequireTrial> trials;  // in evaluation order
  int status = 0;            // status bits of the answer's point
  long simulations = 0;
  double wall_s = 0.0;
};

// Throws InputError for a bad specification (unknown parameter, bracket outside its range).
RequireResult require_parameter(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                                const SolveSettings& settings, const RequireSpec& req);

}  // namespace roasweep
