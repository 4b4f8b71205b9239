// The settings and result-column schemas (docs/architecture.md "One schema, many
// views"). Sources of the expected values: the schema tables themselves (a range is what
// the row says: the test checks that the config reader and the CLI both enforce exactly
// it), the shipped docs/schema.md (must equal `roasweep schema`), and constructed cases.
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
using testing::roasweep_cmd;
using testing::run_command;

// Parses `flags` through the real CLI code path (CLI11 behind sweeps/cli/cli.h +
// add_settings_options + resolve_settings). Throws InputError like the program.
Configured cli_configure(const ModelSpec& spec, const std::vector<std::string>& flags) {
  cli::Program program("");
  cli::App* sub = program.app().add_subcommand("roa", "");
  sub->allow_extras();
  SettingsArgs args;
  add_settings_options(*sub, args, spec);
  std::vector<std::string> argv = {"roasweep", "roa"};
  argv.insert(argv.end(), flags.begin(), flags.end());
  std::vector<char*> cargv;
  for (std::string& a : argv) cargv.push_back(a.data());
  program.parse(static_cast<int>(cargv.size()), cargv.data());
  return resolve_settings(args, *sub);
}

// A config of `spec` that sets `section.key = value`.
std::string config_with(const ModelSpec& spec, const Setting& s, const std::string& value) {
  std::string axis_key;
  for (const Setting& p : spec.params)
    if (p.sweepable && p.kind != SettingKind::text && p.default_value && p.name != s.name) {
      axis_key = p.name + "\"\nvalues = [" + fmt_num(p.default_value->si / p.si_per_unit, "%.17g") + "]\n";
      break;
    }
  std::string text = "[model]\nname = \"" + spec.name + "\"\n";
  if (s.section == "model") text += s.name + " = " + value + "\n";
  else text += "[" + s.section + "]\n" + s.name + " = " + value + "\n";
  // A setting of some analyses only is given with the first of them (else it does not apply).
  if (!s.analyses.empty()) text += "analysis = \"" + s.analyses.front() + "\"\n";
  // The design's settings apply only to a designed point (docs/design.md).
  if (s.name.rfind("design_", 0) == 0) text += "tuning = \"design\"\n";
  return text + "[sweep]\n[[sweep.axis]]\nkey = \"" + axis_key;
}

using testing::error_of;

// Values just outside each finite bound of a range.
std::vector<double> outside_bounds(const Range& r) {
  std::vector<double> v;
  if (std::isfinite(r.min)) v.push_back(r.min_open ? r.min : r.min - std::max(1.0, std::abs(r.min)));
  if (std::isfinite(r.max)) v.push_back(r.max_open ? r.max : r.max + std::max(1.0, std::abs(r.max)));
  return v;
}

TEST(SettingsSchema, ConfigAndCliAcceptExactlyTheSameRangesForEverySettingOfEveryModel) {
  long checked = 0;
  for (const ModelSpec* m : models()) {
    for (const Setting& s : settings_for(*m)) {
      if (s.kind != SettingKind::real && s.kind != SettingKind::integer && s.kind != SettingKind::tuning) continue;
      // Every bound: the config refuses it and the CLI refuses it, with the same "allowed".
      for (double bad : outside_bounds(s.range)) {
        const std::string v = fmt_num(bad, "%.17g");
        const std::string cfg_err = error_of([&] { parse_config(config_with(*m, s, v), "t.toml"); });
        const std::string cli_err = error_of([&] { cli_configure(*m, {s.cli_flag(), v}); });
        const std::string allowed = "allowed " + s.range.text(s.unit);
        EXPECT_NE(cfg_err.find(allowed), std::string::npos) << m->name << " " << s.name << " = " << v << ": " << cfg_err;
        EXPECT_NE(cli_err.find(allowed), std::string::npos) << m->name << " " << s.name << " = " << v << ": " << cli_err;
        EXPECT_NE(cli_err.find(s.cli_flag()), std::string::npos) << cli_err;
        ++checked;
      }
      // The default (a value inside) is accepted by both and means the same SI value.
      if (s.default_value && s.kind != SettingKind::tuning) {
        const std::string v = s.default_text;
        Configured from_cli, from_cfg;
        std::vector<std::string> flags = {s.cli_flag(), v};
        if (!s.analyses.empty()) flags.insert(flags.end(), {"--analysis", s.analyses.front()});
        if (s.name.rfind("design_", 0) == 0) flags.insert(flags.end(), {"--tuning", "design"});
        EXPECT_EQ(error_of([&] { from_cli = cli_configure(*m, flags); }), "") << m->name << " " << s.name;
        SweepConfig cfg;
        EXPECT_EQ(error_of([&] { cfg = parse_config(config_with(*m, s, v), "t.toml"); }), "") << m->name << " " << s.name;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(SettingsSchema, UnitQualifiedAndLegacyKeysMeanTheSameSetting) {
  const ModelSpec& pm = find_model("pm_levitation");
  const Configured a = configure_from_text(pm, {{"slew_rate", "120"}, {"tol", "0.02"}, {"horizon", "5"}});
  const Configured b = configure_from_text(pm, {{"slew_rate_mm_per_s", "120"}, {"tol_mm", "0.02"}, {"horizon_s", "5"}});
  EXPECT_EQ(a.params.number("slew_rate"), 0.12);
  EXPECT_EQ(b.params.number("slew_rate"), 0.12);
  EXPECT_EQ(a.solve.roa.tol, b.solve.roa.tol);
  EXPECT_DOUBLE_EQ(a.solve.roa.tol, 2e-5);
  EXPECT_EQ(a.solve.integ.horizon_s, 5.0);
  EXPECT_EQ(b.solve.integ.horizon_s, 5.0);
  // ce152's tuning is rho; "beta" (what files before the schema called it) is accepted.
  const ModelSpec& ce = find_model("ce152");
  EXPECT_EQ(configure_from_text(ce, {{"rho", "1e-5"}}).solve.fixed_tuning, 1e-5);
  EXPECT_EQ(configure_from_text(ce, {{"beta", "1e-5"}}).solve.fixed_tuning, 1e-5);
  // em1d has no tuning: no such setting.
  EXPECT_NE(error_of([&] { configure_from_text(find_model("em1d"), {{"beta", "1e-6"}}); }).find("not a setting"),
            std::string::npos);
}

TEST(SettingsSchema, EveryDefaultIsTheDefaultConstructedStructs) {
  // Every row of a solver option: its default is the member of a default-constructed
  // SolveSettings (the engine structs' in-class defaults), except the members a model states
  // its own scale for (ModelSpec::default_*, TuningSpec::default_lo/hi), which are the
  // model's; the default as --help shows it parses to the same value, and applying no
  // setting configures exactly these values.
  const SolveSettings plain;
  long rows = 0;
  for (const ModelSpec* m : models()) {
    std::map<std::string, double> model_scale = {
        {"roa.tol", m->default_tol}, {"roa.scan_step", m->default_scan_step}, {"roa.scan_max", m->default_scan_max}};
    if (m->tuning) {
      model_scale["tuning.lo"] = m->tuning->default_lo;
      model_scale["tuning.hi"] = m->tuning->default_hi;
    }
    const Configured none = configure_from_text(*m, {});
    long solver_rows = 0;
    for (const Setting& s : settings_for(*m)) {
      const SettingHooks& hooks = setting_hooks(s);
      if (!hooks.read) continue;
      ++solver_rows;
      ASSERT_TRUE(s.default_value) << m->name << " " << s.name;
      const SettingValue expect = hooks.read(plain);
      const SettingValue& def = *s.default_value;
      const auto scaled = model_scale.find(s.option);
      EXPECT_EQ(def.si, scaled != model_scale.end() ? scaled->second : expect.si) << m->name << " " << s.name;
      EXPECT_EQ(def.boolean, expect.boolean) << m->name << " " << s.name;
      EXPECT_EQ(def.text, expect.text) << m->name << " " << s.name;
      const SettingValue configured = hooks.read(none.solve);
      EXPECT_EQ(configured.si, def.si) << m->name << " " << s.name;
      EXPECT_EQ(configured.boolean, def.boolean) << m->name << " " << s.name;
      EXPECT_EQ(configured.text, def.text) << m->name << " " << s.name;
      const SettingValue shown = parse_setting_text(s, s.default_text, s.name);
      EXPECT_EQ(shown.si, def.si) << m->name << " " << s.name << " = " << s.default_text;
      EXPECT_EQ(shown.boolean, def.boolean) << m->name << " " << s.name;
    }
    // [simulation] 7 (rtol, atol, horizon, method, nonstiff_method, max_steps, early_stop) and
    // max_simulations; [roa] 11 (tol, scan_step, scan_max, check_interval, certify, certify_extend,
    // certify_cells, certify_saturated, certify_cover, extend_undecided, sensitivity);
    // [controller] settling_max, settling_norm, settling_x0, design_max_evaluations,
    // design_global_points, and with a tuning its _min, _max, _grid_per_decade, _search.
    EXPECT_EQ(solver_rows, 7 + 1 + 11 + 5 + (m->tuning ? 4 : 0)) << m->name;
    rows += solver_rows;
    // The project's defaults are the structs': the certified start and the extended horizon.
    EXPECT_TRUE(none.solve.roa.certify) << m->name;
    EXPECT_FALSE(none.solve.roa.certify_saturated) << m->name;
    EXPECT_TRUE(none.solve.roa.extend_undecided) << m->name;
    // And the model parameters' defaults are default_params().
    const ParamValues p = default_params(*m);
    for (const auto& [k, v] : p.numbers()) EXPECT_EQ(none.params.number(k), v) << m->name << " " << k;
  }
  EXPECT_GT(rows, 90);
}

TEST(SettingsSchema, AnalysisRowsAreTheEngineRegionOptions) {
  // Every numeric [analysis] row that sets a member of an engine region options struct
  // (engine/region.h; Setting::option "Struct::member") has that member's range from the
  // struct's own table and the default-constructed struct's value as its default, for every
  // model; configuring nothing gives the analysis exactly those values.
  std::map<std::string, std::pair<Range, double>> engine;
  const auto add = [&]<class S>(const std::string& owner, const S& defaults) {
    for (const OptionField<S>& f : S::fields()) engine[owner + "::" + f.name] = {f.range, f.get(defaults)};
  };
  add("SliceOptions", SliceOptions{});
  add("RaySearchOptions", RaySearchOptions{});
  add("GridOptions", GridOptions{});
  add("MinDisplacementOptions", MinDisplacementOptions{});
  add("BasinOptions", BasinOptions{});
  for (const ModelSpec* m : models()) {
    std::set<std::string> rows;
    for (const Setting& s : settings_for(*m)) {
      if (s.section != "analysis" || s.option.empty()) continue;
      const auto it = engine.find(s.option);
      ASSERT_NE(it, engine.end()) << m->name << " " << s.name << ": " << s.option;
      const auto& [range, def] = it->second;
      EXPECT_EQ(s.si_per_unit, 1.0) << s.name;
      EXPECT_EQ(s.range.min, range.min) << s.name;
      EXPECT_EQ(s.range.max, range.max) << s.name;
      EXPECT_EQ(s.range.min_open, range.min_open) << s.name;
      EXPECT_EQ(s.range.max_open, range.max_open) << s.name;
      ASSERT_TRUE(s.default_value) << s.name;
      EXPECT_EQ(s.default_value->si, def) << s.name;
      rows.insert(s.name);
    }
    EXPECT_EQ(rows, (std::set<std::string>{"rays", "ray_scan_step", "ray_scan_growth", "ray_scan_max", "ray_tol",
                                            "ray_beyond_factor", "grid_coarse", "grid_levels",
                                            "min_displacement_directions", "min_displacement_refine",
                                            "basin_samples"}))
        << m->name;
    const AnalysisSettings a = configure_from_text(*m, {}).solve.analysis;
    EXPECT_EQ(a.rays, SliceOptions{}.rays);
    for (const OptionField<RaySearchOptions>& f : RaySearchOptions::fields())
      EXPECT_EQ(f.get(a.search), f.get(RaySearchOptions{})) << f.name;
    EXPECT_EQ(a.grid_coarse, GridOptions{}.coarse);
    EXPECT_EQ(a.grid_levels, GridOptions{}.levels);
    EXPECT_EQ(a.directions, MinDisplacementOptions{}.directions);
    EXPECT_EQ(a.refine_starts, MinDisplacementOptions{}.refine_starts);
    EXPECT_EQ(a.basin_samples, BasinOptions{}.samples);
  }
}

TEST(ModelParameters, EveryDefaultIsWhatAUserTypingItGets) {
  // A parameter row's default is its struct member's in-class default; the default as
  // --help shows it parses to the same double, bit for bit, so a config that spells the
  // default out computes exactly what the default computes.
  long rows = 0;
  for (const ModelSpec* m : models())
    for (const Setting& r : m->params) {
      EXPECT_EQ(r.section, "model") << m->name << " " << r.name;
      if (r.kind == SettingKind::text || !r.default_value) continue;
      ++rows;
      EXPECT_EQ(parse_setting_text(r, r.default_text, r.name).si, r.default_value->si) << m->name << " " << r.name;
    }
  EXPECT_GT(rows, 60);
  // Seed 000 section IV: S = 81.62 mm/s, r = 0.5 mm, k = 1.
  const Setting& slew = *pm::spec().find("slew_rate");
  EXPECT_EQ(slew.default_value->si, pm::Params{}.slew_rate_m_per_s);
  EXPECT_EQ(slew.default_value->si, 81.62 * 1e-3);
  EXPECT_EQ(slew.default_text, "81.62");
  EXPECT_EQ(pm::spec().find("radius")->default_value->si, 0.5e-3);
  EXPECT_EQ(pm::spec().find("fit_order")->kind, SettingKind::integer);
  EXPECT_FALSE(pm::spec().find("viscosity")->default_value);  // unset: the medium's
}

TEST(ModelParameters, BuildReadsEachParameterThroughItsRow) {
  // params_from sets each row's member from the values and keeps the in-class default of
  // members no row names (mu0) or the values lack (viscosity, unset by default).
  ParamValues v = default_params(pm::spec());
  v.set_number("slew_rate", 0.1);
  v.set_number("radius", 1e-3);
  v.set_number("fit_order", 3);
  v.set_number("travel_limit", 2.5);
  const pm::Params p = params_from<pm::Params>(pm::spec().params, v);
  EXPECT_EQ(p.slew_rate_m_per_s, 0.1);
  EXPECT_EQ(p.radius_m, 1e-3);
  EXPECT_EQ(p.fit_order, 3);
  EXPECT_EQ(p.servo_travel_m, 2.5);
  EXPECT_EQ(p.zeta, 0.7);                               // the row's default, seed 000 section II-B
  EXPECT_EQ(p.viscosity_pa_s, pm::Params{}.viscosity_pa_s);
  EXPECT_EQ(p.mu0, pm::Params{}.mu0);
  // The built system reads them: Stokes drag sigma = 9 eta / (2 rho r^2), eq. (4), with
  // corn syrup's eta = 1.3806 Pa*s (data/media.csv), rho = 7800 kg/m^3, r = 1 mm.
  v.set_text("medium", "corn_syrup");
  FileDataSource data;
  double sigma = std::nan("");
  const std::vector<double> derived = pm::spec().build(v, data)->derived();
  for (std::size_t k = 0; k < pm::spec().derived.size(); ++k)
    if (pm::spec().derived[k].name == "sigma") sigma = derived.at(k);
  EXPECT_NEAR(sigma, 9 * 1.3806 / (2 * 7800 * 1e-6), 1e-12 * sigma);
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

TEST(SettingsSchema, CrossSettingChecksNameBothSettings) {
  const ModelSpec& pm = find_model("pm_levitation");
  // Refused before any work (it would run for more than 60 s).
  const std::string e = error_of([&] { cli_configure(pm, {"--scan-step", "1e-9", "--scan-max", "10000"}); });
  EXPECT_NE(e.find("--scan-max / --scan-step"), std::string::npos) << e;
  EXPECT_NE(e.find("at most 1000000"), std::string::npos) << e;
  const std::string c = error_of([&] {
    parse_config("[roa]\nscan_step = 1e-9\nscan_max = 10000\n[sweep]\n[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n", "t.toml");
  });
  EXPECT_NE(c.find("[roa] scan_max / t.toml"), std::string::npos) << c;
  EXPECT_NE(error_of([&] { cli_configure(pm, {"--beta-min", "1", "--beta-max", "0.1"}); }).find("--beta-min = 1 must be below --beta-max"),
            std::string::npos);
  EXPECT_NE(error_of([&] { cli_configure(pm, {"--beta", "1e-6", "--optimize-beta"}); }).find("not both"), std::string::npos);
}

// ---- result columns ---------------------------------------------------------------------

PointResult solve_vacuum(const ModelSpec& spec, const ParamValues& params, const SolveSettings& st) {
  FileDataSource data;
  Integrator integ;
  return solve_point(spec, params, data, st, integ);
}

TEST(ResultSchema, AColumnAddedThroughTheSchemaAloneReachesJsonHdf5InfoAndRegress) {
  const ModelSpec& spec = find_model("pm_levitation");
  Configured c = configure_from_text(spec, {{"beta", "1e-6"}, {"tol", "0.05"}});
  const PointResult r = solve_vacuum(spec, c.params, c.solve);
  ResultSchema schema = result_schema(spec, c.solve);
  // The new quantity: the width of ROA', x_L + x_H, shown in mm, compared to 1e-6 m.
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

// ---- the CLI: bad input and what a new user meets ---------------------------------------

void expect_exit2(const std::string& args, const std::string& mention) {
  const auto r = run_command(roasweep_cmd(args));
  EXPECT_EQ(r.status, 2) << args << "\n" << r.out << r.err;
  EXPECT_NE(r.err.find(mention), std::string::npos) << args << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
}

TEST(CliSchema, BadValuesAreExitTwoNamingTheValue) {
  expect_exit2("roa --beta 1e300", "--beta = 1e+300 is out of range; allowed (0, 1e+08]");
  expect_exit2("simulate --x0 nan", "--x0 = 'nan' is not a finite number");
  expect_exit2("roa --scan-step 1e-9 --scan-max 10000 --beta 1e-6", "at most 1000000");
  expect_exit2("roa --model em1d --beta 1e-6", "--beta is not a setting of model 'em1d'");
  expect_exit2("roa --model em1d --medium vacuum", "--medium is not a setting of model 'em1d'");
}

TEST(CliSchema, TyposGetDidYouMean) {
  expect_exit2("simualte --x0 1", "did you mean 'simulate'?");
  expect_exit2("roa --slewrate 100", "did you mean '--slew-rate'?");
  expect_exit2("roa --medium soybean --beta 1e-6", "did you mean 'soybean_oil'?");
  expect_exit2("roa --model em1 --help", "did you mean 'em1d'?");
  expect_exit2("roa --method bfd", "did you mean 'bdf'?");
}

TEST(CliSchema, HelpIsPerModelAndInOneFormat) {
  const auto pm = run_command(roasweep_cmd("roa --help"));
  const auto em = run_command(roasweep_cmd("roa --model em1d --help"));
  ASSERT_EQ(pm.status, 0);
  ASSERT_EQ(em.status, 0);
  EXPECT_NE(pm.out.find("--slew-rate mm/s"), std::string::npos) << pm.out;
  EXPECT_NE(pm.out.find("[mm/s; (0, 100000]; default 81.62]"), std::string::npos) << pm.out;
  EXPECT_EQ(em.out.find("--slew-rate"), std::string::npos);  // not em1d's
  EXPECT_EQ(em.out.find("--beta"), std::string::npos);
  EXPECT_NE(em.out.find("--set-point"), std::string::npos);
  // No CLI11-formatted defaults or ranges ("FLOAT:FLOAT in [...]=").
  EXPECT_EQ(pm.out.find(" in ["), std::string::npos) << pm.out;
  // The tuning of ce152 is rho in flags, as in JSON and text.
  const auto ce = run_command(roasweep_cmd("roa --model ce152 --help"));
  EXPECT_NE(ce.out.find("--rho NUMBER|optimize"), std::string::npos) << ce.out;
  EXPECT_NE(ce.out.find("--optimize-rho"), std::string::npos);
}

TEST(CliSchema, InformationFlagsExitZeroFailOnMakesThemExitOne) {
  // Olive oil, r = 0.05 mm: no beta meets T_s = 1 s (README, Fig. 6): flagged, but the ROA'
  // at the best-settling beta is a valid result: exit 0; --fail-on names it: exit 1.
  const auto r = run_command(roasweep_cmd("roa --radius 0.05 --medium olive_oil --json"));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  const std::string status = nlohmann::json::parse(r.out)["status"];
  EXPECT_NE(status.find("settling_infeasible"), std::string::npos) << status;
  EXPECT_EQ(run_command(roasweep_cmd("roa --radius 0.05 --medium olive_oil --fail-on settling_infeasible")).status, 1);
  EXPECT_EQ(run_command(roasweep_cmd("roa --radius 0.05 --medium olive_oil --fail-on extrapolated,any")).status, 1);
  EXPECT_EQ(run_command(roasweep_cmd("roa --radius 0.05 --medium olive_oil --fail-on scan_limit")).status, 0);
  const auto bad = run_command(roasweep_cmd("roa --fail-on extrapolate"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("'extrapolate' is not a status flag (did you mean 'extrapolated'?)"), std::string::npos)
      << bad.err;
}

TEST(CliSchema, HelpOfEveryPointCommandListsEveryFlagAndTheExitRuleOfTheTable) {
  // The one table (status_bits) says which flags fail; every --help shows it.
  for (const char* cmd : {"roa", "slice", "run"}) {
    const auto h = run_command(roasweep_cmd(std::string(cmd) + " --help"));
    ASSERT_EQ(h.status, 0) << cmd;
    EXPECT_NE(h.out.find("--fail-on"), std::string::npos) << cmd;
    for (const StatusBitInfo& b : status_bits()) {
      const std::string entry = "  " + std::string(b.name) + (b.fails ? " (exit 1): " : ": ");
      EXPECT_NE(h.out.find(entry), std::string::npos) << cmd << " --help lacks " << entry << "\n" << h.out;
    }
  }
  EXPECT_EQ(failing_status_bits(), kStatusSolverFailure | kStatusError);
}

class RunPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("roasweep-schema-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(RunPaths, TheConfigIsNeverTheOutput) {
  const fs::path cfg = write("x.toml", "[controller]\nbeta = 1e-6\n[sweep]\n[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n");
  const std::string before = [&] { std::ifstream in(cfg); return std::string(std::istreambuf_iterator<char>(in), {}); }();
  expect_exit2("run " + cfg.string() + " -o " + cfg.string() + " --force --quiet", "is the config file being read");
  std::ifstream in(cfg);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), before);
}

TEST_F(RunPaths, ALiveRunHoldsItsOutputAndASecondRunNamesThePid) {
  const fs::path cfg = write("x.toml", "[controller]\nbeta = 1e-6\n[sweep]\n[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n");
  const fs::path out = dir_ / "out.h5";
  {
    const RunLock held(out.string(), "");  // what a live run holds
    expect_exit2("run " + cfg.string() + " -o " + out.string() + " --quiet",
                 "is being written by pid " + std::to_string(::getpid()));
  }
  // Released: the run goes ahead and leaves no lock file behind.
  const auto r = run_command(roasweep_cmd("run " + cfg.string() + " -o " + out.string() + " --quiet"));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".lock"));
}

TEST_F(RunPaths, RelativeDataPathsAreTheConfigsAndABadOneIsReportedAtItsLine) {
  fs::create_directories(dir_ / "sub");
  fs::copy_file(resolve_data_path("data:magnet_axial_field.csv"), dir_ / "sub" / "field.csv");
  const fs::path cfg = write("sub/x.toml", "[model]\nfield_data = \"field.csv\"\n[controller]\nbeta = 1e-6\n[sweep]\n"
                                           "[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n");
  // Run from another directory: field.csv is found beside the config.
  const auto ok = run_command("cd / && " + roasweep_cmd("run " + cfg.string() + " --dry-run -o " + (dir_ / "o.h5").string()));
  EXPECT_EQ(ok.status, 0) << ok.err;
  write("sub/bad.csv", "distance_mm,field_T\n15,0.1\n16,-1\n");
  const fs::path bad = write("sub/y.toml", "[model]\nfield_data = \"bad.csv\"\n[controller]\nbeta = 1e-6\n[sweep]\n"
                                           "[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.5]\n");
  expect_exit2("run " + bad.string() + " --dry-run -o " + (dir_ / "o.h5").string(), bad.string() + ":2: [model] field_data");
}

TEST_F(RunPaths, RunExitsZeroForInformationFlagsOneWithFailOnAndInfoOnAMissingFileSaysSo) {
  const fs::path cfg = write("f.toml", "[model]\nmedium = \"olive_oil\"\n[sweep]\n[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.05]\n");
  const auto r = run_command(roasweep_cmd("run " + cfg.string() + " -o " + (dir_ / "f.h5").string() + " --quiet"));
  EXPECT_EQ(r.status, 0) << r.err;
  const auto f = run_command(roasweep_cmd("run " + cfg.string() + " -o " + (dir_ / "f.h5").string() +
                                          " --quiet --force --fail-on settling_infeasible"));
  EXPECT_EQ(f.status, 1) << f.err;
  const auto info = run_command(roasweep_cmd("info " + (dir_ / "f.h5").string()));
  EXPECT_NE(info.out.find("settling_infeasible 1"), std::string::npos) << info.out;
  expect_exit2("info " + (dir_ / "missing.h5").string(), "No such file or directory");
}

TEST(SchemaDocs, DocsSchemaMdIsTheOutputOfRoasweepSchema) {
  const auto r = run_command(roasweep_cmd("schema"));
  ASSERT_EQ(r.status, 0);
  std::ifstream in(std::string(ROASWEEP_SOURCE_DIR) + "/docs/schema.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(doc, r.out) << "regenerate: build/release/sweeps/roasweep schema > docs/schema.md";
}

}  // namespace
}  // namespace roasweep
