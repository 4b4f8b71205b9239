// Model name → ModelSpec. Adding a model: one file in models/ and one line in registry.cpp.
#pragma once
#include <string>
#include <vector>

#include "models/model.h"

namespace roasweep {

// Every model, the default one (the primary system: seed 000's rig) first.
const std::vector<const ModelSpec*>& models();
// The model used when none is named (a config without [model] name, a command without --model).
const ModelSpec& default_model();
// Throws InputError listing the known names if `name` is unknown.
const ModelSpec& find_model(const std::string& name);
// A ParamValues holding every parameter's default (in SI), none marked explicit.
ParamValues default_params(const ModelSpec& spec);

}  // namespace roasweep
