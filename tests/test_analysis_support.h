// Helpers of the analysis tests (tests/test_analysis*.cpp).
#pragma once
#include "engine/error.h"
#include "outputs/h5.h"
#include "outputs/results_file.h"
#include "sweeps/api/api.h"
#include "sweeps/schema/settings.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "results_diff.h"
#include "test_support.h"

namespace roasweep {
namespace {

inline nlohmann::json json_of(const std::string& args) {
  const auto r = testing::run_command(testing::roasweep_cmd(args + " --json"));
  EXPECT_LE(r.status, 1) << args << "\n" << r.err;  // 1: a result that carries a status flag
  return nlohmann::json::parse(r.out);
}

}  // namespace
}  // namespace roasweep
