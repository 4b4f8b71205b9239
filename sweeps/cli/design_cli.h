// Shared by `roasweep design` and `roasweep require --design`.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <cmath>

#include "sweeps/cli/cli.h"
#include "sweeps/run/design_point.h"
#include "sweeps/run/require.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

// "k1,k2,..." with 17 significant digits: read back by --gains exactly.
std::string gains_text(const std::vector<double>& gains);
// --global-points, --step, --min-step, --max-evaluations, --threads in `group`.
void add_design_options(cli::App& sub, DesignOptions& options, const std::string& group);

// The command line that replays a design: `roasweep roa GIVEN --gains ...`.
std::string design_replay(const ModelSpec& spec, const std::string& given, const std::vector<double>& gains);
// `design --json`: the tuned and designed points as `roa --json`, the space, the history.
nlohmann::ordered_json design_report_json(const ModelSpec& spec, const Configured& conf, const DesignReport& r,
                                          const std::string& given);

// `require`'s inputs as typed (CLI flags, Python keywords), in user units.
struct RequireRequest {
  std::string param;   // a numeric model parameter (name or unit-qualified key)
  std::string need;    // "a,b" or "a", the line's unit
  double from = NAN, to = NAN;  // the bracket, the parameter's unit
  double tol = NAN;    // NaN: (to - from)/1000
  bool largest = false;
  int scan_points = 5;
  bool design = false;
  DesignOptions design_options;
};
RequireSpec require_spec(const ModelSpec& spec, const RequireRequest& request);  // throws InputError
std::string require_answer(const ModelSpec& spec, const RequireSpec& r, const RequireResult& res);
nlohmann::ordered_json require_report_json(const ModelSpec& spec, const RequireSpec& r, const RequireResult& res);

}  // namespace roasweep
