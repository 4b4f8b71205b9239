// `roasweep slice`: the region of attraction beyond the ROA' line (engine/region.h)
// for one configuration. The model's settings are those of `roa` (the settings schema, the
// tuning optimised unless fixed); the point is solved as `roa` solves it (tuning, ROA'),
// then the [analysis] settings' analysis runs on the loop of the tuning used, over
// --threads OpenMP threads (results identical for any count): by default the ray slice in
// --plane, --grid the quadtree grid, --analysis min_displacement / basin_fraction the
// others. Output: text (or --json) with the point's columns and the analysis's details,
// and with -o the region file (outputs/slice_file.h, format roasweep-region) that
// outputs/plot/plot_slice.py draws: ROA' and the certified inner interval ride along the
// horizontal axis when it is the ROA' line's component.
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/error.h"
#include "engine/text.h"
#include "outputs/slice_file.h"
#include "sweeps/run/analysis.h"
#include "sweeps/run/analysis_run.h"
#include "sweeps/api/api.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/design_point.h"
#include "sweeps/schema/region_schema.h"
#include "sweeps/schema/results_schema.h"
#include "sweeps/run/run_results.h"
#include "sweeps/run/run_files.h"
#include "sweeps/cli/slice_views.h"
#include "sweeps/cli/ticker.h"
#include "sweeps/version.h"

namespace roasweep {

namespace {

struct SliceCmd {
  SettingsArgs settings;
  bool grid = false;
  bool json = false;
  bool force = false;
  std::string out;
  bool out_given = false;  // -o given (an empty -o is refused)
  int threads = 0;
  std::string fail_on;
};

// --grid and --analysis agree; the analysis the command runs goes into the given settings.
void choose_analysis(SliceCmd& c) {
  const Setting* s = find_setting(c.settings.table, "analysis", "analysis");
  if (!s) throw std::logic_error("settings table has no analysis row");
  const auto given = c.settings.raw.find(s);
  if (given == c.settings.raw.end()) {
    c.settings.raw[s] = c.grid ? "grid" : "slice";
    c.settings.flag[s] = s->cli_flag();
    return;
  }
  if (given->second == "roa")
    throw InputError("--analysis roa: slice computes a region (slice, grid, min_displacement, basin_fraction); "
                     "for ROA' alone use 'roasweep roa'");
  if (c.grid && given->second != "grid")
    throw InputError("give either --grid or --analysis " + given->second + ", not both");
}

std::string shell_quote(const std::string& v) {
  if (!v.empty() && v.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.,:/+-=@") ==
                        std::string::npos)
    return v;
  std::string q = "'";
  for (char ch : v) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

RegionFile region_file(const SliceOutput& o, const ClosedLoop& loop, const SliceCmd& c) {
  RegionFile f;
  // A command line that replays the run: `roasweep slice` with --model and every given
  // setting under its own flag, in table order (values shell-quoted where needed).
  std::string given = "roasweep slice --model " + o.spec.name;
  for (const Setting& s : c.settings.table) {
    const auto it = c.settings.raw.find(&s);
    if (it != c.settings.raw.end()) given += " " + s.cli_flag() + " " + shell_quote(it->second);
  }
  if (c.settings.optimize_flag && o.spec.tuning) {
    std::string t = o.spec.tuning->name;
    for (char& ch : t) ch = ch == '_' ? '-' : ch;
    given += " --optimize-" + t;
  }
  f.root = {
      ResultAttr::txt("program", "roasweep slice"),
      ResultAttr::txt("program_version", kVersion),
      ResultAttr::txt("git_commit", kGitCommit),
      ResultAttr::txt("date_utc", utc_now()),
      ResultAttr::txt("host", host_name()),
      ResultAttr::integer("threads", o.threads),
      ResultAttr::txt("model", o.spec.name),
      ResultAttr::txt("model_source", o.spec.source),
      ResultAttr::txt("settings", given),
      ResultAttr::txt("analysis", analysis_name(o.run.plan.kind)),
      ResultAttr::real("roa_tol_m", o.conf.solve.roa.tol),
      ResultAttr::txt("status", status_text(o.point.status)),
  };
  if (o.spec.tuning) {
    f.root.push_back(ResultAttr::txt("tuning_name", o.spec.tuning->name));
    f.root.push_back(ResultAttr::real("tuning", o.point.tuning));
    f.root.push_back(ResultAttr::txt("tuning_mode", o.point.optimized ? "optimize" : "fixed"));
  }
  for (const Setting& p : o.spec.params) {
    if (!o.conf.params.has(p.name)) continue;
    if (p.kind == SettingKind::text) {
      f.model.push_back(ResultAttr::txt(p.name, o.conf.params.text(p.name)));
    } else {
      f.model.push_back(ResultAttr::real(p.name, o.conf.params.number(p.name)));
      f.model.push_back(ResultAttr::txt(p.name + "_units", p.si_unit.empty() ? "1" : p.si_unit));
    }
  }
  set_state(f, loop);
  add_region_groups(f, region_results(o));
  return f;
}

// The point as roa solves it (tuning, ROA'), then its analysis on `threads` threads.
struct SliceSolved {
  // The loop may refer to the data its model was built from: kept alive with it.
  std::shared_ptr<FileDataSource> data = std::make_shared<FileDataSource>();
  PointResult point;
  std::shared_ptr<const ClosedLoop> loop;
  AnalysisRun run;
  StateLayout layout;
  bool on_line = false;
  std::optional<CertifiedInterval> certified;
};

SliceSolved solve_slice(const ModelSpec& spec, const Configured& conf, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  SliceSolved r;
  FileDataSource& data = *r.data;
  Integrator integ;
  // The point as roa solves it (tuning, ROA'); the analysis runs below on all threads.
  SolveSettings st = conf.solve;
  st.analysis.kind = AnalysisKind::roa;
  const auto system = spec.build(conf.params, data);
  r.point = solve_point(spec, *system, conf.params, data, st, integ);
  r.loop = conf.solve.gains.empty() ? system->close(r.point.tuning) : system->close_gains(conf.solve.gains);
  // Runs classified as the ROA' search classifies them (undecided runs extended).
  r.run = run_analysis(*r.loop, conf.solve.analysis, classifying_options(conf.solve.integ, conf.solve.roa),
                       RegionExec{threads, nullptr}, LineInterval{r.point.roa.low.boundary, r.point.roa.high.boundary});
  r.point.region = r.run.summary;
  flag_analysis(r.run.summary, r.point);
  r.layout = layout_of(*r.loop);
  r.on_line = r.run.plan.slice.plane.comp_a == r.loop->line_component();
  if (r.on_line && (r.run.slice || r.run.grid)) r.certified = r.loop->certified_interval();
  r.point.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

int run_slice(SliceCmd& c, const cli::App& sub, const ModelSpec& spec) {
  choose_analysis(c);
  const Configured conf = resolve_settings(c.settings, sub);
  refuse_design_tuning(conf.solve, "slice", "design the point with 'roasweep design' and give its gains as --gains");
  parse_fail_on(c.fail_on);  // checked before any simulation
  if (c.out_given) {
    // Checked before any simulation, against the data files the model reads.
    FileDataSource data;
    spec.build(conf.params, data);
    std::vector<InputFile> inputs;
    for (const std::string& f : data.paths()) inputs.push_back({"a data file the run reads", f});
    check_output_path(c.out, inputs, "-o: ");
    if (file_exists(c.out) && !c.force) throw InputError("-o " + c.out + " exists; give --force to overwrite it");
    remove_dead_temporaries(c.out);
  }
  const Ticker ticker("slice");  // a progress line on stderr once it runs for a few seconds
  const int threads = c.threads > 0 ? c.threads : omp_get_max_threads();
  const SliceSolved solved = solve_slice(spec, conf, threads);
  const PointResult& point = solved.point;
  const AnalysisRun& run = solved.run;
  const auto& loop = solved.loop;
  const ResultSchema schema = result_schema(spec, conf.solve);
  const SliceOutput o{spec,          conf,         point,           schema, run, solved.layout, *loop,
                      solved.certified, solved.on_line, threads};
  if (c.out_given) {
    try {
      write_region_file(c.out, region_file(o, *loop, c));
    } catch (const std::runtime_error& e) {
      throw OutputError("cannot write the region file: " + std::string(e.what()) + ". " + c.out +
                        " was not written (no partial file is left)");
    }
  }
  const PointView v{spec, conf.params, conf.solve, point};
  if (c.json) {
    nlohmann::ordered_json j = point_json(schema, v);
    const nlohmann::ordered_json details = analysis_json(o);
    for (const auto& [k, val] : details.items()) j[k] = val;
    j["threads"] = threads;
    if (!c.out.empty()) j["out"] = c.out;
    std::cout << j.dump(2) << "\n";
  } else {
    std::ostringstream head;
    print_point_text(schema, v, head);
    std::string text = head.str();
    if (text.rfind("roasweep roa:", 0) == 0) text.replace(0, 13, "roasweep slice:");
    std::cout << text;
    print_analysis_text(o, std::cout);
    print_slice_line(std::cout, "threads", std::to_string(threads) + " (results do not depend on it)");
    if (!c.out.empty()) print_slice_line(std::cout, "output", c.out + " (outputs/plot/plot_slice.py draws it)");
  }
  return exit_status_for(point.status, parse_fail_on(c.fail_on));
}

}  // namespace

std::string analysis_point_json(const ModelSpec& spec, const Configured& conf, int threads) {
  if (threads <= 0) threads = omp_get_max_threads();
  const SliceSolved solved = solve_slice(spec, conf, threads);
  const ResultSchema schema = result_schema(spec, conf.solve);
  const SliceOutput o{spec,          conf,         solved.point,    schema, solved.run, solved.layout, *solved.loop,
                      solved.certified, solved.on_line, threads};
  nlohmann::ordered_json j = point_json(schema, PointView{spec, conf.params, conf.solve, solved.point});
  const nlohmann::ordered_json details = analysis_json(o);  // outlives the loop over its items
  for (const auto& [k, val] : details.items()) j[k] = val;
  j["threads"] = threads;
  return j.dump(2);
}

void add_slice_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec) {
  auto cmd = std::make_shared<SliceCmd>();
  cli::App* sub = app.add_subcommand(
      "slice", "the region of attraction in a plane through the equilibrium (rays, or --grid), or another "
               "[analysis] (min_displacement, basin_fraction), at the tuning 'roa' would use");
  sub->allow_extras();
  add_settings_options(*sub, cmd->settings, spec);
  const std::string g = "Slice output";
  sub->add_flag("--grid", cmd->grid, "the quadtree grid in --plane instead of rays (the same as --analysis grid)")
      ->group(g);
  sub->add_option("-o,--output", cmd->out,
                  "write the region file (HDF5, format roasweep-region: outputs/slice_file.h) to this path")
      ->type_name("OUT.h5")->group(g)->each([cmd](const std::string&) { cmd->out_given = true; });
  sub->add_flag("--force", cmd->force, "overwrite an existing -o file")->group(g);
  sub->add_flag("--json", cmd->json, "print one JSON object: the keys of 'roa --json' and the analysis's details")
      ->group(g);
  sub->add_option("--threads", cmd->threads,
                  "worker threads (OpenMP), one ray, vertex or block of samples per job; results do not depend "
                  "on it [default: all cores, OMP_NUM_THREADS if set]")
      ->check(number_in(1, 4096, true))->group(g);
  add_fail_on_option(*sub, cmd->fail_on);
  sub->footer("Plane and state quantities in thousandths of the SI unit of each component (mm, mm/s, mA, mm*s); "
              "radii in reference magnitudes (--scales).\n" + status_exit_help());
  sub->callback([cmd, &action, sub, &spec] {
    action = [cmd, sub, &spec]() -> int { return run_slice(*cmd, *sub, spec); };
  });
}

}  // namespace roasweep
