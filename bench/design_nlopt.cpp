// The compass design (engine/design.h) against NLopt's derivative-free algorithms on the
// same objective (docs/design.md, "Why not NLopt"): maximise P = min(x_L, x_H) of the
// designed controller over the same box, under the same settling constraint, from the
// same start (β*, q = 0), with the same budget of evaluations as the compass design took.
// One NLopt evaluation is one candidate of the compass search without the exclusion shortcut:
// the settling run, then (when T <= T_s) the inner ROA' (no certificate, no interval check).
// The objective handed to NLopt: P when feasible; -(T - T_s) x 1 mm/s when the settling run
// is too slow (a slope towards feasibility); -1 m when z has no controller. Every result is
// re-evaluated as `roa --gains` evaluates it (solve_point), so all rows compare the same P.
// With --dense N: a grid of N points per coordinate over the whole box instead, with the
// compass design of the same point beside it (how far the design is from a dense search).
// Usage: roasweep_design_nlopt [--dense N] [points...]  (points: medium:S_mm_per_s:T_s; default three)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlopt.hpp>
#include <string>
#include <vector>

#include "bench/common.h"
#include "engine/roa_search.h"
#include "sweeps/run/design_point.h"
#include "sweeps/schema/settings.h"

using namespace roasweep;
using Clock = std::chrono::steady_clock;

namespace {

struct Point {
  std::string medium;
  double slew_mm_s, settling_max_s;
};

struct Eval {
  const System* sys;
  const SolveSettings* st;
  Integrator* integ;
  IntegratorOptions classify;
  long calls = 0, sims = 0;
  double best = -INFINITY;
  std::vector<double> best_z;
};

double objective(unsigned n, const double* x, double*, void* data) {
  Eval& e = *static_cast<Eval*>(data);
  ++e.calls;
  const std::vector<double> z(x, x + n);
  std::shared_ptr<const ClosedLoop> loop;
  try {
    loop = e.sys->close_gains(e.sys->design_gains(z));
  } catch (const std::exception&) {
    return -1.0;
  }
  OutcomeCounts c;
  const double T = settling_time(*loop, *e.integ, e.st->integ, e.st->tuning.settling, &c);
  double f;
  if (!(T <= e.st->tuning.settling_max_s)) {
    f = std::isfinite(T) ? -(T - e.st->tuning.settling_max_s) * 1e-3 : -0.5;
  } else {
    const RoaResult r = find_roa(*loop, *e.integ, e.st->integ, design_inner_roa(e.st->roa));
    c += r.counts;
    f = r.payoff();
  }
  e.sims += c.total();
  if (f > e.best) {
    e.best = f;
    e.best_z = z;
  }
  return f;
}

double replay_P(const ModelSpec& spec, const Configured& conf, const std::vector<double>& gains, double& T) {
  SolveSettings s = conf.solve;
  s.gains = gains;
  Integrator integ;
  const PointResult p = solve_point(spec, conf.params, bench::data(), s, integ);
  T = p.settling_s;
  return p.feasible ? p.roa.payoff() : NAN;
}

void run(const Point& pt) {
  const ModelSpec& spec = find_model("pm_levitation");
  const Configured conf = configure_from_text(
      spec, {{"medium", pt.medium}, {"slew_rate", std::to_string(pt.slew_mm_s)},
             {"settling_max", std::to_string(pt.settling_max_s)}});
  DesignOptions d;
  d.threads = 1;
  auto t0 = Clock::now();
  const DesignReport r = design_point(spec, conf.params, bench::data(), conf.solve, d);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const long budget = static_cast<long>(r.search.evaluations.size());
  std::printf("%s, S = %g mm/s, T_s = %g s: beta* = %.4g, P(beta*) = %.4f mm\n", pt.medium.c_str(), pt.slew_mm_s,
              pt.settling_max_s, r.tuned.tuning, r.tuned.roa.payoff() * 1e3);
  std::printf("  %-28s P = %.4f mm  T = %.3f s  %5ld evaluations  %6ld simulations  %6.1f s  z = (", "compass (roasweep design)",
              r.design.roa.payoff() * 1e3, r.design.settling_s, budget, r.search.counts.total(), wall);
  for (std::size_t i = 0; i < r.search.z.size(); ++i) std::printf("%s%.3g", i ? ", " : "", r.search.z[i]);
  std::printf(")\n");
  const auto system = spec.build(conf.params, bench::data());
  struct Alg {
    nlopt::algorithm a;
    const char* name;
  };
  for (const Alg& alg : {Alg{nlopt::LN_BOBYQA, "NLopt LN_BOBYQA"}, Alg{nlopt::LN_COBYLA, "NLopt LN_COBYLA"},
                         Alg{nlopt::LN_SBPLX, "NLopt LN_SBPLX"}, Alg{nlopt::GN_DIRECT_L, "NLopt GN_DIRECT_L"}}) {
    Integrator integ;
    Eval e{system.get(), &conf.solve, &integ, {}};
    const std::size_t n = r.space.lo.size();
    nlopt::opt opt(alg.a, static_cast<unsigned>(n));
    opt.set_lower_bounds(r.space.lo);
    opt.set_upper_bounds(r.space.hi);
    opt.set_max_objective(objective, &e);
    opt.set_maxeval(static_cast<int>(budget));
    std::vector<double> step(n);
    for (std::size_t i = 0; i < n; ++i) step[i] = d.initial_step * (r.space.hi[i] - r.space.lo[i]);
    if (alg.a != nlopt::GN_DIRECT_L) opt.set_initial_step(step);
    opt.set_xtol_abs(d.min_step * (r.space.hi[0] - r.space.lo[0]));
    std::vector<double> z = r.space.start;
    double f = 0;
    t0 = Clock::now();
    std::string how;
    try {
      opt.optimize(z, f);
    } catch (const std::exception& ex) {
      how = std::string(" (stopped: ") + ex.what() + ")";
    }
    const double w = std::chrono::duration<double>(Clock::now() - t0).count();
    double T = NAN;
    const double P = e.best_z.empty() ? NAN : replay_P(spec, conf, system->design_gains(e.best_z), T);
    std::printf("  %-28s P = %.4f mm  T = %.3f s  %5ld evaluations  %6ld simulations  %6.1f s  z = (", alg.name,
                P * 1e3, T, e.calls, e.sims, w);
    for (std::size_t i = 0; i < e.best_z.size(); ++i) std::printf("%s%.3g", i ? ", " : "", e.best_z[i]);
    std::printf(")%s\n", how.c_str());
  }
}

// A dense grid of n points per coordinate over the whole box (n^dim evaluations of the same
// objective), against the compass design of the same point: how far the design is from it.
void dense(const Point& pt, int n) {
  const ModelSpec& spec = find_model("pm_levitation");
  const Configured conf = configure_from_text(
      spec, {{"medium", pt.medium}, {"slew_rate", std::to_string(pt.slew_mm_s)},
             {"settling_max", std::to_string(pt.settling_max_s)}});
  DesignOptions d;
  d.threads = 1;
  const DesignReport r = design_point(spec, conf.params, bench::data(), conf.solve, d);
  const auto system = spec.build(conf.params, bench::data());
  Integrator integ;
  Eval e{system.get(), &conf.solve, &integ, {}};
  const std::size_t dim = r.space.lo.size();
  long total = 1;
  for (std::size_t i = 0; i < dim; ++i) total *= n;
  const auto t0 = Clock::now();
  std::vector<double> z(dim);
  long feasible = 0;
  for (long k = 0; k < total; ++k) {
    long q = k;
    for (std::size_t i = 0; i < dim; ++i) {
      z[i] = r.space.lo[i] + (r.space.hi[i] - r.space.lo[i]) * static_cast<double>(q % n) / (n - 1);
      q /= n;
    }
    feasible += objective(static_cast<unsigned>(dim), z.data(), nullptr, &e) >= 0;
  }
  const double w = std::chrono::duration<double>(Clock::now() - t0).count();
  double T = NAN;
  const double P = replay_P(spec, conf, system->design_gains(e.best_z), T);
  std::printf("%s, S = %g mm/s, T_s = %g s: dense grid %d^%zu = %ld points (%ld feasible), %ld simulations, %.1f s\n",
              pt.medium.c_str(), pt.slew_mm_s, pt.settling_max_s, n, dim, total, feasible, e.sims, w);
  std::printf("  P(beta*) = %.4f mm; compass design P = %.4f mm (%zu candidates); dense grid best P = %.4f mm "
              "(T = %.3f s) at z = (", r.tuned.roa.payoff() * 1e3, r.design.roa.payoff() * 1e3,
              r.search.evaluations.size(), P * 1e3, T);
  for (std::size_t i = 0; i < dim; ++i) std::printf("%s%.3g", i ? ", " : "", e.best_z[i]);
  std::printf(")\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::vector<Point> pts;
  int dense_n = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--dense" && i + 1 < argc) {
      dense_n = std::stoi(argv[++i]);
      continue;
    }
    const auto c1 = a.find(':'), c2 = a.find(':', c1 + 1);
    if (c1 == std::string::npos || c2 == std::string::npos) {
      std::fprintf(stderr, "usage: %s [--dense N] [medium:S_mm_per_s:T_s ...]\n", argv[0]);
      return 2;
    }
    pts.push_back({a.substr(0, c1), std::stod(a.substr(c1 + 1, c2 - c1 - 1)), std::stod(a.substr(c2 + 1))});
  }
  if (pts.empty()) pts = {{"soybean_oil", 81.62, 0.5}, {"olive_oil", 81.62, 1.0}, {"corn_syrup", 81.62, 1.0}};
  for (const Point& p : pts) {
    if (dense_n >= 2) dense(p, dense_n);
    else run(p);
  }
  return 0;
}
