// The result-column schema (sweeps/schema/results_schema.h): derived columns, a column added
// through the schema alone reaching JSON, HDF5, info and regress, and the JSON keys. Sources of
// the expected values: the schema tables themselves and constructed cases.
#include "engine/error.h"
#include "engine/region.h"
#include "engine/text.h"
#include "models/pm_levitation.h"
#include "models/registry.h"
#include "outputs/regress.h"
#include "outputs/results_file.h"
#include "outputs/results_report.h"
#include "sweeps/cli/cli_common.h"
#include "sweeps/run/analysis.h"
#include "sweeps/schema/config.h"
#include "sweeps/run/data_files.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/run/run_files.h"
#include "sweeps/schema/settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.h"

namespace roasweep {

namespace {

namespace fs = std::filesystem;

// ---- result columns ---------------------------------------------------------------------
PointResult solve_vacuum(const ModelSpec& spec, const ParamValues& params, const SolveSettings& st) {
  FileDataSource data;
  Integrator integ;
  return solve_point(spec, params, data, st, integ);
}

// The /derived columns come from ModelSpec::derived without building a model; every model's
// System::derived() gives one finite value per declared quantity (source: the spec itself;
// the values at the defaults are the models' own tests').
TEST(ResultSchema, DerivedColumnsAreTheSpecsAndEverySystemFillsThem) {
  FileDataSource data;
  for (const ModelSpec* spec : models()) {
    ASSERT_FALSE(spec->derived.empty()) << spec->name;
    const std::vector<double> values = spec->build(default_params(*spec), data)->derived();
    ASSERT_EQ(values.size(), spec->derived.size()) << spec->name;
    std::set<std::string> names;
    std::vector<const ResultColumn*> cols;
    const ResultSchema schema = result_schema(*spec, default_settings(*spec));
    for (const ResultColumn& c : schema.columns)
      if (c.group == "derived") cols.push_back(&c);
    ASSERT_EQ(cols.size(), values.size()) << spec->name;
    for (std::size_t k = 0; k < values.size(); ++k) {
      EXPECT_TRUE(std::isfinite(values[k])) << spec->name << " " << spec->derived[k].name;
      EXPECT_TRUE(names.insert(spec->derived[k].name).second) << spec->name << " " << spec->derived[k].name;
      EXPECT_EQ(cols[k]->name, spec->derived[k].name);
      EXPECT_EQ(cols[k]->description, spec->derived[k].help);
    }
  }
}

TEST(ResultSchema, AColumnAddedThroughTheSchemaAloneReachesJsonHdf5InfoAndRegress) {
  const ModelSpec& spec = find_model("pm_levitation");
  Configured c = configure_from_text(spec, {{"beta", "1e-6"}, {"tol", "0.05"}});
  const PointResult r = solve_vacuum(spec, c.params, c.solve);
  ResultSchema schema = result_schema(spec, c.solve);
  // A quantity the schema does not have: the width of ROA', x_L + x_H, shown in mm, compared to 1e-6 m.
  ResultColumn w;
  w.name = "roa_width";
  w.unit = "m";
  w.display_unit = "mm";
  w.display_per_si = 1e3;
  w.description = "x_L + x_H (test column)";
  w.number = [](const PointView& v) { return v.result.roa.low.boundary + v.result.roa.high.boundary; };
  w.regress_abs = 1e-6;
  schema.columns.push_back(w);
  const PointView view{spec, c.params, c.solve, r};
  const double width = r.roa.low.boundary + r.roa.high.boundary;

  const auto json = point_json(schema, view);
  ASSERT_TRUE(json.contains("roa_width_mm"));
  EXPECT_NEAR(json["roa_width_mm"].get<double>(), width * 1e3, 1e-12);

  // Journal record -> HDF5 datasets -> file: the column with its attributes.
  const JournalRecord rec = record_of(schema, view);
  EXPECT_EQ(rec.number("roa_width", NAN), width);
  ResultsFile f;
  f.shape = {1};
  f.root = {ResultAttr::txt("format", kResultsFormat), ResultAttr::integer("format_version", kResultsFormatVersion),
            ResultAttr::txt("model", spec.name), ResultAttr::txt("mode", "zip"), ResultAttr::txt("axes", "radius"),
            ResultAttr::real("roa_tol_m", c.solve.roa.tol)};
  ResultDataset axis;
  axis.name = "radius";
  axis.units = "m";
  axis.values = {5e-4};
  f.axes.push_back(axis);
  add_result_datasets(schema, {rec}, f);
  const fs::path dir = fs::path(::testing::TempDir()) / ("schema_col_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_results_atomically((dir / "a.h5").string(), f);
  std::ostringstream info;
  print_results_summary((dir / "a.h5").string(), info);
  EXPECT_NE(info.str().find("roa_width"), std::string::npos) << info.str();

  // regress: the column's own tolerance (1e-6 m) decides; a 2e-6 m change is drift.
  const ResultsFile base = read_results((dir / "a.h5").string());
  ResultsFile cand = base;
  for (ResultDataset& d : cand.results)
    if (d.name == "roa_width") d.values[0] += 2e-6;
  const RegressReport rep = regress(base, cand, {});
  ASSERT_EQ(rep.deviations.size(), 1u);
  EXPECT_EQ(rep.deviations[0].quantity, "results/roa_width");
  EXPECT_DOUBLE_EQ(rep.deviations[0].allowed, 1e-6);
  fs::remove_all(dir);
}

TEST(ResultSchema, EveryJsonKeyIsTheNameQualifiedByItsDisplayUnit) {
  const ModelSpec& spec = find_model("pm_levitation");
  const Configured c = configure_from_text(spec, {{"beta", "1e-6"}, {"tol", "0.05"}});
  const PointResult r = solve_vacuum(spec, c.params, c.solve);
  const ResultSchema schema = result_schema(spec, c.solve);
  const auto j = point_json(schema, PointView{spec, c.params, c.solve, r});
  for (const char* k : {"x_L_mm", "x_H_mm", "P_mm", "d_mm", "a1_per_s2", "settling_time_s", "wall_time_s", "beta"})
    EXPECT_TRUE(j.contains(k)) << k << " in " << j.dump();
  EXPECT_DOUBLE_EQ(j["x_L_mm"].get<double>(), r.roa.low.boundary * 1e3);
}

}  // namespace
}  // namespace roasweep
