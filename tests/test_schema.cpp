// The settings schema (docs/architecture.md "One schema, many views"): the config reader and
// the CLI enforce exactly each row's range, its keys and defaults, the model parameters' rows,
// and docs/schema.md as `roasweep schema` prints it. Sources of the expected values: the schema
// tables themselves, the shipped docs/schema.md, and constructed cases.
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
    // max_simulations; [roa] 12 (tol, scan_step, scan_max, check_interval, certify, certify_extend,
    // certify_cells, certify_saturated, certify_corner, certify_cover, extend_undecided, sensitivity);
    // [controller] settling_max, settling_norm, settling_x0, design_max_evaluations,
    // design_global_points, and with a tuning its _min, _max, _grid_per_decade, _search.
    EXPECT_EQ(solver_rows, 7 + 1 + 12 + 5 + (m->tuning ? 4 : 0)) << m->name;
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

TEST(SchemaDocs, DocsSchemaMdIsTheOutputOfRoasweepSchema) {
  const auto r = run_command(roasweep_cmd("schema"));
  ASSERT_EQ(r.status, 0);
  std::ifstream in(std::string(ROASWEEP_SOURCE_DIR) + "/docs/schema.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(doc, r.out) << "regenerate: build/release/sweeps/roasweep schema > docs/schema.md";
}

}  // namespace
}  // namespace roasweep
