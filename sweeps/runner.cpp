#include "sweeps/runner.h"

#include <dirent.h>
#include <omp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>

#include "engine/error.h"
#include "engine/scheduler.h"
#include "outputs/journal.h"
#include "outputs/merge.h"
#include "outputs/results_file.h"
#include "sweeps/data_files.h"
#include "sweeps/progress.h"
#include "sweeps/version.h"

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

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

std::string parent_dir(const std::string& p) {
  const auto slash = p.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : p.substr(0, slash);
}

std::string base_name(const std::string& p) {
  const auto slash = p.find_last_of('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

// Removes what an interrupted final write can leave beside OUT: "OUT.tmp-PID" files of
// processes that no longer exist (kill -9 during write_results_atomically) and a
// "OUT.journal.rewrite" (kill -9 while a resume rewrote the journal). Neither is ever
// presented as a result; the journal is the state.
void remove_stale_partials(const std::string& out, const std::string& jpath, std::ostream& log,
                           bool quiet) {
  const std::string dir = parent_dir(out);
  const std::string prefix = base_name(out) + ".tmp-";
  std::vector<std::string> stale;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string digits = name.substr(prefix.size());
      if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
      const long pid = std::stol(digits);
      if (pid == static_cast<long>(::getpid())) continue;
      if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) == 0) continue;  // still running
      if (pid > 0 && errno == EPERM) continue;  // exists, another user's
      stale.push_back((dir == "." && out.find('/') == std::string::npos ? "" : dir + "/") + name);
    }
    ::closedir(d);
  }
  if (file_exists(jpath + ".rewrite")) stale.push_back(jpath + ".rewrite");
  for (const std::string& f : stale)
    if (::unlink(f.c_str()) == 0 && !quiet)
      log << "roasweep: removed " << f << " (partial file left by an interrupted write)\n";
}

std::string fingerprint(const SweepConfig& cfg) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x",
                static_cast<unsigned>(crc32(cfg.text + '\0' + cfg.spec->name + '\0' + kVersion +
                                            '\0' + kGitCommit)));
  return b;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::string host_name() {
  char b[256] = {0};
  if (::gethostname(b, sizeof b - 1) != 0) return "unknown";
  return b;
}

double tri(const std::optional<bool>& b) { return b ? (*b ? 1.0 : 0.0) : -1.0; }

// One point's result as a journal record (SI units throughout).
JournalRecord to_record(const PointResult& r) {
  JournalRecord j;
  auto& n = j.numbers;
  n["x_L"] = r.roa.low.boundary;
  n["x_H"] = r.roa.high.boundary;
  n["P"] = r.roa.payoff();
  n["beta"] = r.tunable ? r.tuning : NAN;
  n["settling_time"] = r.settling_s;
  n["settling_feasible"] = r.feasible ? 1 : 0;
  n["x_L_interval"] = tri(r.roa.low.interval);
  n["x_H_interval"] = tri(r.roa.high.interval);
  n["status"] = r.status;
  n["simulations"] = static_cast<double>(r.counts.total());
  for (int i = 0; i < kNumOutcomes; ++i)
    n["count_" + std::string(outcome_name(static_cast<Outcome>(i)))] = static_cast<double>(r.counts.n[i]);
  n["wall_time"] = r.wall_s;
  n["paper_x_L"] = r.paper ? r.paper->x_L : NAN;
  n["paper_x_H"] = r.paper ? r.paper->x_H : NAN;
  for (std::size_t i = 0; i < r.derived.size(); ++i) {
    const Quantity& q = r.derived[i];
    n["derived." + q.name] = q.value;
    j.texts["derived_units." + q.name] = q.unit;
    j.texts["derived_help." + q.name] = q.help;
    n["derived_order." + q.name] = static_cast<double>(i);
  }
  j.texts["message"] = !r.error.empty() ? r.error : r.solver_message;
  return j;
}

JournalRecord error_record(const std::string& message, double wall_s) {
  PointResult r;
  r.status = kStatusError;
  r.error = message;
  r.roa.low.boundary = r.roa.high.boundary = NAN;
  r.settling_s = NAN;
  r.feasible = false;
  r.wall_s = wall_s;
  JournalRecord j = to_record(r);
  j.numbers["beta"] = NAN;
  return j;
}

struct QuantityDef {
  const char* key;
  const char* units;
  h5::DType type;
  const char* description;
};

// The per-point result datasets, in file order.
std::vector<QuantityDef> result_quantities() {
  std::vector<QuantityDef> q = {
      {"x_L", "m", h5::DType::f64, "ROA' lower side: the loop converges from every displacement in [-x_L, 0] (to within tol)"},
      {"x_H", "m", h5::DType::f64, "ROA' upper side: the loop converges from every displacement in [0, x_H] (to within tol)"},
      {"P", "m", h5::DType::f64, "payoff P = min(x_L, x_H), maximised over beta when optimised"},
      {"beta", "1", h5::DType::f64, "controller tuning parameter beta used (optimised beta* or the fixed value); NaN: model has none"},
      {"settling_time", "s", h5::DType::f64, "settling time at beta (2 % of the initial norm, from settling_x0); inf: did not settle"},
      {"settling_feasible", "", h5::DType::i8, "1 if the settling-time constraint T <= T_s was met, else 0"},
      {"x_L_interval", "", h5::DType::i8, "1 converging set along the negative line is an interval, 0 it is not, -1 not checked"},
      {"x_H_interval", "", h5::DType::i8, "1 converging set along the positive line is an interval, 0 it is not, -1 not checked"},
      {"status", "", h5::DType::i32, "status bits of the point, 0 = ok (see attribute bits)"},
      {"simulations", "", h5::DType::i64, "number of simulations run for the point (all outcomes)"},
  };
  static std::vector<std::string> names;  // keeps the c_str()s alive
  static std::vector<std::string> descs;
  if (names.empty())
    for (int i = 0; i < kNumOutcomes; ++i) {
      names.push_back("count_" + std::string(outcome_name(static_cast<Outcome>(i))));
      descs.push_back("number of simulations of the point that ended " +
                      std::string(outcome_name(static_cast<Outcome>(i))));
    }
  for (int i = 0; i < kNumOutcomes; ++i)
    q.push_back({names[static_cast<std::size_t>(i)].c_str(), "", h5::DType::i64, descs[static_cast<std::size_t>(i)].c_str()});
  q.push_back({"wall_time", "s", h5::DType::f64, "wall-clock time spent on the point (a measurement: differs between runs)"});
  q.push_back({"paper_x_L", "m", h5::DType::f64, "x_L quoted by the model's source paper for this point; NaN if none"});
  q.push_back({"paper_x_H", "m", h5::DType::f64, "x_H quoted by the model's source paper for this point; NaN if none"});
  return q;
}

ResultsFile assemble(const SweepConfig& cfg, const std::vector<JournalRecord>& recs, int threads,
                     double elapsed_s, std::size_t resumed) {
  ResultsFile f;
  const std::size_t n = recs.size();
  for (std::size_t s : cfg.shape) f.shape.push_back(static_cast<hsize_t>(s));
  std::size_t ok = 0;
  for (const JournalRecord& r : recs) ok += r.number("status", -1) == 0;
  std::string axis_names;
  for (const SweepAxis& a : cfg.axes) axis_names += (axis_names.empty() ? "" : ",") + a.name;
  f.root = {
      ResultAttr::txt("format", kResultsFormat),
      ResultAttr::integer("format_version", kResultsFormatVersion),
      ResultAttr::txt("program", "roasweep"),
      ResultAttr::txt("program_version", kVersion),
      ResultAttr::txt("git_commit", kGitCommit),
      ResultAttr::txt("date_utc", utc_now()),
      ResultAttr::txt("host", host_name()),
      ResultAttr::integer("threads", threads),
      ResultAttr::real("elapsed_s", elapsed_s),
      ResultAttr::integer("resumed_points", static_cast<long>(resumed)),
      ResultAttr::txt("config", cfg.text),
      ResultAttr::txt("config_path", cfg.path),
      ResultAttr::txt("model", cfg.spec->name),
      ResultAttr::txt("model_source", cfg.spec->source),
      ResultAttr::txt("mode", cfg.mode_name()),
      ResultAttr::txt("axes", axis_names),
      ResultAttr::integer("points", static_cast<long>(n)),
      ResultAttr::integer("points_ok", static_cast<long>(ok)),
      ResultAttr::real("roa_tol_m", cfg.settings.roa.tol),
      ResultAttr::txt("beta_mode", cfg.settings.optimize ? "optimize" : "fixed"),
  };
  for (const SweepAxis& a : cfg.axes) {
    ResultDataset d;
    d.name = a.name;
    d.units = a.si_unit;
    d.description = a.description;
    if (a.is_text) {
      d.type = h5::DType::str;
      d.texts = a.texts;
    } else {
      d.values = a.si;
    }
    d.attrs.push_back(ResultAttr::txt("config_key", a.key));
    d.attrs.push_back(ResultAttr::txt("spacing", a.spacing));
    if (a.param && !a.is_text) {
      d.attrs.push_back(ResultAttr::txt("config_unit", a.param->unit.empty() ? "1" : a.param->unit));
      d.attrs.push_back(ResultAttr::real("config_per_si", 1.0 / a.param->si_per_unit));
    }
    f.axes.push_back(std::move(d));
  }
  for (const QuantityDef& q : result_quantities()) {
    ResultDataset d;
    d.name = q.key;
    d.units = q.units;
    d.description = q.description;
    d.type = q.type;
    d.values.resize(n);
    for (std::size_t i = 0; i < n; ++i) d.values[i] = recs[i].number(q.key, NAN);
    if (d.name == "status")
      d.attrs.push_back(ResultAttr::txt(
          "bits", "1 settling_infeasible, 2 not_interval, 4 scan_limit (boundary is a lower bound), "
                  "8 solver_failure, 16 error (point not evaluated; see message)"));
    f.results.push_back(std::move(d));
  }
  {
    ResultDataset d;
    d.name = "message";
    d.type = h5::DType::str;
    d.description = "error of the point, or the first solver failure's message; empty if none";
    d.texts.resize(n);
    for (std::size_t i = 0; i < n; ++i) d.texts[i] = recs[i].text("message");
    f.results.push_back(std::move(d));
  }
  // Derived quantities: the union over points, in the model's order.
  std::map<double, std::string> order;
  std::map<std::string, std::pair<std::string, std::string>> meta;
  for (const JournalRecord& r : recs)
    for (const auto& [k, v] : r.numbers)
      if (k.rfind("derived_order.", 0) == 0) {
        const std::string name = k.substr(14);
        if (meta.count(name)) continue;
        order.emplace(v + 1e-3 * static_cast<double>(meta.size()), name);
        meta[name] = {r.text("derived_units." + name), r.text("derived_help." + name)};
      }
  for (const auto& [o, name] : order) {
    ResultDataset d;
    d.name = name;
    d.units = meta[name].first.empty() ? "1" : meta[name].first;
    d.description = meta[name].second;
    d.values.resize(n);
    for (std::size_t i = 0; i < n; ++i) d.values[i] = recs[i].number("derived." + name, NAN);
    f.derived.push_back(std::move(d));
  }
  for (const ParamSpec& p : cfg.spec->params) {
    if (!cfg.base.has(p.name)) continue;
    if (p.kind == ParamSpec::Kind::text) {
      f.model.push_back(ResultAttr::txt(p.name, cfg.base.text(p.name)));
    } else {
      f.model.push_back(ResultAttr::real(p.name, cfg.base.number(p.name)));
      f.model.push_back(ResultAttr::txt(p.name + "_units", p.si_unit.empty() ? "1" : p.si_unit));
    }
  }
  f.model.push_back(ResultAttr::txt("swept", axis_names));
  return f;
}

// ---- sharding (--shard I/N; outputs/merge.h) ---------------------------------------------

bool sharded(const RunOptions& opt) { return opt.shard_count > 0; }

std::string shard_text(const RunOptions& opt) {
  return std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count);
}

// The points this run computes: all, or the shard's slice.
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
    throw InputError("--shard " + shard_text(opt) + ": " + cfg.path + " has only " +
                     std::to_string(n) + " points; use at most " + std::to_string(n) + " shards");
  return shard_points(n, opt.shard_index, opt.shard_count);
}

}  // namespace

std::string journal_path(const std::string& output) { return output + ".journal"; }

JournalRecord solve_sweep_point(const SweepConfig& cfg, std::size_t index, const DataSource& data,
                                Integrator& integ) {
  const SweepPoint& pt = cfg.points.at(index);
  SolveSettings st = cfg.settings;
  if (pt.fixed_tuning) {
    st.optimize = false;
    st.fixed_tuning = pt.tuning;
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    return to_record(solve_point(*cfg.spec, pt.params, data, st, integ));
  } catch (const std::exception& e) {
    // The point is recorded as not evaluated; the sweep goes on.
    return error_record(e.what(), std::chrono::duration<double>(
                                      std::chrono::steady_clock::now() - t0).count());
  }
}

int run_sweep(const SweepConfig& cfg, const RunOptions& opt, std::ostream& log) {
  FileDataSource data;
  check_points_buildable(cfg, data);

  const std::string out = opt.output.empty() ? cfg.output : opt.output;
  // Output problems name where the path came from: the config line, or -o.
  const std::string from = opt.output.empty()
                               ? cfg.path + ":" + std::to_string(cfg.output_line) + ": [output] path: "
                               : "-o: ";
  const std::string jpath = journal_path(out);
  const std::string dir = parent_dir(out);
  struct stat dst {};
  if (::stat(dir.c_str(), &dst) != 0 || !S_ISDIR(dst.st_mode))
    throw InputError(from + "output " + out + ": directory '" + dir + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(from + "output " + out + ": directory '" + dir + "' is not writable (" +
                     std::strerror(errno) + ")");
  struct stat ost {};
  if (::stat(out.c_str(), &ost) == 0 && S_ISDIR(ost.st_mode))
    throw InputError(from + "output " + out + " is a directory");
  const bool out_exists = file_exists(out);
  const bool journal_exists = file_exists(jpath);

  const std::size_t n = cfg.points.size();
  const std::vector<std::size_t> selected = selected_points(cfg, opt);
  JournalRecord header;
  // A shard's journal resumes only the same shard.
  header.texts["fingerprint"] = fingerprint(cfg) + (sharded(opt) ? " shard " + shard_text(opt) : "");
  header.texts["config_path"] = cfg.path;
  header.texts["program_version"] = std::string(kVersion) + " (" + kGitCommit + ")";
  header.numbers["points"] = static_cast<double>(n);

  std::vector<std::optional<JournalRecord>> results(n);
  std::vector<JournalPoint> kept;
  if (opt.resume && !opt.force) {
    if (!journal_exists) {
      if (out_exists) {
        log << "roasweep: nothing to resume: " << out << " is complete (no journal " << jpath << ")\n";
        return 0;
      }
      throw InputError("--resume: no journal " + jpath + " to resume (run without --resume)");
    }
    JournalContents jc;
    try {
      jc = read_journal(jpath);
    } catch (const std::exception& e) {
      throw InputError(std::string("--resume: ") + e.what());
    }
    // A kill between creating the journal and completing its header line leaves a journal
    // with no complete record at all: nothing was finished, so the run starts over.
    const bool nothing_recorded = !jc.has_header && jc.points.empty() && jc.dropped <= 1 &&
                                  (jc.dropped == 0 || jc.truncated_tail);
    if (!jc.has_header && !nothing_recorded)
      throw InputError("--resume: " + jpath + " has no valid header; use --force to start over");
    if (nothing_recorded) {
      log << "roasweep: " << jpath << " holds no complete record (interrupted as it was "
          << "created); starting the run from the beginning\n";
      jc.header = header;
      jc.dropped = 0;
    }
    if (nothing_recorded && !opt.dry_run && ::unlink(jpath.c_str()) != 0)
      throw InputError("cannot remove the empty journal " + jpath + ": " + std::strerror(errno));
    if (!nothing_recorded &&
        (jc.header.text("fingerprint") != header.texts["fingerprint"] ||
         jc.header.number("points", -1) != static_cast<double>(n)))
      throw InputError("--resume: " + jpath + " was written for a different config or program (" +
                       jc.header.text("config_path") + ", roasweep " +
                       jc.header.text("program_version") + "); use --force to start over");
    for (JournalPoint& p : jc.points) {
      if (p.index >= n) continue;
      results[p.index] = p.data;
      kept.push_back(std::move(p));
    }
    if (jc.dropped)
      log << "roasweep: " << jpath << ": " << jc.dropped << " incomplete or corrupt record"
          << (jc.dropped == 1 ? "" : "s") << (jc.truncated_tail ? " (truncated last record)" : "")
          << " dropped; those points are redone\n";
  } else {
    if (out_exists && !opt.force)
      throw InputError(from + "output " + out + " exists; use --force to overwrite it");
    if (journal_exists && !opt.force)
      throw InputError(from + "output " + out + ": the journal " + jpath +
                       " of an interrupted run exists; use --resume to complete it or --force "
                       "to start over");
    if (journal_exists && ::unlink(jpath.c_str()) != 0)
      throw InputError("cannot remove the old journal " + jpath + ": " + std::strerror(errno));
  }

  if (opt.dry_run) {
    if (!opt.quiet)
      log << "roasweep: " << cfg.path << ": valid; " << n << " points" << (kept.empty() ? "" : " (")
          << (kept.empty() ? "" : std::to_string(kept.size()) + " in the journal)") << " -> " << out
          << " (dry run: nothing simulated, nothing written)\n";
    return 0;
  }
  remove_stale_partials(out, jpath, log, opt.quiet);

  std::unique_ptr<JournalWriter> journal;
  try {
    journal = std::make_unique<JournalWriter>(jpath, header, opt.resume && !opt.force ? &kept : nullptr);
  } catch (const std::exception& e) {
    throw InputError(std::string("cannot write output ") + out + ": " + e.what());
  }

  std::vector<std::size_t> todo;
  for (std::size_t i : selected)
    if (!results[i]) todo.push_back(i);
  const std::size_t resumed = selected.size() - todo.size();
  const int threads = opt.distributor ? opt.distributor->workers()
                      : opt.threads > 0 ? opt.threads : omp_get_max_threads();
  if (!opt.quiet) {
    log << "roasweep: " << cfg.path << ": " << n << " points (" << cfg.mode_name();
    for (std::size_t k = 0; k < cfg.axes.size(); ++k)
      log << (k ? " x " : " ") << cfg.axes[k].key << "[" << cfg.axes[k].size() << "]";
    log << ")";
    if (sharded(opt)) log << ", shard " << shard_text(opt) << ": " << selected.size() << " of them";
    log << " on " << threads << (opt.distributor ? " MPI worker rank" : " thread") << (threads == 1 ? "" : "s");
    if (resumed) log << "; " << resumed << " already done (resumed)";
    log << "\n";
  }

  Progress progress(log, selected.size(), resumed, !opt.quiet, ::isatty(STDERR_FILENO) == 1, opt.progress_every_s);
  {
    SignalGuard guard;
    auto job = [&](std::size_t k, Integrator& integ) {
      return solve_sweep_point(cfg, todo[k], data, integ);
    };
    std::size_t journaled = resumed;  // complete records in the journal
    auto done_job = [&](std::size_t k, JournalRecord rec) {
      const std::size_t i = todo[k];
      journal->append(JournalPoint{i, rec});  // throws on a write failure: the run stops
      journal->check_in_place();              // throws if the directory was removed/replaced
      ++journaled;
      progress.point_done(static_cast<long>(rec.number("simulations", 0)));
      results[i] = std::move(rec);
    };
    try {
      if (opt.distributor)
        opt.distributor->run(todo, done_job, [] { return g_signal != 0; });
      else
        run_jobs(todo.size(), threads, job, done_job, [] { return g_signal != 0; });
    } catch (const std::exception& e) {
      progress.finish();
      throw OutputError("journal write failed, run stopped: " + std::string(e.what()) + ". " +
                        std::to_string(journaled) + " of " + std::to_string(n) +
                        " points were finished and journaled before; " + out +
                        " was not written. Free space / restore the directory, then run again "
                        "with --resume");
    }
  }
  std::size_t done = 0;
  for (std::size_t i : selected) done += results[i].has_value();
  if (g_signal && done < selected.size()) {
    progress.finish();
    const char* name = g_signal == SIGINT ? "SIGINT" : g_signal == SIGTERM ? "SIGTERM" : "a signal";
    log << "roasweep: interrupted by " << name << ": " << done << " of " << selected.size()
        << " points done and journaled in " << jpath << "; " << out
        << " not written. Run again with --resume to complete it.\n";
    return 128 + static_cast<int>(g_signal);  // 130 SIGINT, 143 SIGTERM
  }
  progress.finish();
  journal.reset();

  std::vector<JournalRecord> recs;
  for (std::size_t i : selected) recs.push_back(std::move(*results[i]));
  ResultsFile file = assemble(cfg, recs, threads, progress.elapsed_s(), resumed);
  if (sharded(opt)) make_shard_file(file, selected, file.shape, opt.shard_index, opt.shard_count);
  try {
    write_results_atomically(out, file);
  } catch (const std::exception& e) {
    throw OutputError("cannot write the results file: " + std::string(e.what()) + ". " + out +
                      " was not written (no partial file is left); " +
                      (file_exists(jpath) ? "all " + std::to_string(recs.size()) + " points are kept in " +
                                                jpath + ": run again with --resume to write " +
                                                out + " once this is fixed"
                                          : "the journal " + jpath +
                                                " is gone too (output directory removed?)"));
  }
  if (::unlink(jpath.c_str()) != 0)
    log << "roasweep: warning: cannot remove " << jpath << ": " << std::strerror(errno) << "\n";
  sync_parent_dir(out);

  std::size_t ok = 0, failed = 0;
  for (const JournalRecord& r : recs) {
    const int s = static_cast<int>(r.number("status", kStatusError));
    ok += s == 0;
    failed += (s & (kStatusSolverFailure | kStatusError)) != 0;
  }
  if (!opt.quiet) {
    log << "roasweep: wrote " << out << ": " << recs.size() << " points";
    if (sharded(opt)) log << " (shard " << shard_text(opt) << " of " << n << ")";
    log << ", " << ok << " ok";
    if (ok != recs.size()) log << ", " << recs.size() - ok << " with status bits (see /results/status)";
    log << "\n";
  }
  return failed ? 1 : 0;
}

}  // namespace roasweep
