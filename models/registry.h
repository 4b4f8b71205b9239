// Model name → ModelSpec. Adding a model: one file in models/ and one line in registry.cpp.
#pragma once
#include <string>
#include <vector>

#include "models/model.h"

namespace roasweep {

const std::vector<const ModelSpec*>& models();
// Throws InputError listing the known names if `name` is unknown.
const ModelSpec& find_model(const std::string& name);
// A ParamValues holding every parameter's default (in SI), none marked explicit.
ParamValues default_params(const ModelSpec& spec);

}  // namespace roasweep
