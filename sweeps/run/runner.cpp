#include "sweeps/run/runner.h"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <memory>
#include <ostream>

#include "engine/error.h"
#include "engine/scheduler.h"
#include "engine/text.h"
#include "outputs/merge.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/design_point.h"
#include "sweeps/cli/progress.h"
#include "sweeps/run/run_journal.h"
#include "sweeps/run/cell.h"
#include "sweeps/run/run_results.h"
#include "sweeps/version.h"
#include "sweeps/run/work_estimate.h"

namespace roasweep {

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_stop_signal(int sig) {
  g_signal = sig;
  // A second signal takes the default action (terminate); the journal survives that too.
  std::signal(sig, SIG_DFL);
}

// Installs the handlers for the lifetime of a run and restores the previous ones.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

bool sharded(const RunOptions& opt) { return opt.shard_count > 0; }

std::string shard_text(const RunOptions& opt) {
  return std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count);
}

// The points this run computes: all, or the shard's slice (--shard I/N; outputs/merge.h).
std::vector<std::size_t> selected_points(const SweepConfig& cfg, const RunOptions& opt) {
  const std::size_t n = cfg.points.size();
  if (!sharded(opt)) {
    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    return all;
  }
  if (opt.shard_index >= opt.shard_count)
    throw InputError("--shard " + shard_text(opt) + ": the index must be in [0, " +
                     std::to_string(opt.shard_count) + ")");
  if (opt.shard_count > n)
    throw InputError("--shard " + shard_text(opt) + ": " + cfg.path + " has only " + std::to_string(n) +
                     " points; use at most " + std::to_string(n) + " shards");
  return shard_points(n, opt.shard_index, opt.shard_count);
}

// The run as configured: paths, the points to do, the journal header.
struct RunPlan {
  std::string out, from, jpath;
  std::vector<std::size_t> selected;
  JournalRecord header;
  int threads = 1;
};

RunPlan plan_run(const SweepConfig& cfg, const RunOptions& opt) {
  RunPlan p;
  p.out = opt.output.empty() ? cfg.output : opt.output;
  // Output problems name where the path came from: the config line, or -o.
  p.from = opt.output.empty() ? cfg.path + ":" + std::to_string(cfg.output_line) + ": [output] path: " : "-o: ";
  p.jpath = journal_path(p.out);
  p.selected = selected_points(cfg, opt);
  // A shard's journal resumes only the same shard.
  p.header.texts["fingerprint"] = config_fingerprint(cfg) + (sharded(opt) ? " shard " + shard_text(opt) : "");
  p.header.texts["config_path"] = cfg.path;
  p.header.texts["program_version"] = std::string(kVersion) + " (" + kGitCommit + ")";
  p.header.numbers["points"] = static_cast<double>(cfg.points.size());
  p.threads = opt.distributor ? opt.distributor->workers() : opt.threads > 0 ? opt.threads : omp_get_max_threads();
  return p;
}

void log_start(const SweepConfig& cfg, const RunOptions& opt, const RunPlan& p, std::size_t resumed,
               std::ostream& log) {
  if (opt.quiet) return;
  log << "roasweep: " << cfg.path << ": " << cfg.points.size() << " points (" << cfg.mode_name();
  for (std::size_t k = 0; k < cfg.axes.size(); ++k)
    log << (k ? " x " : " ") << cfg.axes[k].name << "[" << cfg.axes[k].size() << "]";
  log << ")";
  if (sharded(opt)) log << ", shard " << shard_text(opt) << ": " << p.selected.size() << " of them";
  log << " on " << p.threads << (opt.distributor ? " MPI worker rank" : " thread") << (p.threads == 1 ? "" : "s");
  if (resumed) log << "; " << resumed << " already done (resumed)";
  log << "\n";
}

// Computes the missing points, journaling each as it finishes, each from its System in
// `built` (check_points_buildable's; empty: each point is built by its job), which is
// released as its point is solved. Returns the number of points now done; throws
// OutputError when the journal cannot be written.
void compute_points(const SweepConfig& cfg, const ResultSchema& schema, const RunOptions& opt,
                    const RunPlan& p, const DataSource& data, JournalWriter& journal, JournalState& st,
                    Progress& progress, std::vector<std::shared_ptr<const System>> built) {
  std::vector<std::size_t> todo;
  for (std::size_t i : p.selected)
    if (!st.results[i]) todo.push_back(i);
  std::vector<std::shared_ptr<const System>> systems(todo.size());  // the points to do only
  if (!built.empty())
    for (std::size_t k = 0; k < todo.size(); ++k) systems[k] = std::move(built[todo[k]]);
  built.clear();
  std::size_t journaled = p.selected.size() - todo.size();  // complete records in the journal
  SignalGuard guard;
  auto job = [&](std::size_t k, Integrator& integ) {
    const std::shared_ptr<const System> system = std::move(systems[k]);  // job k alone touches systems[k]
    return solve_sweep_point(cfg, schema, todo[k], data, integ, system.get());
  };
  auto done_job = [&](std::size_t k, JournalRecord rec) {
    const std::size_t i = todo[k];
    journal.append(JournalPoint{i, rec});  // throws on a write failure: the run stops
    journal.check_in_place();              // throws if the directory was removed/replaced
    ++journaled;
    progress.point_done(static_cast<long>(rec.number("simulations", 0)));
    st.results[i] = std::move(rec);
  };
  try {
    if (opt.distributor)
      opt.distributor->run(todo, done_job, [] { return g_signal != 0; });
    else
      run_jobs(todo.size(), p.threads, job, done_job, [] { return g_signal != 0; });
  } catch (const std::exception& e) {
    progress.finish();
    throw OutputError("journal write failed, run stopped: " + std::string(e.what()) + ". " +
                      std::to_string(journaled) + " of " + std::to_string(cfg.points.size()) +
                      " points were finished and journaled before; " + p.out +
                      " was not written. Free space / restore the directory, then run again with --resume");
  }
}

// Writes OUT from the records of the selected points and removes the journal.
std::vector<JournalRecord> write_output(const SweepConfig& cfg, const ResultSchema& schema, const RunOptions& opt,
                                        const RunPlan& p, JournalState& st, double elapsed_s,
                                        std::size_t resumed, std::ostream& log) {
  std::vector<JournalRecord> recs;
  for (std::size_t i : p.selected) recs.push_back(std::move(*st.results[i]));
  ResultsFile file = assemble_results(cfg, schema, recs, p.threads, elapsed_s, resumed);
  if (sharded(opt)) make_shard_file(file, p.selected, file.shape, opt.shard_index, opt.shard_count);
  try {
    write_results_atomically(p.out, file);
  } catch (const std::exception& e) {
    throw OutputError("cannot write the results file: " + std::string(e.what()) + ". " + p.out +
                      " was not written (no partial file is left); " +
                      (file_exists(p.jpath) ? "all " + std::to_string(recs.size()) + " points are kept in " +
                                                  p.jpath + ": run again with --resume to write " + p.out +
                                                  " once this is fixed"
                                            : "the journal " + p.jpath + " is gone too (output directory removed?)"));
  }
  if (::unlink(p.jpath.c_str()) != 0)
    log << "roasweep: warning: cannot remove " << p.jpath << ": " << std::strerror(errno) << "\n";
  sync_parent_dir(p.out);
  return recs;
}

int report(const SweepConfig& cfg, const RunOptions& opt, const RunPlan& p, const std::vector<JournalRecord>& recs,
           std::ostream& log) {
  std::size_t ok = 0;
  int all = 0;  // the union of the points' status bits
  for (const JournalRecord& r : recs) {
    const int s = static_cast<int>(r.number("status", kStatusError));
    ok += s == kStatusOk;
    all |= s;
  }
  if (!opt.quiet) {
    log << "roasweep: wrote " << p.out << ": " << recs.size() << " points";
    if (sharded(opt)) log << " (shard " << shard_text(opt) << " of " << cfg.points.size() << ")";
    log << ", " << ok << " ok";
    if (ok != recs.size()) log << ", " << recs.size() - ok << " with status flags (roasweep info " << p.out << ")";
    log << "\n";
  }
  return exit_status_for(all, opt.fail_on);
}

// The exit status the run that wrote the complete OUT ended with: 1 when a point carries a
// status flag, else 0 (a --resume of a finished run answers as the run did).
int finished_status(const std::string& out) {
  ResultsFile f;
  try {
    f = read_results(out);
  } catch (const std::exception& e) {
    throw InputError(std::string("--resume: ") + e.what());
  }
  for (const ResultDataset& d : f.results)
    if (d.name == "status")
      for (double v : d.values)
        if (static_cast<int>(v) != kStatusOk) return 1;
  return 0;
}

}  // namespace

JournalRecord solve_sweep_point(const SweepConfig& cfg, const ResultSchema& schema, std::size_t index,
                                const DataSource& data, Integrator& integ, const System* system) {
  const SweepPoint& pt = cfg.points.at(index);
  SolveSettings st = cfg.settings;
  if (pt.fixed_tuning) {
    st.optimize = false;
    st.fixed_tuning = pt.tuning;
  }
  st.design_options.threads = 1;  // a designed point is one job: the sweep's threads run the points
  const auto t0 = std::chrono::steady_clock::now();
  try {
    std::shared_ptr<const System> own;
    if (!system) {
      own = cfg.spec->build(pt.params, data);
      system = own.get();
    }
    PointResult r = solve_any_point(*cfg.spec, *system, pt.params, data, st, integ);
    if (st.certify_cells) {  // the point's parameter cell (sweeps/run/cell.h), part of its time
      r.cell = sweep_cell(*system, pt.params, st, r);
      r.wall_s += r.cell->wall_s;
    }
    return record_of(schema, PointView{*cfg.spec, pt.params, st, r});
  } catch (const std::exception& e) {
    // The point is recorded as not evaluated; the sweep goes on.
    return error_record(schema, e.what(),
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
}

int run_sweep(const SweepConfig& cfg, const RunOptions& opt, std::ostream& log) {
  FileDataSource data;
  // Each point built once: here, and solved from that System below (a dry run solves
  // nothing; MPI workers build their points themselves).
  std::vector<std::shared_ptr<const System>> built;
  check_points_buildable(cfg, data, opt.dry_run || opt.distributor ? nullptr : &built);
  const ResultSchema schema = sweep_schema(cfg);
  const RunPlan p = plan_run(cfg, opt);
  // The whole run's work, refused above [simulation] max_simulations (each point's own
  // estimate was checked with the settings).
  const WorkEstimate work = estimate_work(cfg.settings, cfg.spec->tuning.has_value());
  const double total_simulations = work.per_point * static_cast<double>(p.selected.size());
  if (total_simulations > cfg.settings.max_simulations)
    throw InputError(cfg.path + ": " + std::to_string(p.selected.size()) + " points x " +
                     simulations_text(work.per_point) + " = " + simulations_text(total_simulations) +
                     ", above [simulation] max_simulations = " + fmt_num(cfg.settings.max_simulations) +
                     "; raise it to run this sweep");
  std::vector<InputFile> inputs{{"the config file being read", cfg.path}};
  for (const std::string& f : data.paths()) inputs.push_back({"a data file the run reads", f});
  check_output_path(p.out, inputs, p.from);
  check_output_path(p.jpath, inputs, p.from);
  const RunLock lock(p.out, p.from);
  JournalState st = prepare_journal(p.out, p.from, p.header, cfg.points.size(), opt.resume, opt.force,
                                    opt.dry_run, log);
  if (st.complete) return finished_status(p.out);
  if (opt.dry_run) {
    if (!opt.quiet)
      log << "roasweep: " << cfg.path << ": valid; " << cfg.points.size() << " points"
          << (st.kept.empty() ? "" : " (" + std::to_string(st.kept.size()) + " in the journal)") << ", "
          << simulations_text(total_simulations) << " -> " << p.out
          << " (dry run: nothing simulated, nothing written)\n";
    return 0;
  }
  remove_stale_partials(p.out, log, opt.quiet);
  std::unique_ptr<JournalWriter> journal;
  try {
    journal = std::make_unique<JournalWriter>(p.jpath, p.header, st.resuming ? &st.kept : nullptr);
  } catch (const std::exception& e) {
    throw InputError("cannot write output " + p.out + ": " + e.what());
  }
  std::size_t resumed = 0;
  for (std::size_t i : p.selected) resumed += st.results[i].has_value();
  log_start(cfg, opt, p, resumed, log);
  Progress progress(log, p.selected.size(), resumed, !opt.quiet, ::isatty(STDERR_FILENO) == 1, opt.progress_every_s);
  compute_points(cfg, schema, opt, p, data, *journal, st, progress, std::move(built));
  std::size_t done = 0;
  for (std::size_t i : p.selected) done += st.results[i].has_value();
  progress.finish();
  if (g_signal && done < p.selected.size()) {
    const char* name = g_signal == SIGINT ? "SIGINT" : g_signal == SIGTERM ? "SIGTERM" : "a signal";
    log << "roasweep: interrupted by " << name << ": " << done << " of " << p.selected.size()
        << " points done and journaled in " << p.jpath << "; " << p.out
        << " not written. Run again with --resume to complete it.\n";
    return 128 + static_cast<int>(g_signal);  // 130 SIGINT, 143 SIGTERM
  }
  journal.reset();
  const auto recs = write_output(cfg, schema, opt, p, st, progress.elapsed_s(), resumed, log);
  return report(cfg, opt, p, recs, log);
}

}  // namespace roasweep
