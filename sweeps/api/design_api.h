// `design --json` and `require --json` for callers that are not the CLI (Python's
// roasweep.design / roasweep.require): settings as name -> text (sweeps/api/api.h's roa_json),
// the commands' options under their names; InputError as the CLI's.
#pragma once
#include <map>
#include <string>

namespace roasweep {

std::string design_json(const std::map<std::string, std::string>& settings);
std::string require_json(const std::map<std::string, std::string>& settings);

}  // namespace roasweep
