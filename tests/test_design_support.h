// Helpers of the design tests (tests/test_design_*.cpp, tests/test_require.cpp).
#pragma once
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
#include "test_support.h"

namespace roasweep {
namespace {

// ---------------------------------------------------------------- pm_levitation ----
inline const ModelSpec& pm() { return find_model("pm_levitation"); }

inline Configured pm_config(const std::map<std::string, std::string>& kv) { return configure_from_text(pm(), kv); }

}  // namespace
}  // namespace roasweep
