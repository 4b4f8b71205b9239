// The result columns of a point's tuning and ROA' line search (sweeps/schema/results_schema.h,
// which assembles them with the others in a fixed order): the tuning parameter, x_L, x_H,
// P and the interval checks, what decided each side, the certified inner interval, the
// sensitivity spread, the source paper's values and the simulation counts.
#pragma once
#include <vector>

#include "models/model.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

void tuning_columns(const TuningSpec& t, std::vector<ResultColumn>& cols);
void roa_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols);
void decided_columns(const ModelSpec& spec, std::vector<ResultColumn>& cols);
void certified_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols);
void sensitivity_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols);
void paper_columns(const ModelSpec& spec, std::vector<ResultColumn>& cols);
void count_columns(std::vector<ResultColumn>& cols);

}  // namespace roasweep
