// The views of `roasweep slice`'s result: the text report and the JSON details of each
// analysis (the point's own columns come from the result schema, sweeps/schema/results_schema.h;
// the analysis's JSON from the region schema's views, sweeps/schema/region_schema.h).
// Quantities in thousandths of each component's SI unit (mm, mm/s, mA, mm*s); radii in
// reference magnitudes; every reported boundary point with the `simulate --state` that
// replays it.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

#include "engine/closed_loop.h"
#include "models/model.h"
#include "sweeps/run/analysis.h"
#include "sweeps/run/analysis_run.h"
#include "sweeps/run/point.h"
#include "sweeps/schema/region_schema.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

// Everything the views need.
struct SliceOutput {
  const ModelSpec& spec;
  const Configured& conf;
  const PointResult& point;
  const ResultSchema& schema;
  const AnalysisRun& run;
  const StateLayout& layout;
  const ClosedLoop& loop;
  std::optional<CertifiedInterval> certified;  // along the plane's first component (the line's)
  bool on_line = false;                        // the plane's first component is the ROA' line's
  int threads = 1;
};


// The region results of the output, as the region file and the JSON view take them.
RegionResults region_results(const SliceOutput& o);
// The analysis's details as JSON: one object per analysis run ("slice", "grid",
// "min_displacement", "basin"), the JSON views of the region schema (region_schema.h) of
// the region file's groups, keys in their order.
nlohmann::ordered_json analysis_json(const SliceOutput& o);
// The analysis's text report, one block per analysis run.
void print_analysis_text(const SliceOutput& o, std::ostream& os);
// One "  label  value" line of the text report.
void print_slice_line(std::ostream& os, const std::string& label, const std::string& value);

}  // namespace roasweep
