#include "sweeps/schema/settings.h"
#include "sweeps/run/work_estimate.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "engine/error.h"
#include "engine/message.h"
#include "engine/options.h"
#include "engine/text.h"
#include "sweeps/run/analysis.h"
#include "sweeps/run/design_point.h"

namespace roasweep {

namespace {

Setting row(std::string section, std::string name, SettingKind kind, std::string help) {
  Setting s;
  s.section = std::move(section);
  s.name = std::move(name);
  s.kind = kind;
  s.help = std::move(help);
  return s;
}

Setting choice(std::string section, std::string name, std::vector<std::string> choices, std::string def,
               std::string help, std::function<void(Configured&, const std::string&)> set) {
  Setting s = row(std::move(section), std::move(name), SettingKind::choice, std::move(help));
  s.choices = std::move(choices);
  s.default_value = SettingValue{.text = def};
  s.default_text = def;
  setting_hooks(s).apply = [set](Configured& c, const SettingValue& v, bool) { set(c, v.text); };
  return s;
}

// The structs that hold the members: each maps SolveSettings (const or not) to one of them.
constexpr auto in_solve = [](auto& st) -> auto& { return st; };
constexpr auto in_integ = [](auto& st) -> auto& { return st.integ; };
constexpr auto in_roa = [](auto& st) -> auto& { return st.roa; };
constexpr auto in_tuning = [](auto& st) -> auto& { return st.tuning; };
constexpr auto in_settling = [](auto& st) -> auto& { return st.tuning.settling; };
constexpr auto in_design = [](auto& st) -> auto& { return st.design_options; };

// A numeric member (OptionField) of the struct `sub` gives, in `unit` (SI x si_per_unit):
// its range is the member's, its default the struct's (settings_for reads it).
template <class S, class Sub>
Setting number_row(std::string section, std::string name, std::string option, const OptionField<S>& f, Sub sub,
                   std::string unit, double si_per_unit, std::string help, std::vector<std::string> aliases = {}) {
  Setting s = row(std::move(section), std::move(name), f.whole() ? SettingKind::integer : SettingKind::real,
                  std::move(help));
  s.unit = std::move(unit);
  s.si_per_unit = si_per_unit;
  s.range = f.range.in_units_of(si_per_unit);
  s.aliases = std::move(aliases);
  s.option = std::move(option);
  setting_hooks(s).apply = [f, sub](Configured& c, const SettingValue& v, bool) { f.set(sub(c.solve), v.si); };
  setting_hooks(s).read = [f, sub](const SolveSettings& st) { return SettingValue{.si = f.get(sub(st))}; };
  return s;
}

template <class S, class Sub>
Setting bool_row(std::string section, std::string name, std::string option, bool S::*m, Sub sub, std::string help) {
  Setting s = row(std::move(section), std::move(name), SettingKind::boolean, std::move(help));
  s.option = std::move(option);
  setting_hooks(s).apply = [m, sub](Configured& c, const SettingValue& v, bool) { sub(c.solve).*m = v.boolean; };
  setting_hooks(s).read = [m, sub](const SolveSettings& st) { return SettingValue{.boolean = sub(st).*m}; };
  return s;
}

// An enumerated member: `choices` are its values by name, in the order --help lists them.
template <class S, class E, class Sub>
Setting choice_row(std::string section, std::string name, std::string option, E S::*m, Sub sub,
                   std::vector<std::pair<std::string, E>> choices, std::string help) {
  Setting s = row(std::move(section), std::move(name), SettingKind::choice, std::move(help));
  for (const auto& [text, value] : choices) s.choices.push_back(text);
  s.option = std::move(option);
  setting_hooks(s).apply = [m, sub, choices](Configured& c, const SettingValue& v, bool) {
    for (const auto& [text, value] : choices)
      if (text == v.text) sub(c.solve).*m = value;
  };
  const std::string row_name = s.name;
  setting_hooks(s).read = [m, sub, choices, row_name](const SolveSettings& st) {
    for (const auto& [text, value] : choices)
      if (value == sub(st).*m) return SettingValue{.text = text};
    throw std::logic_error("setting " + row_name + ": the member's value has no name among its choices");
  };
  return s;
}

// The row's default, as --help and the docs show it, from its value.
std::string default_text_of(const Setting& s, const SettingValue& v) {
  switch (s.kind) {
    case SettingKind::real:
    case SettingKind::integer: return fmt_num(v.si / s.si_per_unit, "%g");
    case SettingKind::boolean: return v.boolean ? "true" : "false";
    default: return v.text;
  }
}

// A model's parameter row as a setting: its value goes into Configured::params by name.
Setting from_param(const Setting& p) {
  Setting s = p;
  const std::string name = p.name;
  const bool text = p.kind == SettingKind::text;
  setting_hooks(s).apply = [name, text](Configured& c, const SettingValue& v, bool given) {
    if (text) c.params.set_text(name, v.text, given);
    else c.params.set_number(name, v.si, given);
  };
  return s;
}

void add_tuning_rows(const TuningSpec& t, std::vector<Setting>& rows) {
  const Range range{t.min, t.max, true, false};
  Setting s;
  s.section = "controller";
  s.name = t.name;
  s.kind = SettingKind::tuning;
  s.range = range;
  s.default_value = SettingValue{.optimize = true};
  s.default_text = "optimize";
  s.help = "controller tuning " + t.name + ": " + t.help +
           "; a number fixes it, \"optimize\" maximises P = min(x_L, x_H) over [" + t.name +
           "_min, " + t.name + "_max] subject to the settling time";
  s.sweepable = true;
  // Files written before the tuning had its model's name called every tuning "beta".
  if (t.name != "beta") s.aliases = {"beta"};
  setting_hooks(s).apply = [](Configured& c, const SettingValue& v, bool) {
    c.solve.optimize = v.optimize;
    if (!v.optimize) c.solve.fixed_tuning = v.si;
  };
  rows.push_back(s);
  const std::vector<std::string> legacy_min = t.name != "beta" ? std::vector<std::string>{"beta_min"} : std::vector<std::string>{};
  const std::vector<std::string> legacy_max = t.name != "beta" ? std::vector<std::string>{"beta_max"} : std::vector<std::string>{};
  // The search bounds: TuningOptions members in the range of the model's tuning parameter.
  const auto& tf = TuningOptions::fields();
  rows.push_back(number_row("controller", t.name + "_min", "tuning.lo", option_field(tf, "lo"), in_tuning,
                            "", 1.0, "lower bound of the " + t.name + " search", legacy_min));
  rows.back().range = range;
  rows.push_back(number_row("controller", t.name + "_max", "tuning.hi", option_field(tf, "hi"), in_tuning,
                            "", 1.0, "upper bound of the " + t.name + " search", legacy_max));
  rows.back().range = range;
  rows.push_back(number_row("controller", t.name + "_grid_per_decade", "tuning.grid_per_decade",
                            option_field(tf, "grid_per_decade"), in_tuning, "", 1.0,
                            "grid points per decade of log10 " + t.name + " in the search's first pass (fast and "
                            "classic), before the refinement around the best feasible grid point; where the "
                            "settling time is not monotone in " + t.name + ", a denser grid visits feasible "
                            "islands a coarser one steps over (docs/design.md)"));
  rows.push_back(choice_row("controller", t.name + "_search", "tuning.search", &TuningOptions::search,
                            in_tuning, {{"fast", TuningSearch::fast}, {"classic", TuningSearch::classic}},
                            "optimiser of " + t.name + ": fast (payoff lattice, about 150 simulations per "
                            "point) or classic (grid + golden section, about 400 simulations; the reference the fast one is tested against)"));
}

// [controller] settling rows, [roa] and [simulation]: the members of SolveSettings the rows set.
void add_settling_rows(const std::string& lu, double lsi, std::vector<Setting>& rows) {
  const auto& tf = TuningOptions::fields();
  const auto& sf = SettlingOptions::fields();
  rows.push_back(number_row("controller", "settling_max", "tuning.settling_max_s", option_field(tf, "settling_max_s"),
                            in_tuning, "s", 1.0,
                            "settling-time constraint T_s of the tuning: T(tuning) <= T_s", {"settling_max_s"}));
  rows.push_back(choice_row("controller", "settling_norm", "tuning.settling.norm", &SettlingOptions::norm,
                            in_settling,
                            {{settling_norm_name(SettlingNorm::state_si), SettlingNorm::state_si},
                             {settling_norm_name(SettlingNorm::position), SettlingNorm::position}},
                            "what the settling time measures: state_si, the Euclidean norm of the whole "
                            "state's deviation in SI units (the literal reading of seed 000 section III-C), "
                            "or position, |x - x_e| along the line (docs/paper_readings.md)"));
  rows.push_back(number_row("controller", "settling_x0", "tuning.settling.x0", option_field(sf, "x0"),
                            in_settling, lu, lsi,
                            "initial displacement along the ROA' line of the settling-time run", {"settling_x0_mm"}));
}

void add_roa_rows(const std::string& lu, double lsi, std::vector<Setting>& rows) {
  const auto& rf = RoaOptions::fields();
  rows.push_back(number_row("roa", "tol", "roa.tol", option_field(rf, "tol"), in_roa, lu, lsi,
                            "bisection tolerance of each ROA' boundary", {"tol_mm"}));
  rows.push_back(number_row("roa", "scan_step", "roa.scan_step", option_field(rf, "scan_step"), in_roa, lu,
                            lsi, "outward scan resolution before the bisection", {"scan_step_mm"}));
  rows.push_back(number_row("roa", "scan_max", "roa.scan_max", option_field(rf, "scan_max"), in_roa, lu, lsi,
                            "largest displacement tried on each side (a side converging up to it is "
                            "flagged scan_limit: a lower bound)",
                            {"scan_max_mm"}));
  rows.push_back(bool_row("roa", "check_interval", "roa.check_interval", &RoaOptions::check_interval, in_roa,
                          "check that the converging set along the line is an interval at the scan "
                          "resolution (inside: every scan point converges; outside: none up to 2x "
                          "the boundary)"));
  rows.push_back(bool_row("roa", "certify", "roa.certify", &RoaOptions::certify, in_roa,
                          "prove an inner interval of ROA' (docs/models.md, certified inner intervals), "
                          "report it, and start each side's scan beyond it (points inside are not simulated); "
                          "cost measured per point in docs/certificates.md (a median of about a third of "
                          "a light-medium Fig. 5 point's time, a tenth in corn syrup)"));
  rows.push_back(number_row("roa", "certify_extend", "roa.certify_extend_steps", option_field(rf, "certify_extend_steps"),
                            in_roa, "", 1.0,
                            "with certify: extend the certified interval outward by validated integration of "
                            "the saturated loop (docs/certificates.md), at most this many validated steps per "
                            "side (a deterministic budget: 20000 cost 0.01-2 s per Fig. 5 point); 0: off"));
  Setting cells = bool_row("roa", "certify_cells", "certify_cells", &SolveSettings::certify_cells, in_solve,
                           "in a sweep: also prove, at each point, the certified interval for the whole parameter "
                           "cell between the next lower value of the sweep's real-valued parameter axis and the "
                           "point's own, with the point's controller (docs/sweeps.md, parameter cells); the "
                           "cost of one point certificate per cell for a slew-rate axis, up to a few hundred "
                           "for wide viscosity or radius cells (docs/certificates.md)");
  cells.simulate = false;
  cells.sweep_only = true;
  rows.push_back(cells);
  rows.push_back(bool_row("roa", "certify_saturated", "roa.certify_saturated", &RoaOptions::certify_saturated,
                          in_roa,
                          "with certify: also try invariant ellipsoids of the saturated loop (pm_levitation: "
                          "Hu-Lin sector, docs/certificates.md), keeping per side the larger proven bound; "
                          "larger intervals in the light media, at a cost measured there (off: the "
                          "unsaturated certificate alone)"));
  rows.push_back(bool_row("roa", "certify_corner", "roa.certify_corner", &RoaOptions::certify_corner, in_roa,
                          "with certify and certify_extend: certify_saturated's certificate, its extension "
                          "carrying each piece of the line across the saturation corner as a segment of "
                          "starts (pm_levitation: the affine set model, bounded branch by branch of the "
                          "saturation and halved in flight, on stiff loops (fastest rate > 100 x the slowest "
                          "mode's: corn syrup, r = 0.05 mm) with validated steps up to 0.01 / the slowest rate, "
                          "docs/certificates.md; larger on the light media; at certify_extend = 400000: 3-200 s "
                          "per point on a loaded machine); em1d, em2d: their "
                          "certificate extended by segments of starts, with certify_cover the cover's "
                          "(docs/certificates.md; 10-60 s per point at 100000); ce152: the same, for lqr "
                          "with certify_cover the cover's (about 12-15 s per point at 100000), for fl through "
                          "its exactly linear loop (0.1-0.7 s); other models: as certify_saturated. With a "
                          "pm_levitation cell (roa --cell, certify_cells), the cell's interval is extended the "
                          "same way for every plant of the cell (its sub-ranges' ellipsoids as targets, "
                          "certify_extend steps per side and sub-range)"));
  rows.push_back(bool_row("roa", "certify_cover", "roa.certify_cover", &RoaOptions::certify_cover, in_roa,
                          "with certify: the model's slower proof where it has one (em1d, em2d: a Lyapunov "
                          "matrix designed by sampling and V' < 0 proven by a cover of directions instead of "
                          "a norm bound, docs/certificates.md; 1-3 s per point against 0.03 s; ce152 lqr: the "
                          "cover for the converged set's P, about half a point's time); other models: the "
                          "default proof"));
  rows.push_back(bool_row("roa", "extend_undecided", "roa.extend_undecided", &RoaOptions::extend_undecided,
                          in_roa,
                          "re-run a run still undecided at the horizon with 4x the horizon, at most twice "
                          "(16x), before it decides anything"));
  rows.push_back(bool_row("roa", "sensitivity", "sensitivity", &SolveSettings::sensitivity, in_solve,
                          "re-bisect each boundary under perturbed assumptions (horizon x2, tolerances /100, "
                          "the model's stop thresholds) and report the spread (about 30 more simulations)"));
}

void add_simulation_rows(std::vector<Setting>& rows) {
  const auto& inf = IntegratorOptions::fields();
  rows.push_back(number_row("simulation", "rtol", "integ.rtol", option_field(inf, "rtol"), in_integ, "", 1.0,
                            "CVODE relative tolerance"));
  rows.push_back(number_row("simulation", "atol", "integ.atol", option_field(inf, "atol"), in_integ, "", 1.0,
                            "CVODE absolute tolerance, in the SI unit of each state component"));
  rows.push_back(number_row("simulation", "horizon", "integ.horizon_s", option_field(inf, "horizon_s"), in_integ,
                            "s", 1.0, "simulation horizon: a run not converged by then ends undecided", {"horizon_s"}));
  rows.push_back(choice_row("simulation", "method", "integ.method", &IntegratorOptions::method, in_integ,
                            {{"auto", Method::automatic}, {"bdf", Method::bdf}, {"adams", Method::adams},
                             {"dopri5", Method::dopri5}},
                            "integration method: auto (BDF when the loop is stiff, else nonstiff_method), bdf and adams "
                            "(CVODE), dopri5 (explicit Dormand-Prince 5(4))"));
  rows.push_back(choice_row("simulation", "nonstiff_method", "integ.nonstiff_method", &IntegratorOptions::nonstiff_method,
                            in_integ, {{"dopri5", Method::dopri5}, {"adams", Method::adams}},
                            "integrator of non-stiff loops under method auto: dopri5, or adams (CVODE's "
                            "Adams-Moulton; auto takes it for loops with impacts, e.g. servo end stops)"));
  rows.push_back(number_row("simulation", "max_steps", "integ.max_steps", option_field(inf, "max_steps"),
                            in_integ, "", 1.0,
                            "CVODE internal step budget per simulation (beyond: solver_failure)"));
  rows.push_back(bool_row("simulation", "early_stop", "integ.early_stop", &IntegratorOptions::early_stop,
                          in_integ,
                          "end a run as converged as soon as it enters the certified neighbourhood "
                          "(false: integrate the whole horizon, decide there)"));
  rows.push_back(number_row("simulation", "max_simulations", "max_simulations",
                            option_field(SolveSettings::fields(), "max_simulations"),
                            in_solve, "", 1.0,
                            "refuse a computation (a point, a slice, a whole sweep) estimated at more simulations "
                            "than this; run --dry-run prints the estimate (1e9: about 6 days on 2 cores at 1 ms each)"));
}

}  // namespace

SettingHooks& setting_hooks(Setting& s) {
  if (!s.hooks.has_value()) s.hooks = SettingHooks{};
  return std::any_cast<SettingHooks&>(s.hooks);
}

const SettingHooks& setting_hooks(const Setting& s) {
  static const SettingHooks none;
  const SettingHooks* h = std::any_cast<SettingHooks>(&s.hooks);
  return h ? *h : none;
}

std::vector<Setting> settings_for(const ModelSpec& spec) {
  std::vector<Setting> rows;
  for (const Setting& p : spec.params) rows.push_back(from_param(p));

  const std::string lu = spec.line_unit;
  const double lsi = spec.line_si_per_unit;
  if (spec.tuning) add_tuning_rows(*spec.tuning, rows);
  if (!spec.gain_names.empty()) {  // a designed controller replayed (docs/design.md)
    Setting g;
    g.section = "controller";
    g.name = "gains";
    g.kind = SettingKind::numbers;
    g.count = static_cast<int>(spec.gain_names.size());
    g.help = "the controller as its gain vector (" + join(spec.gain_names, ", ") + "; " + spec.gain_help +
             "), e.g. as `roasweep design` reports it; replaces the tuning";
    setting_hooks(g).apply = [](Configured& c, const SettingValue& v, bool given) {
      if (given) c.solve.gains = v.numbers;
    };
    rows.push_back(g);
    // A designed controller per point (sweeps/run/design_point.h, docs/design.md).
    Setting t = choice("controller", "tuning", {"model", "design"}, "model",
                       "which controller a point uses: model, the model's own (its tuning optimised or "
                       "fixed, or its printed compensator), or design, the controller designed for the "
                       "largest P under the settling constraint, started from (and never worse than) "
                       "the model's own, as 'roasweep design' designs it; the designed gains, the tuned "
                       "controller's result and the design's summary become columns",
                       [](Configured& c, const std::string& v) { c.solve.design = v == "design"; });
    t.simulate = false;
    rows.push_back(t);
    const auto& df = DesignOptions::fields();
    Setting ev = number_row("controller", "design_max_evaluations", "design_options.max_evaluations",
                            option_field(df, "max_evaluations"), in_design, "", 1.0,
                            "with tuning = design: candidates evaluated at most per point");
    ev.simulate = false;
    rows.push_back(ev);
    Setting gp = number_row("controller", "design_global_points", "design_options.global_points",
                            option_field(df, "global_points"), in_design, "", 1.0,
                            "with tuning = design: Halton points of the design's global stage (0: none)");
    gp.simulate = false;
    rows.push_back(gp);
    Setting ob = choice("controller", "design_objective",
                        {"P", "slice_area", "min_lost_displacement", "basin_fraction", "certified"}, "P",
                        "with tuning = design: what the design maximises under the settling constraint: P "
                        "(min(x_L, x_H)), slice_area, min_lost_displacement or basin_fraction (the [analysis] of "
                        "that name measures it; analysis = roa becomes it), or certified (the certified inner "
                        "interval's min side, a proven bound); docs/design.md",
                        [](Configured& c, const std::string& v) { c.solve.design_options.objective = v; });
    ob.simulate = false;
    rows.push_back(ob);
  }
  add_settling_rows(lu, lsi, rows);
  add_roa_rows(lu, lsi, rows);
  add_simulation_rows(rows);
  // Every solver row's default is the struct's member (with the model's scale).
  const SolveSettings defaults = default_settings(spec);
  for (Setting& r : rows)
    if (const SettingHooks& h = setting_hooks(r); h.read) {
      r.default_value = h.read(defaults);
      r.default_text = default_text_of(r, *r.default_value);
    }
  add_analysis_settings(spec, rows);  // [analysis] (sweeps/run/analysis.h)
  return rows;
}

const Setting* find_setting(const std::vector<Setting>& table, const std::string& key,
                            const std::string& section) {
  for (const Setting& s : table)
    if ((section.empty() || s.section == section) && s.matches(key)) return &s;
  return nullptr;
}

}  // namespace roasweep
