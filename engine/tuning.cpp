#include "engine/tuning.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "engine/tuning_detail.h"

namespace roasweep {

const char* settling_norm_name(SettlingNorm n) {
  return n == SettlingNorm::state_si ? "state_si" : "position";
}

double settling_time(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                     const SettlingOptions& sopt, OutcomeCounts* counts) {
  require_valid(iopt);
  require_valid(sopt);
  IntegratorOptions o = iopt;
  o.horizon_s = sopt.horizon_s;
  o.early_stop = false;
  double threshold = -1.0;
  double last_above = 0.0;
  const int n = loop.dim();
  std::vector<double> xe(static_cast<std::size_t>(n));
  loop.equilibrium_state(xe.data());
  const int k = loop.line_component();
  auto deviation = [&](const double* x) {
    if (sopt.norm == SettlingNorm::position) return std::abs(x[k] - xe[k]);
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += (x[i] - xe[i]) * (x[i] - xe[i]);
    return std::sqrt(s);
  };
  SampleObserver obs;
  obs.dt = sopt.sample_dt_s;
  obs.on_sample = [&](double t, const double* x) {
    const double nrm = deviation(x);
    if (threshold < 0) threshold = sopt.fraction * nrm;
    if (nrm > threshold) last_above = t;
  };
  const RunResult r = integ.run_displacement(loop, sopt.x0, o, &obs);
  if (counts) counts->add(r.outcome, r.message);
  if (r.outcome != Outcome::converged) return std::numeric_limits<double>::infinity();
  if (last_above >= r.t_end - 0.5 * sopt.sample_dt_s) return std::numeric_limits<double>::infinity();
  return last_above;
}

namespace tuning_detail {

// The reported evaluation at theta: settling time and the plain ROA' search with the
// caller's RoaOptions.
void finish(const LoopFactory& make_loop, double theta, Integrator& integ,
            const IntegratorOptions& iopt, const RoaOptions& ropt, const TuningOptions& topt,
            TuningResult& out) {
  const auto loop = make_loop(theta);
  out.theta = theta;
  out.settling_s = settling_time(*loop, integ, iopt, topt.settling, &out.counts);
  out.roa = find_roa(*loop, integ, iopt, ropt);
  out.counts += out.roa.counts;
}

}  // namespace tuning_detail

using tuning_detail::finish;

namespace {

struct Evaluator {
  const LoopFactory& make_loop;
  Integrator& integ;
  const IntegratorOptions& iopt;
  const RoaOptions& ropt;
  const TuningOptions& topt;
  TuningResult& out;
  std::map<double, TuningEvaluation> by_log;  // log10 θ → evaluation

  const TuningEvaluation& eval(double lg) {
    if (auto it = by_log.find(lg); it != by_log.end()) return it->second;
    TuningEvaluation e;
    const long sims0 = out.counts.total();
    e.theta = std::pow(10.0, lg);
    const auto loop = make_loop(e.theta);
    e.settling_s = settling_time(*loop, integ, iopt, topt.settling, &out.counts);
    e.feasible = e.settling_s <= topt.settling_max_s;
    if (e.feasible) {
      // Warm start from the nearest feasible evaluated θ.
      RoaHint hint;
      const TuningEvaluation* near = nullptr;
      double best = std::numeric_limits<double>::infinity();
      for (const auto& [l, v] : by_log)
        if (v.feasible && std::abs(l - lg) < best) {
          best = std::abs(l - lg);
          near = &v;
        }
      if (near) hint = {near->x_L, near->x_H};
      RoaOptions fast = ropt;
      fast.check_interval = false;
      fast.certify = false;  // only the final search reports (and starts from) the certificate
      const RoaResult roa = find_roa(*loop, integ, iopt, fast, near ? &hint : nullptr);
      out.counts += roa.counts;
      e.x_L = roa.low.boundary;
      e.x_H = roa.high.boundary;
    }
    e.simulations = out.counts.total() - sims0;
    out.evaluations.push_back(e);
    return by_log.emplace(lg, e).first->second;
  }
  static double payoff(const TuningEvaluation& e) {
    return e.feasible ? std::min(e.x_L, e.x_H) : -1.0;
  }
};

TuningResult classic_search(const LoopFactory& make_loop, Integrator& integ,
                            const IntegratorOptions& iopt, const RoaOptions& ropt,
                            const TuningOptions& topt) {
  TuningResult out;
  Evaluator ev{make_loop, integ, iopt, ropt, topt, out, {}};
  const double a = std::log10(topt.lo), b = std::log10(topt.hi);
  const int n = std::max(2, static_cast<int>(std::ceil((b - a) * topt.grid_per_decade)) + 1);
  std::vector<double> grid(n);
  for (int i = 0; i < n; ++i) grid[i] = a + (b - a) * i / (n - 1);

  int best = -1;
  double best_p = -1.0;
  for (int i = 0; i < n; ++i) {
    const double p = Evaluator::payoff(ev.eval(grid[i]));
    if (p > best_p) {
      best_p = p;
      best = i;
    }
  }
  if (best < 0 || best_p < 0) {
    out.feasible = false;
    // Report the θ with the shortest settling time, evaluated plainly, so the user sees
    // what the constraint excluded.
    double tmin = std::numeric_limits<double>::infinity();
    double th = topt.lo;
    for (const auto& e : out.evaluations)
      if (e.settling_s < tmin) {
        tmin = e.settling_s;
        th = e.theta;
      }
    finish(make_loop, th, integ, iopt, ropt, topt, out);
    return out;
  }
  out.feasible = true;

  // Golden-section refinement on [grid[best-1], grid[best+1]] (maximisation of P).
  double lo = grid[std::max(0, best - 1)], hi = grid[std::min(n - 1, best + 1)];
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = hi - gr * (hi - lo), d = lo + gr * (hi - lo);
  double pc = Evaluator::payoff(ev.eval(c)), pd = Evaluator::payoff(ev.eval(d));
  while (hi - lo > topt.log10_tol) {
    if (pc >= pd) {
      hi = d;
      d = c;
      pd = pc;
      c = hi - gr * (hi - lo);
      pc = Evaluator::payoff(ev.eval(c));
    } else {
      lo = c;
      c = d;
      pc = pd;
      d = lo + gr * (hi - lo);
      pd = Evaluator::payoff(ev.eval(d));
    }
  }
  // Best of everything evaluated (ties: the smaller θ, deterministic).
  double best_lg = grid[best];
  best_p = Evaluator::payoff(ev.by_log.at(best_lg));
  for (const auto& [lg, e] : ev.by_log) {
    const double p = Evaluator::payoff(e);
    if (p > best_p) {
      best_p = p;
      best_lg = lg;
    }
  }
  finish(make_loop, std::pow(10.0, best_lg), integ, iopt, ropt, topt, out);
  return out;
}

}  // namespace

TuningResult optimize_tuning(const LoopFactory& make_loop, Integrator& integ,
                             const IntegratorOptions& iopt, const RoaOptions& ropt,
                             const TuningOptions& topt, const TuningWarmStart* warm) {
  require_valid(iopt);
  require_valid(ropt);
  require_valid(topt);
  if (topt.search == TuningSearch::classic) return classic_search(make_loop, integ, iopt, ropt, topt);
  return tuning_detail::fast_search(make_loop, integ, iopt, ropt, topt, warm);
}

TuningResult evaluate_fixed(const LoopFactory& make_loop, double theta, Integrator& integ,
                            const IntegratorOptions& iopt, const RoaOptions& ropt,
                            const TuningOptions& topt) {
  require_valid(iopt);
  require_valid(ropt);
  require_valid(topt);
  TuningResult out;
  finish(make_loop, theta, integ, iopt, ropt, topt, out);
  out.feasible = out.settling_s <= topt.settling_max_s;
  return out;
}

}  // namespace roasweep
