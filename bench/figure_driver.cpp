// A figure sweep (e.g. sweeps/configs/fig5.toml: 200 points, β optimised) through the
// engine API, without the runner's file output (its journal emulated with --journal), for
// before/after measurements
// of the engine's levers in one run (bench/README.md):
//
//   roasweep_figure CONFIG.toml [--variants A,B,...] [--threads T1,T2,...] [--rounds R]
//                   [--points N] [--costs FILE] [--journal FILE]
//
// A variant is a '+'-joined list of switches over the config's settings:
//   base      the config's settings (today's defaults)
//   adams     non-stiff loops on CVODE Adams (the path before the DOPRI5 lever)
//   classic   the β search before the search lever (TuningOptions::search = classic)
//   fileorder the scheduler's plain index order (before the schedule lever)
//   blockingdone  the journal write on the worker, serialised (the scheduler's done() in a
//             critical section, before the schedule lever); with --journal FILE only
//   nocertify no certified start of the scans (RoaOptions::certify off, before the
//             certified-start lever)
//   warmK     warm starts (TuningWarmStart): every K-th value of the last axis solved cold,
//             the others from their nearest such anchor along it (two passes)
// e.g. --variants adams+classic+fileorder,base. Each variant runs with every thread count
// of --threads, alternating (R rounds), with the scheduler of the sweep runner
// (engine/scheduler.h run_jobs, one Integrator per thread). Printed: wall time, simulations
// (total and per point), the CPU time of each thread, whether the results depend on the
// thread count, and, against the first variant, max |Δ| of x_L, x_H and P (and how far β*
// moved). --costs FILE writes each point's CPU time, simulations and results to FILE.VARIANT
// (first round) for schedule studies; --points N keeps the first N points; --journal FILE
// appends and fdatasyncs a record per point to FILE, as the sweep runner's journal does.
#include <fcntl.h>
#include <omp.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "engine/scheduler.h"
#include "sweeps/schema/config.h"
#include "bench/common.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/point.h"

using namespace roasweep;
using bench::loadavg1;
using bench::thread_cpu_s;

namespace {

struct PointOut {
  double beta = 0, x_L = 0, x_H = 0, P = 0, cpu_s = 0;
  long sims = 0;
  long final_sims = 0;  // of the final plain ROA' search at beta* (with the interval check)
  int status = 0;
  bool optimized = false;
};

struct Variant {
  std::string name;
  bool adams = false, classic = false, fileorder = false, blockingdone = false, nocertify = false;
  int warm = 0;  // warmK: warm starts from every K-th point along the last axis
};

// The runner's journal, emulated: one ~300-byte record appended and fdatasync'd per point
// (outputs/journal.cpp does the same in the scheduler's done()).
class Journal {
 public:
  explicit Journal(const std::string& path) : fd_(path.empty() ? -1 : ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644)) {}
  ~Journal() {
    if (fd_ >= 0) ::close(fd_);
  }
  void append(std::size_t i) {
    if (fd_ < 0) return;
    char rec[320];
    std::memset(rec, 'x', sizeof rec);
    std::snprintf(rec, 32, "%zu ", i);
    rec[sizeof rec - 1] = '\n';
    if (::write(fd_, rec, sizeof rec) < 0 || ::fdatasync(fd_) != 0) std::perror("journal");
  }

 private:
  int fd_;
};

struct Run {
  double wall_s = 0;
  std::vector<PointOut> pts;
  std::vector<double> thread_cpu;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::size_t i = 0;
  while (i <= s.size()) {
    std::size_t j = s.find(sep, i);
    if (j == std::string::npos) j = s.size();
    if (j > i) v.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return v;
}

// What the sweep runner would pass to cost_order: the engine's per-simulation cost hint of
// the point's loop at its default tuning (no simulation).
double point_cost_estimate(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                           const SolveSettings& st) {
  const auto system = spec.build(params, data);
  const auto& tspec = spec.tuning;
  const auto loop = system->close(tspec ? tspec->default_fixed : 0.0);
  return Integrator::cost_hint(*loop, st.integ);
}

Run run_variant(const SweepConfig& cfg, std::size_t npts, const DataSource& data, const Variant& v,
                int threads, const std::string& journal_path) {
  Journal journal(journal_path);
  std::mutex journal_mu;
  SolveSettings st = cfg.settings;
  if (v.adams) st.integ.nonstiff_method = Method::adams;
  if (v.classic) st.tuning.search = TuningSearch::classic;
  if (v.nocertify) st.roa.certify = false;
  Run run;
  run.pts.resize(npts);
  run.thread_cpu.assign(threads, 0.0);
  std::vector<double> cost(npts, 1.0);
  // The schedule's cost estimate (engine/scheduler.h): from the loop's stiffness and the
  // β search, known before any simulation.
  JobOrder order;
  if (!v.fileorder) order = cost_order(npts, [&](std::size_t i) {
    return point_cost_estimate(*cfg.spec, cfg.points[i].params, data, st);
  });
  // Warm starts (variant warmK): pass 1 solves the anchors (every K-th value of the last,
  // fastest axis) cold, pass 2 every other point from its nearest anchor along that axis
  // (ties: the lower one). Which anchor a point uses depends only on its coordinates.
  std::vector<std::size_t> pass1, pass2;
  std::vector<std::size_t> anchor(npts, 0);
  for (std::size_t i = 0; i < npts; ++i) {
    const SweepPoint& pt = cfg.points[i];
    const std::size_t c = pt.coords.empty() ? i : pt.coords.back();
    const std::size_t size = cfg.axes.empty() ? npts : cfg.axes.back().size();
    if (v.warm <= 0 || c % v.warm == 0) {
      pass1.push_back(i);
      continue;
    }
    std::size_t a = (c / v.warm) * v.warm;
    if (c - a > static_cast<std::size_t>(v.warm) / 2 && a + v.warm < size) a += v.warm;
    anchor[i] = i - c + a;
    pass2.push_back(i);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> cpu0(threads, -1.0);
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<std::size_t>& todo = pass == 0 ? pass1 : pass2;
    JobOrder sub;
    if (!v.fileorder) {
      for (std::size_t k : order)
        if (std::binary_search(todo.begin(), todo.end(), k)) sub.push_back(k);
    }
    // Positions in `todo` in the cost order.
    JobOrder pos;
    for (std::size_t k : sub) pos.push_back(static_cast<std::size_t>(
        std::lower_bound(todo.begin(), todo.end(), k) - todo.begin()));
    run_jobs(
        todo.size(), threads,
        [&](std::size_t j, Integrator& integ) {
          const std::size_t i = todo[j];
          const int tid = omp_get_thread_num();
          if (cpu0[tid] < 0) cpu0[tid] = thread_cpu_s();
          const double c0 = thread_cpu_s();
          SolveSettings s = st;
          const SweepPoint& pt = cfg.points[i];
          if (pt.fixed_tuning) {
            s.optimize = false;
            s.fixed_tuning = pt.tuning;
          }
          PointOut o;
          if (pass == 1) {
            const PointOut& an = run.pts[anchor[i]];
            const TuningWarmStart warm{an.beta, an.x_L, an.x_H};
            const auto system = cfg.spec->build(pt.params, data);
            const LoopFactory make = [&](double th) { return system->close(th); };
            const TuningResult tr = optimize_tuning(make, integ, s.integ, s.roa, s.tuning, &warm);
            o = {tr.theta, tr.roa.low.boundary, tr.roa.high.boundary, tr.roa.payoff(),
                 thread_cpu_s() - c0, tr.counts.total(), tr.roa.counts.total(), 0, true};
          } else {
            const PointResult pr = solve_point(*cfg.spec, pt.params, data, s, integ);
            o = {pr.tuning, pr.roa.low.boundary, pr.roa.high.boundary, pr.roa.payoff(),
                 thread_cpu_s() - c0, pr.counts.total(), pr.roa.counts.total(), pr.status,
                 pr.optimized};
          }
          if (v.blockingdone) {
            // Blocking done(): done() inside a critical section on the worker
            // that ran the job, so a worker waits while another one journals.
            std::lock_guard<std::mutex> lock(journal_mu);
            journal.append(i);
          }
          run.thread_cpu[tid] = thread_cpu_s() - cpu0[tid];
          return o;
        },
        [&](std::size_t j, PointOut o) {
          if (!v.blockingdone) journal.append(todo[j]);
          run.pts[todo[j]] = o;
        },
        [] { return false; }, v.fileorder ? nullptr : &pos);
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

bool same_results(const Run& a, const Run& b) {
  for (std::size_t i = 0; i < a.pts.size(); ++i) {
    const PointOut &p = a.pts[i], &q = b.pts[i];
    if (p.beta != q.beta || p.x_L != q.x_L || p.x_H != q.x_H || p.sims != q.sims || p.status != q.status)
      return false;
  }
  return true;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CONFIG.toml [--variants A,B] [--threads 1,2] [--rounds R] "
                         "[--points N] [--costs FILE] [--journal FILE]\n", argv[0]);
    return 2;
  }
  std::vector<std::string> vnames = {"base"};
  std::vector<int> thread_counts = {2};
  int rounds = 1;
  std::size_t max_points = 0;
  std::string costs_path;
  long trace = -1;
  std::string journal_path;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--variants") vnames = split(next(), ',');
    else if (a == "--threads") {
      thread_counts.clear();
      for (const auto& t : split(next(), ',')) thread_counts.push_back(std::stoi(t));
    } else if (a == "--rounds") rounds = std::max(1, std::stoi(next()));
    else if (a == "--points") max_points = std::stoul(next());
    else if (a == "--costs") costs_path = next();
    else if (a == "--trace") trace = std::stol(next());
    else if (a == "--journal") journal_path = next();
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  std::vector<Variant> variants;
  for (const auto& n : vnames) {
    Variant v{n};
    for (const auto& s : split(n, '+')) {
      if (s == "adams") v.adams = true;
      else if (s == "classic") v.classic = true;
      else if (s == "fileorder") v.fileorder = true;
      else if (s == "blockingdone") v.blockingdone = true;
      else if (s == "nocertify") v.nocertify = true;
      else if (s.rfind("warm", 0) == 0 && s.size() > 4) v.warm = std::stoi(s.substr(4));
      else if (s != "base") {
        std::fprintf(stderr, "unknown variant switch %s\n", s.c_str());
        return 2;
      }
    }
    variants.push_back(v);
  }
  const SweepConfig cfg = load_config(argv[1]);
  if (trace >= 0) {  // the β search of one point, evaluation by evaluation, per variant
    FileDataSource data;
    const SweepPoint& pt = cfg.points.at(static_cast<std::size_t>(trace));
    std::printf("# point %ld: %s\n", trace, describe_point(cfg, pt).c_str());
    for (const Variant& v : variants) {
      SolveSettings st = cfg.settings;
      if (v.adams) st.integ.nonstiff_method = Method::adams;
      if (v.classic) st.tuning.search = TuningSearch::classic;
      if (v.nocertify) st.roa.certify = false;
      const auto system = cfg.spec->build(pt.params, data);
      LoopFactory make = [&](double th) { return system->close(th); };
      Integrator integ;
      const TuningResult tr = optimize_tuning(make, integ, st.integ, st.roa, st.tuning);
      std::printf("%s: beta* %.6g (log10 %.4f), x_L %.4f, x_H %.4f mm, %ld simulations (final %ld)\n",
                  v.name.c_str(), tr.theta, std::log10(tr.theta), tr.roa.low.boundary * 1e3, tr.roa.high.boundary * 1e3,
                  tr.counts.total(), tr.roa.counts.total() + 1);
      for (const auto& e : tr.evaluations)
        std::printf("  log10 theta %8.4f  T %.3f  %s  x_L %.4f  x_H %.4f  P %.4f  sims %ld\n",
                    std::log10(e.theta), e.settling_s,
                    e.excluded ? "excl" : e.feasible ? "ok  " : "inf ", e.x_L * 1e3,
                    e.x_H * 1e3, (e.payoff > 0 ? e.payoff : std::min(e.x_L, e.x_H)) * 1e3,
                    e.simulations);
    }
    return 0;
  }
  const std::size_t npts = max_points ? std::min(max_points, cfg.points.size()) : cfg.points.size();
  FileDataSource data;
  check_points_buildable(cfg, data);  // also loads the data files outside the timings
  std::printf("# %s: %zu points; %d round(s); machine: %d logical cores\n", argv[1], npts, rounds,
              omp_get_num_procs());

  std::map<std::pair<std::size_t, int>, std::vector<double>> walls;
  std::vector<Run> first(variants.size());
  bool thread_independent = true;
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t vi = 0; vi < variants.size(); ++vi) {
      for (int th : thread_counts) {
        const Run run = run_variant(cfg, npts, data, variants[vi], th, journal_path);
        long sims = 0, opt_pts = 0, opt_sims = 0, final_sims = 0;
        for (const auto& p : run.pts) {
          sims += p.sims;
          final_sims += p.final_sims;
          if (p.optimized) {
            ++opt_pts;
            opt_sims += p.sims;
          }
        }
        std::printf("round %d  %-28s %d thread(s): wall %7.3f s, %8ld simulations (%.1f per "
                    "beta-optimised point, %.1f of them in the final ROA' search), thread CPU",
                    r + 1, variants[vi].name.c_str(), th, run.wall_s, sims,
                    opt_pts ? static_cast<double>(opt_sims) / opt_pts : 0.0,
                    static_cast<double>(final_sims) / std::max<std::size_t>(1, run.pts.size()));
        for (double c : run.thread_cpu) std::printf(" %.3f", c);
        std::printf(" s, load %.2f\n", loadavg1());
        std::fflush(stdout);
        walls[{vi, th}].push_back(run.wall_s);
        if (first[vi].pts.empty()) {
          first[vi] = run;
        } else if (!same_results(first[vi], run)) {
          thread_independent = false;
          std::printf("  RESULTS DIFFER from the variant's first run\n");
        }
      }
    }
  }
  std::printf("\n%-30s", "variant");
  for (int th : thread_counts) std::printf(" %9s", (std::to_string(th) + " thr").c_str());
  if (thread_counts.size() == 2) std::printf(" %8s", "speedup");
  std::printf("  (median wall s)\n");
  for (std::size_t vi = 0; vi < variants.size(); ++vi) {
    std::printf("%-30s", variants[vi].name.c_str());
    for (int th : thread_counts) std::printf(" %9.3f", median(walls[{vi, th}]));
    if (thread_counts.size() == 2)
      std::printf(" %8.3f", median(walls[{vi, thread_counts[0]}]) / median(walls[{vi, thread_counts[1]}]));
    std::printf("\n");
  }
  for (std::size_t vi = 1; vi < variants.size(); ++vi) {
    double dl = 0, dh = 0, dp = 0, db = 0;
    long moved = 0, status_changed = 0;
    for (std::size_t i = 0; i < npts; ++i) {
      const PointOut &a = first[0].pts[i], &b = first[vi].pts[i];
      dl = std::max(dl, std::abs(a.x_L - b.x_L));
      dh = std::max(dh, std::abs(a.x_H - b.x_H));
      dp = std::max(dp, std::abs(a.P - b.P));
      if (a.beta != b.beta) {
        ++moved;
        db = std::max(db, std::abs(std::log10(b.beta / a.beta)));
      }
      status_changed += a.status != b.status;
    }
    std::printf("%s vs %s: max |dx_L| %.4f mm, max |dx_H| %.4f mm, max |dP| %.4f mm; beta* moved "
                "at %ld points (max %.3f decades); status changed at %ld points\n",
                variants[vi].name.c_str(), variants[0].name.c_str(), dl * 1e3, dh * 1e3, dp * 1e3,
                moved, db, status_changed);
  }
  std::printf("results independent of the thread count: %s\n", thread_independent ? "yes" : "NO");
  for (std::size_t vi = 0; vi < variants.size() && !costs_path.empty(); ++vi) {
    const std::string path = costs_path + "." + variants[vi].name;
    if (FILE* f = std::fopen(path.c_str(), "w")) {
      std::fprintf(f, "# index cpu_s simulations final_simulations beta x_L_mm x_H_mm status (%s)\n",
                   variants[vi].name.c_str());
      for (std::size_t i = 0; i < npts; ++i) {
        const PointOut& p = first[vi].pts[i];
        std::fprintf(f, "%zu %.6f %ld %ld %.6g %.6f %.6f %d\n", i, p.cpu_s, p.sims, p.final_sims,
                     p.beta, p.x_L * 1e3, p.x_H * 1e3, p.status);
      }
      std::fclose(f);
    }
  }
  return thread_independent ? 0 : 1;
}
