// `roasweep design`: the controller of one configuration designed for the largest P under
// the settling constraint (sweeps/run/design_point.h, docs/design.md). Text or --json, and with
// -o an HDF5 file (format roasweep-design) holding the history.
#include <omp.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "engine/text.h"
#include "models/registry.h"
#include "outputs/file_io.h"
#include "outputs/h5.h"
#include "outputs/results_file.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/data_files.h"
#include "sweeps/cli/design_cli.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/run/run_files.h"
#include "sweeps/run/run_results.h"
#include "sweeps/version.h"

namespace roasweep {

std::string gains_text(const std::vector<double>& g) {
  std::string s;
  for (std::size_t i = 0; i < g.size(); ++i) s += (i ? "," : "") + fmt_num(g[i], "%.17g");
  return s;
}

std::string design_replay(const ModelSpec& spec, const std::string& given, const std::vector<double>& gains) {
  return "roasweep roa" + std::string(&spec != &default_model() ? " --model " + spec.name : "") +
         (given.empty() ? "" : " " + given) + " --gains " + gains_text(gains);
}

void add_design_options(cli::App& sub, DesignOptions& d, const std::string& group) {
  sub.add_option("--global-points", d.global_points,
                 option_help("Halton points of the global stage in the design box (0: none)", "", "[0, 100000]",
                             std::to_string(d.global_points)))
      ->check(cli::Range(0, 100000))->group(group);
  sub.add_option("--step", d.initial_step,
                 option_help("first compass step of the local stage, as a fraction of each coordinate's box width",
                             "", "(0, 1]", fmt_num(d.initial_step, "%g")))
      ->check(cli::Range(1e-9, 1.0))->group(group);
  sub.add_option("--min-step", d.min_step,
                 option_help("the local stage stops below this step (fraction of the box width)", "", "(0, 1]",
                             fmt_num(d.min_step, "%g")))
      ->check(cli::Range(1e-9, 1.0))->group(group);
  sub.add_option("--restarts", d.restarts,
                 option_help("local searches also started from the best feasible points of the global stage", "",
                             "[0, 1000]", std::to_string(d.restarts)))
      ->check(cli::Range(0, 1000))->group(group);
  sub.add_option("--max-evaluations", d.max_evaluations,
                 option_help("candidates evaluated at most", "", "[1, 1e6]", std::to_string(d.max_evaluations)))
      ->check(cli::Range(1, 1000000))->group(group);
  sub.add_option("--threads", d.threads,
                 "worker threads (OpenMP), one candidate per job; results do not depend on it "
                 "[default: all cores, OMP_NUM_THREADS if set]")
      ->check(cli::Range(1, 4096))->group(group);
}

namespace {

nlohmann::ordered_json history_json(const DesignReport& r, const ModelSpec& spec) {
  const double u = 1.0 / spec.line_si_per_unit;
  nlohmann::ordered_json ev = nlohmann::ordered_json::array();
  for (const DesignEvaluation& e : r.search.evaluations) {
    nlohmann::ordered_json o;
    o["round"] = e.round;
    o["z"] = e.z;
    o["built"] = e.built;
    o["excluded"] = e.excluded;
    o["feasible"] = e.feasible;
    if (e.built && !e.excluded) o["settling_time_s"] = std::isfinite(e.settling_s) ? nlohmann::ordered_json(e.settling_s) : nlohmann::ordered_json();
    if (e.feasible && r.objective == "P") {
      o[qualified_key("x_L", spec.line_unit)] = e.x_L * u;
      o[qualified_key("x_H", spec.line_unit)] = e.x_H * u;
      o[qualified_key("P", spec.line_unit)] = e.payoff * u;
    } else if (e.feasible) {
      o["objective"] = e.payoff;  // SI of the objective (design_report_json: "objective")
    }
    o["simulations"] = e.simulations;
    if (!e.note.empty()) o["note"] = e.note;
    ev.push_back(o);
  }
  nlohmann::ordered_json rounds = nlohmann::ordered_json::array();
  for (const DesignRound& d : r.search.rounds) {
    nlohmann::ordered_json o;
    o["round"] = d.round;
    o["stage"] = d.stage;
    o["step"] = d.step;
    o["candidates"] = d.candidates;
    o["improved"] = d.improved;
    if (r.objective == "P")
      o[qualified_key("best_P", spec.line_unit)] = d.best_payoff * u;
    else
      o["best_objective"] = d.best_payoff;
    rounds.push_back(o);
  }
  return {{"rounds", rounds}, {"evaluations", ev}};
}

// The file's provenance and the design's summary, as root attributes.
void write_design_attributes(hid_t f, const DesignReport& r, const ModelSpec& spec,
                             const std::string& settings_text) {
  h5::write_attr(f, "format", std::string("roasweep-design"));
  h5::write_attr(f, "format_version", static_cast<std::int64_t>(1));
  h5::write_attr(f, "program", std::string("roasweep design"));
  h5::write_attr(f, "program_version", std::string(kVersion));
  h5::write_attr(f, "git_commit", std::string(kGitCommit));
  h5::write_attr(f, "date_utc", utc_now());
  h5::write_attr(f, "host", host_name());
  h5::write_attr(f, "threads", static_cast<std::int64_t>(r.threads));
  h5::write_attr(f, "model", spec.name);
  h5::write_attr(f, "settings", settings_text);
  h5::write_attr(f, "design_space", r.space.description);
  h5::write_attr(f, "kept_tuned", static_cast<std::int64_t>(r.kept_tuned));
  h5::write_attr(f, "fell_back", static_cast<std::int64_t>(r.fell_back));
  h5::write_attr(f, "wall_s", r.wall_s);
  h5::write_attr(f, "objective", r.objective);
  h5::write_attr(f, "objective_is", design_objective_info(r.objective).is);
  h5::write_attr(f, "tuned_objective", r.tuned_objective);
  h5::write_attr(f, "design_objective", r.design_objective);
  h5::write_attr(f, "objective_resolution", r.objective_resolution);
}

// One evaluated controller (the tuned incumbent or the design) as the group `name`.
void write_design_point(hid_t f, const std::string& name, const PointResult& p, const std::string& what,
                        const ModelSpec& spec) {
  h5::Handle g = h5::create_group(f, name);
  h5::write_attr(g, "description", what);
  h5::write_attr(g, "x_L", p.roa.low.boundary);
  h5::write_attr(g, "x_H", p.roa.high.boundary);
  h5::write_attr(g, "P", p.roa.payoff());
  h5::write_attr(g, "units", std::string("m"));
  h5::write_attr(g, "settling_time_s", p.settling_s);
  h5::write_attr(g, "feasible", static_cast<std::int64_t>(p.feasible));
  h5::write_attr(g, "status", static_cast<std::int64_t>(p.status));
  h5::write_attr(g, "status_text", status_text(p.status));
  h5::write_attr(g, "simulations", static_cast<std::int64_t>(p.counts.total()));
  if (p.tunable && spec.tuning) h5::write_attr(g, spec.tuning->name, p.tuning);
  h5::Handle d = h5::write_dataset(g, "gains", {p.gains.size()}, p.gains, h5::DType::f64);
  h5::write_attr(d, "description", spec.gain_help);
  h5::write_attr(d, "names", join(spec.gain_names));
}

void write_design_space(hid_t f, const DesignReport& r) {
  using h5::DType;
  h5::Handle g = h5::create_group(f, "space");
  h5::write_attr(g, "description", r.space.description);
  const hsize_t n = r.space.names.size();
  h5::write_dataset(g, "names", {n}, r.space.names);
  h5::write_dataset(g, "help", {n}, r.space.help);
  h5::write_dataset(g, "lo", {n}, r.space.lo, DType::f64);
  h5::write_dataset(g, "hi", {n}, r.space.hi, DType::f64);
  h5::write_dataset(g, "start", {n}, r.space.start, DType::f64);
  h5::write_dataset(g, "chosen", {n}, r.search.z, DType::f64);
}

// The history's evaluations: one row per candidate.
void write_design_evaluations(hid_t g, const DesignReport& r) {
  using h5::DType;
  const auto& ev = r.search.evaluations;
  const hsize_t m = ev.size(), n = r.space.names.size();
  std::vector<double> z, round, built, excl, feas, ts, xl, xh, pp, obj, sims;
  for (const DesignEvaluation& e : ev) {
    for (double v : e.z) z.push_back(v);
    round.push_back(e.round);
    built.push_back(e.built);
    excl.push_back(e.excluded);
    feas.push_back(e.feasible);
    ts.push_back(e.built && !e.excluded ? e.settling_s : NAN);
    const bool roa = e.feasible && r.objective == "P";  // an inner ROA' was bisected
    xl.push_back(roa ? e.x_L : NAN);
    xh.push_back(roa ? e.x_H : NAN);
    pp.push_back(roa ? e.payoff : NAN);
    obj.push_back(e.feasible ? e.payoff : NAN);
    sims.push_back(static_cast<double>(e.simulations));
  }
  h5::write_dataset(g, "z", {m, n}, z, DType::f64);
  h5::write_dataset(g, "round", {m}, round, DType::i32);
  h5::write_dataset(g, "built", {m}, built, DType::i8);
  h5::write_dataset(g, "excluded", {m}, excl, DType::i8);
  h5::write_dataset(g, "feasible", {m}, feas, DType::i8);
  h5::write_dataset(g, "settling_time", {m}, ts, DType::f64);
  h5::write_dataset(g, "x_L", {m}, xl, DType::f64);
  h5::write_dataset(g, "x_H", {m}, xh, DType::f64);
  h5::write_dataset(g, "P", {m}, pp, DType::f64);
  {
    h5::Handle d = h5::write_dataset(g, "objective", {m}, obj, DType::f64);
    h5::write_attr(d, "description", "the candidate's objective (root attribute objective; SI), when feasible");
  }
  h5::write_dataset(g, "simulations", {m}, sims, DType::i64);
}

// The history's rounds: one row per round of the search.
void write_design_rounds(hid_t g, const DesignReport& r) {
  using h5::DType;
  std::vector<double> rr, step, cand, imp, best;
  std::vector<std::string> stage;
  for (const DesignRound& d : r.search.rounds) {
    rr.push_back(d.round);
    stage.push_back(d.stage);
    step.push_back(d.step);
    cand.push_back(d.candidates);
    imp.push_back(d.improved);
    best.push_back(d.best_payoff);
  }
  const hsize_t k = rr.size();
  h5::write_dataset(g, "round_index", {k}, rr, DType::i32);
  h5::write_dataset(g, "round_stage", {k}, stage);
  h5::write_dataset(g, "round_step", {k}, step, DType::f64);
  h5::write_dataset(g, "round_candidates", {k}, cand, DType::i32);
  h5::write_dataset(g, "round_improved", {k}, imp, DType::i8);
  h5::write_dataset(g, "round_best_P", {k}, best, DType::f64);  // of the objective (root attribute)
}

void write_design_file(const std::string& path, const DesignReport& r, const ModelSpec& spec,
                       const std::string& settings_text) {
  h5::Handle f = h5::create_memory_file(path);
  write_design_attributes(f, r, spec, settings_text);
  write_design_point(f, "tuned", r.tuned, "the model's own tuning (the incumbent of the design)", spec);
  write_design_point(f, "design", r.design, "the designed controller, evaluated as 'roa --gains' evaluates it", spec);
  write_design_space(f, r);
  {
    h5::Handle g = h5::create_group(f, "history");
    write_design_evaluations(g, r);
    write_design_rounds(g, r);
  }
  write_image_atomically(path, h5::file_image(f));
}

}  // namespace

nlohmann::ordered_json design_report_json(const ModelSpec& spec, const Configured& conf, const DesignReport& r,
                                          const std::string& given) {
  SolveSettings ds = conf.solve;
  ds.gains = r.gains;
  const ResultSchema tuned_schema = result_schema(spec, conf.solve);
  const ResultSchema design_schema = result_schema(spec, ds);
  const PointView tv{spec, conf.params, conf.solve, r.tuned};
  const PointView dv{spec, conf.params, ds, r.design};
  const std::string replay = design_replay(spec, given, r.gains);
  const double gain = (r.design.roa.payoff() - r.tuned.roa.payoff()) / spec.line_si_per_unit;
  nlohmann::ordered_json j;
  j["model"] = spec.name;
  j["design_space"] = {{"description", r.space.description}, {"names", r.space.names}, {"help", r.space.help},
                       {"lo", r.space.lo}, {"hi", r.space.hi}, {"start", r.space.start}, {"chosen", r.search.z}};
  j["gains"] = r.gains;
  j["gains_text"] = gains_text(r.gains);
  j["replay"] = replay;
  if (r.objective != "P") {
    const DesignObjectiveInfo& o = design_objective_info(r.objective);
    j["objective"] = {{"name", o.name}, {"is", o.is}, {"help", o.help}, {"tuned", r.tuned_objective},
                      {"design", r.design_objective}, {"resolution", r.objective_resolution}};
  }
  j["kept_tuned"] = r.kept_tuned;
  j["fell_back"] = r.fell_back;
  j[qualified_key("P_gain", spec.line_unit)] = gain;
  j["tuned"] = point_json(tuned_schema, tv);
  j["design"] = point_json(design_schema, dv);
  j["history"] = history_json(r, spec);
  j["candidates"] = r.search.evaluations.size();
  j["search_simulations"] = r.search.counts.total();
  j["threads"] = r.threads;
  j["wall_s"] = r.wall_s;
  return j;
}

namespace {

struct DesignCmd {
  SettingsArgs settings;
  DesignOptions design;
  bool json = false;
  std::string out;
  bool force = false;
};

// Configured settings of the command: the objective checked before any simulation, the
// design tuning refused.
Configured configure_design(DesignCmd& c, const cli::App& sub, const ModelSpec& spec) {
  if (spec.gain_names.empty()) throw InputError("design: model " + spec.name + " has no controller design space");
  if (!c.out.empty()) {
    if (file_exists(c.out) && !c.force) throw InputError("-o " + c.out + " exists; give --force to overwrite it");
    check_output_path(c.out, {}, "-o: ");
    remove_dead_temporaries(c.out);
  }
  const DesignObjectiveInfo& objective = design_objective_info(c.design.objective, "--objective");  // before any simulation
  // An analysis objective's analysis, given before the flags are checked (implied_analysis).
  if (const Setting* a = find_setting(c.settings.table, "analysis", "analysis"))
    if (const auto kind = implied_analysis(objective.name, c.settings.raw.count(a) > 0)) {
      c.settings.raw[a] = *kind;
      c.settings.flag[a] = "--analysis";
    }
  Configured conf = resolve_settings(c.settings, sub);
  refuse_design_tuning(conf.solve, "design", "leave --tuning out (this command designs; its options are --global-points, ...)");
  apply_design_objective(conf.solve, c.design.objective, "--objective");
  return conf;
}

// The settings as given (flags and values) and the replay's: the replay leaves the tuning out,
// the gains replace it.
struct GivenText {
  std::string given, replay_given;
};

GivenText given_text(const SettingsArgs& settings, const ModelSpec& spec) {
  GivenText t;
  for (const auto& [s, text] : settings.raw) {
    const std::string g = settings.flag.at(s) + " " + text;
    t.given += (t.given.empty() ? "" : " ") + g;
    if (!(spec.tuning && s->section == "controller" && s->name == spec.tuning->name))
      t.replay_given += (t.replay_given.empty() ? "" : " ") + g;
  }
  return t;
}

// The text view's line of the objective, when it is not P.
std::string objective_text(const DesignReport& r, const ModelSpec& spec) {
  const DesignObjectiveInfo& o = design_objective_info(r.objective);
  const std::string unit = o.name == "certified"    ? spec.line_si_unit
                           : o.name == "slice_area" ? "SI, the plane's units"
                           : o.name == "min_lost_displacement" ? "reference magnitudes"
                                                               : "fraction";
  return o.name + ": tuned " + fmt_num(r.tuned_objective, "%.6g") + " -> design " +
         fmt_num(r.design_objective, "%.6g") + " (" + unit + "; " + o.is + ": " + o.help + ")";
}

// The search's rounds, one table row each.
void print_design_rounds(std::ostream& os, const DesignReport& r, const ModelSpec& spec) {
  const double u = 1.0 / spec.line_si_per_unit;
  const bool by_p = r.objective == "P";
  os << "  rounds:  round  stage      step     candidates  improved  best "
     << (by_p ? "P [" + spec.line_unit + "]" : r.objective) << " (of its search)\n";
  for (const DesignRound& d : r.search.rounds) {
    char buf[160];
    std::snprintf(buf, sizeof buf, by_p ? "           %5d  %-9s  %-7.4g  %10d  %-8s  %.4f\n"
                                        : "           %5d  %-9s  %-7.4g  %10d  %-8s  %.6g\n",
                  d.round, d.stage.c_str(), d.step, d.candidates, d.improved ? "yes" : "no",
                  by_p ? d.best_payoff * u : d.best_payoff);
    os << buf;
  }
}

void print_design_text(std::ostream& os, const DesignReport& r, const ModelSpec& spec, const std::string& given,
                       const std::string& replay, const std::string& out) {
  const double u = 1.0 / spec.line_si_per_unit;
  const double gain = (r.design.roa.payoff() - r.tuned.roa.payoff()) * u;
  auto line = [&](const std::string& k, const std::string& v) {
    os << "  " << k << std::string(k.size() < 22 ? 22 - k.size() : 1, ' ') << v << "\n";
  };
  os << "roasweep design: " << spec.name << (given.empty() ? "" : " " + given) << "\n";
  line("design space", r.space.description);
  auto interval = [&](const PointResult& p) {
    return "[-" + fmt_num(p.roa.low.boundary * u, "%.4f") + ", " + fmt_num(p.roa.high.boundary * u, "%.4f") +
           "] " + spec.line_unit + ", P = " + fmt_num(p.roa.payoff() * u, "%.4f") + " " + spec.line_unit +
           ", T = " + fmt_num(p.settling_s, "%.3g") + " s, status " + status_text(p.status);
  };
  line("tuned (incumbent)", interval(r.tuned) +
                                (r.tuned.tunable && spec.tuning
                                     ? ", " + spec.tuning->name + " = " + fmt_num(r.tuned.tuning, "%.6g")
                                     : std::string()));
  line("design", interval(r.design));
  line("P gain", fmt_num(gain, "%.4f") + " " + spec.line_unit +
                     (r.kept_tuned   ? " (no candidate beat the tuned controller by a bisection tolerance)"
                      : r.fell_back ? " (the best candidate was not better on the full search: tuned kept)"
                      : !r.tuned.feasible ? " (the tuned controller does not meet the settling constraint)"
                                    : ""));
  if (r.objective != "P") line("objective", objective_text(r, spec));
  std::string z;
  for (std::size_t i = 0; i < r.search.z.size(); ++i)
    z += (i ? ", " : "") + r.space.names[i] + " = " + fmt_num(r.search.z[i], "%.4g");
  line("coordinates", z + (r.kept_tuned || r.fell_back ? " (the tuned controller's)" : ""));
  line("gains", join(spec.gain_names) + " = " + gains_text(r.gains));
  line("replay", replay);
  line("search", std::to_string(r.search.evaluations.size()) + " candidates, " +
                     std::to_string(r.search.rounds.size()) + " rounds, " +
                     std::to_string(r.search.counts.total()) +
                     (r.objective == "P" ? " simulations (inner ROA': no certificate, no interval check)"
                                         : " simulations (settling runs and the objective's measurement)"));
  print_design_rounds(os, r, spec);
  line("threads", std::to_string(r.threads) + " (results do not depend on it)");
  line("wall time", fmt_num(r.wall_s, "%.3g") + " s");
  if (!out.empty()) line("output", out);
}

int run_design(DesignCmd& c, const cli::App& sub, const ModelSpec& spec) {
  const Configured conf = configure_design(c, sub, spec);
  FileDataSource data;
  const DesignReport r = design_point(spec, conf.params, data, conf.solve, c.design);
  const GivenText t = given_text(c.settings, spec);
  if (!c.out.empty()) write_design_file(c.out, r, spec, t.given);
  if (c.json) {
    nlohmann::ordered_json j = design_report_json(spec, conf, r, t.replay_given);
    j["settings"] = t.given;
    if (!c.out.empty()) j["out"] = c.out;
    std::cout << j.dump(2) << "\n";
  } else {
    print_design_text(std::cout, r, spec, t.given, design_replay(spec, t.replay_given, r.gains), c.out);
  }
  return r.design.status != kStatusOk ? 1 : 0;
}

}  // namespace

void add_design_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec) {
  auto cmd = std::make_shared<DesignCmd>();
  cli::App* sub = app.add_subcommand(
      "design", "design the controller of one configuration for the largest P = min(x_L, x_H) under the "
                "settling constraint, starting from (and never worse than) the tuned controller");
  sub->allow_extras();
  add_settings_options(*sub, cmd->settings, spec);
  const std::string g = "Design";
  add_design_options(*sub, cmd->design, g);
  {
    const std::string help =
        "what the design maximises under the settling constraint: P = min(x_L, x_H) (a sample), slice_area "
        "(the [analysis] ray slice's area, a sample), min_lost_displacement (the [analysis] smallest lost "
        "displacement, an upper bound), basin_fraction (the [analysis] basin fraction, a Monte Carlo sample in "
        "the tuned controller's box) or certified (the certified interval's min side, a proven lower bound); an "
        "analysis objective is measured with the [analysis] settings (docs/design.md) [default: P]";
    sub->add_option("--objective", cmd->design.objective, help)->type_name("NAME")->group(g);
  }
  sub->add_option("-o,--output", cmd->out, "write the design and its history (HDF5, format roasweep-design)")
      ->type_name("OUT.h5")->group(g);
  sub->add_flag("--force", cmd->force, "overwrite an existing -o file")->group(g);
  sub->add_flag("--json", cmd->json, "print one JSON object (the tuned and designed points as 'roa --json', the history)")
      ->group(g);
  sub->footer("The designed gains are printed with 17 significant digits: 'roa --gains' with them and the same "
              "settings reproduces the design's ROA' exactly (docs/design.md).\nExit status: 0 ok, 1 the design "
              "carries a status flag (as roa), 2 bad input.");
  sub->callback([cmd, &action, sub, &spec] {
    action = [cmd, sub, &spec]() -> int { return run_design(*cmd, *sub, spec); };
  });
}

}  // namespace roasweep
