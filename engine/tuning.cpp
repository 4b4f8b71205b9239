#include "engine/tuning.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

namespace roasweep {

const char* settling_norm_name(SettlingNorm n) {
  return n == SettlingNorm::state_si ? "state_si" : "position";
}

std::optional<SettlingNorm> settling_norm_from_name(std::string_view name) {
  if (name == "state_si") return SettlingNorm::state_si;
  if (name == "position") return SettlingNorm::position;
  return std::nullopt;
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

void finish(const LoopFactory& make_loop, double theta, Integrator& integ,
            const IntegratorOptions& iopt, const RoaOptions& ropt, const TuningOptions& topt,
            TuningResult& out) {
  const auto loop = make_loop(theta);
  out.theta = theta;
  out.settling_s = settling_time(*loop, integ, iopt, topt.settling, &out.counts);
  out.roa = find_roa(*loop, integ, iopt, ropt);
  out.counts += out.roa.counts;
}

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

// TuningSearch::fast (see tuning.h). The payoff of a candidate θ is measured on the lattice
// of displacements k·tol: Λ(θ) = the largest k at which both sides converge (the ROA' search
// itself assumes the converging set along the line is an interval; the final plain search
// with the interval check still reports it when it is not). Comparisons on the lattice are
// exact at the bisection resolution and cheap: "θ beats the best" is "both sides converge at
// level Λ_best + 1", usually settled by one simulation.
class FastSearch {
 public:
  FastSearch(const LoopFactory& make_loop, Integrator& integ, const IntegratorOptions& iopt,
             const RoaOptions& ropt, const TuningOptions& topt, const TuningWarmStart* warm,
             TuningResult& out)
      : make_loop_(make_loop), integ_(integ), iopt_(iopt), ropt_(ropt), topt_(topt), warm_(warm), out_(out),
        extended_(classifying_options(iopt, ropt)),
        q_(ropt.tol * topt.lattice_fraction),
        kmax_(static_cast<int>(std::floor(ropt.scan_max / q_))) {}

  TuningResult& run() {
    const double a = std::log10(topt_.lo), b = std::log10(topt_.hi);
    const int n = std::max(2, static_cast<int>(std::ceil((b - a) * topt_.grid_per_decade)) + 1);
    std::vector<double> grid(n);
    for (int i = 0; i < n; ++i) grid[i] = a + (b - a) * i / (n - 1);

    // Warm start (a solved neighbour's θ* and ROA'): measured first, from its payoff.
    // When its θ* is infeasible here, its payoff is still the guess for the first grid
    // measurement.
    bool warm_best = false;
    int cold_k0 = std::max(1, static_cast<int>(ropt_.scan_step / q_)), cold_step = cold_k0 / 2;
    int cold_side = -1;
    if (warm_ && warm_->theta >= topt_.lo && warm_->theta <= topt_.hi &&
        std::min(warm_->x_L, warm_->x_H) > 0) {
      const double lw = std::log10(warm_->theta);
      cold_k0 = std::max(1, static_cast<int>(std::min(warm_->x_L, warm_->x_H) / q_));
      cold_step = kWarmStep;
      cold_side = warm_->x_L <= warm_->x_H ? -1 : +1;
      if (feasible(lw)) {
        measure(lw, cold_k0, cold_side, cold_step);
        warm_best = true;
      }
    }
    // Grid, from the largest θ down: the first feasible point is measured from scratch
    // (unless there is a warm start); every other one first has to show that it beats the
    // best.
    int best = -1;
    for (int i = n - 1; i >= 0; --i) {
      if (best_level_ < 0) {
        if (!feasible(grid[i])) continue;
        best = i;
        measure(grid[i], cold_k0, cold_side, cold_step);
        continue;
      }
      // Above the best (warm start) the settling constraint is the likelier obstacle. On a
      // tie the smaller θ wins, as in the classic search's grid (first maximum from below):
      // where P(θ) is flat, β* stays where the classic search put it.
      const bool above = grid[i] > best_lg_;
      if (consider(grid[i], /*settling_first=*/above, /*tie_wins=*/!above)) {
        best = i;
        warm_best = false;
      }
    }
    if (best_level_ < 0) return infeasible();
    out_.feasible = true;

    // Refinement on the neighbouring grid cells: a bracket [lo, hi] around the best point,
    // shrunk by golden-section probes into its larger part until it is log10_tol wide; a
    // probe replaces the best only when its lattice payoff is higher (an improvement that
    // the bisection tolerance resolves). Around a warm start that no grid point beat, the
    // bracket starts a quarter cell wide on each side once its ends are shown not to beat
    // it (else the usual bracket around the end that did).
    double lo, hi;
    const double cell = (b - a) / (n - 1);
    if (warm_best) {
      const double c = best_lg_;
      lo = std::max(a, c - 0.25 * cell);
      hi = std::min(b, c + 0.25 * cell);
      if (consider(hi, true) || consider(lo, false)) {
        warm_best = false;
        lo = std::max(a, best_lg_ - cell);
        hi = std::min(b, best_lg_ + cell);
      }
    } else {
      lo = grid[std::max(0, best - 1)];
      hi = grid[std::min(n - 1, best + 1)];
    }
    const double gr = 0.5 * (3.0 - std::sqrt(5.0));  // 0.381966
    double report_lg = best_lg_;
    int report_level = best_level_;
    while (hi - lo > topt_.log10_tol) {
      const double c = best_lg_;
      const bool up = hi - c >= c - lo;
      const double x = up ? c + gr * (hi - c) : c - gr * (c - lo);
      if (x == c) break;
      if (consider(x, /*settling_first=*/false)) {
        (up ? lo : hi) = c;
        if (best_level_ >= report_level + kMinGain) {
          report_lg = best_lg_;
          report_level = best_level_;
        }
      } else {
        (up ? hi : lo) = x;
      }
    }
    // The settling constraint as the optimum's edge: when no feasible θ above the best was
    // measured and the nearest one known to be infeasible lies within one grid cell, P(θ)
    // may still rise up to the constraint (corn syrup, small balls: steeply). The edge is
    // located by bisection on the settling time alone (one simulation per step) to
    // kEdgeTol decades, and its feasible end is a candidate like any other.
    if (const auto edge = constraint_edge(cell)) {
      if (consider(*edge, /*settling_first=*/false) && best_level_ >= report_level + kMinGain) {
        report_lg = best_lg_;
        report_level = best_level_;
      }
    }
    // The reported evaluation at θ*: the plain search with the caller's RoaOptions, as
    // the classic search's final step.
    best_lg_ = report_lg;
    const auto loop = loop_at(best_lg_);
    out_.theta = std::pow(10.0, best_lg_);
    out_.settling_s = settling_.at(best_lg_);
    out_.roa = find_roa(*loop, integ_, iopt_, ropt_);
    out_.counts += out_.roa.counts;
    return out_;
  }

 private:
  struct Bounds {
    int conv = 0;                                // largest level known to converge (0: x = 0)
    int fail = std::numeric_limits<int>::max();  // smallest level known not to
  };

  // The closed loop at log θ (the last one built is kept: the searches simulate one θ
  // several times in a row, and building a loop solves the Riccati equation).
  const std::shared_ptr<const ClosedLoop>& loop_at(double lg) {
    if (!loop_ || lg != loop_lg_) {
      loop_ = make_loop_(std::pow(10.0, lg));
      loop_lg_ = lg;
    }
    return loop_;
  }

  // Settling time at log θ (cached); true when it meets T_s.
  bool feasible(double lg) {
    auto it = settling_.find(lg);
    if (it == settling_.end()) {
      it = settling_.emplace(lg, settling_time(*loop_at(lg), integ_, iopt_, topt_.settling, &out_.counts)).first;
    }
    return it->second <= topt_.settling_max_s;
  }

  // Whether the run from level k on side `dir` (−1: x_L, +1: x_H) at log θ converges
  // (each level simulated at most once).
  bool converges(double lg, int dir, int k) {
    Bounds& bd = bounds_[lg][dir > 0];
    if (k <= bd.conv) return true;
    if (k >= bd.fail) return false;
    // With extend_undecided, one run at the extended horizon, as the ROA' search's prober
    // (engine/roa_search.cpp): the lattice payoff is then the payoff the final search
    // reports (a horizon-limited comparison put corn syrup's beta* off the classic one).
    integ_.run_displacement(*loop_at(lg), dir * k * q_, extended_, run_);
    out_.counts.add(run_.outcome, run_.message);
    const bool ok = run_.outcome == Outcome::converged;
    if (ok) bd.conv = k;
    else bd.fail = k;
    return ok;
  }

  // The largest level ≤ cap that converges on side dir, from a guess k0: a bracket expanded
  // geometrically from first_step, then bisected.
  int side_level(double lg, int dir, int k0, int cap, int first_step) {
    k0 = std::clamp(k0, 1, std::max(1, cap));
    if (cap < 1) return 0;
    int lo, hi;
    int step = std::max(1, first_step);
    if (converges(lg, dir, k0)) {
      lo = k0;
      for (;;) {
        const int k = lo + step;
        if (k >= cap) {
          if (converges(lg, dir, cap)) return cap;
          hi = cap;
          break;
        }
        if (!converges(lg, dir, k)) {
          hi = k;
          break;
        }
        lo = k;
        step *= 2;
      }
    } else {
      hi = k0;
      for (;;) {
        const int k = hi - step;
        if (k <= 0) {
          lo = 0;
          break;
        }
        if (converges(lg, dir, k)) {
          lo = k;
          break;
        }
        hi = k;
        step *= 2;
      }
    }
    while (hi - lo > 1) {
      const int mid = lo + (hi - lo) / 2;
      if (converges(lg, dir, mid)) lo = mid;
      else hi = mid;
    }
    return lo;
  }

  // Λ(θ) from a guess k0, the side that limited the best measured first; becomes the best
  // when it is higher (or when there is none yet).
  // first_step: of the bracket expansion (small when k0 comes from a nearby θ).
  // tie_wins: an equal level also makes θ the best.
  int measure(double lg, int k0, int first, int first_step, bool tie_wins = false) {
    TuningEvaluation e;
    e.theta = std::pow(10.0, lg);
    const long sims0 = out_.counts.total();
    const int ka = side_level(lg, first, k0, kmax_, first_step);
    int level = ka, limiting = first;
    if (!converges(lg, -first, ka)) {
      level = side_level(lg, -first, ka - 1, ka - 1, first_step);
      limiting = -first;
    }
    if (level > best_level_ || (tie_wins && level == best_level_)) {
      best_level_ = level;
      best_lg_ = lg;
      best_side_ = limiting;
    }
    e.settling_s = settling_.at(lg);
    e.feasible = true;
    e.payoff = level * q_;
    e.simulations = out_.counts.total() - sims0;
    out_.evaluations.push_back(e);
    return level;
  }

  // A candidate: "beats the best" (usually one simulation) and the settling constraint, in
  // either order (the order changes the cost, not the result; cold, both orders were
  // measured at 150 simulations per fig5 point); measured when both hold. True when it
  // became the best (with tie_wins, also at an equal level).
  bool consider(double lg, bool settling_first, bool tie_wins = false) {
    const long sims0 = out_.counts.total();
    const int k = best_level_ + (tie_wins ? 0 : 1);
    auto beats = [&] {
      return k <= kmax_ && converges(lg, best_side_, k) && converges(lg, -best_side_, k);
    };
    const bool candidate = settling_first ? feasible(lg) && beats() : beats() && feasible(lg);
    if (candidate) {
      const long before = out_.counts.total();
      measure(lg, k, best_side_, kWarmStep, tie_wins);
      out_.evaluations.back().simulations += before - sims0;
      return best_lg_ == lg;
    }
    TuningEvaluation e;
    e.theta = std::pow(10.0, lg);
    const auto it = settling_.find(lg);
    e.settling_s = it != settling_.end() ? it->second : std::numeric_limits<double>::quiet_NaN();
    e.feasible = e.settling_s <= topt_.settling_max_s;
    e.excluded = true;
    e.simulations = out_.counts.total() - sims0;
    out_.evaluations.push_back(e);
    return false;
  }

  // The feasible end of the settling constraint's edge above the best, when it is within
  // one grid cell and nothing feasible above the best was measured (see run()).
  std::optional<double> constraint_edge(double cell) {
    double inf = std::numeric_limits<double>::infinity();
    for (const auto& [lg, t] : settling_)
      if (lg > best_lg_ && t > topt_.settling_max_s) inf = std::min(inf, lg);
    if (!(inf - best_lg_ <= cell)) return std::nullopt;
    for (const auto& [lg, t] : settling_)
      if (lg > best_lg_ && lg < inf && t <= topt_.settling_max_s && bounds_.count(lg)) return std::nullopt;
    double lo = best_lg_, hi = inf;
    for (const auto& [lg, t] : settling_)  // the tightest bracket already known
      if (lg > lo && lg < hi) (t <= topt_.settling_max_s ? lo : hi) = lg;
    if (hi - lo <= kEdgeTol) return lo > best_lg_ ? std::optional<double>(lo) : std::nullopt;
    while (hi - lo > kEdgeTol) {
      const double mid = 0.5 * (lo + hi);
      (feasible(mid) ? lo : hi) = mid;
    }
    return lo > best_lg_ ? std::optional<double>(lo) : std::nullopt;
  }

  // No θ met the constraint: as the classic search, report the shortest settling time.
  TuningResult& infeasible() {
    out_.feasible = false;
    double tmin = std::numeric_limits<double>::infinity(), lg_min = std::log10(topt_.lo);
    for (const auto& [lg, t] : settling_) {
      TuningEvaluation e;
      e.theta = std::pow(10.0, lg);
      e.settling_s = t;
      out_.evaluations.push_back(e);
      if (t < tmin) {
        tmin = t;
        lg_min = lg;
      }
    }
    finish(make_loop_, std::pow(10.0, lg_min), integ_, iopt_, ropt_, topt_, out_);
    return out_;
  }

  const LoopFactory& make_loop_;
  Integrator& integ_;
  const IntegratorOptions& iopt_;
  const RoaOptions& ropt_;
  const TuningOptions& topt_;
  const TuningWarmStart* warm_;
  TuningResult& out_;
  static constexpr int kWarmStep = 2;  // first expansion step from the best's level
  // The refinement moves its bracket on any higher level, but the reported θ* follows it
  // only once the gain over the grid's best is at least this many levels: P*(θ) >
  // P*(best) + q then holds for the true payoffs (levels are floors of P*/q), so β* does
  // not move for gains the bisection cannot resolve (reporting every 1-level gain moved β*
  // at 65 of the 200 fig5 points, and with it x_H by up to 1.8 mm, for P gains under
  // 0.008 mm; requiring 2 levels per bracket step instead stalled the walk to the settling
  // constraint, P 0.016-0.023 mm short at 8 olive-oil points; a gain of 3 levels moved
  // β* at 6 instead of 17 fig7 points but left |ΔP| > tol at 6 instead of 3 points of the
  // three figures).
  static constexpr int kMinGain = 2;
  static constexpr double kEdgeTol = 0.002;  // decades: the settling edge's bisection
  const IntegratorOptions extended_;  // iopt_ with the extended horizon (classifying_options)
  const double q_;   // lattice spacing
  const int kmax_;  // the lattice ends at scan_max
  RunResult run_;
  std::shared_ptr<const ClosedLoop> loop_;
  double loop_lg_ = 0.0;
  std::map<double, double> settling_;                 // log θ → settling time
  std::map<double, std::array<Bounds, 2>> bounds_;    // log θ → per side (x_L, x_H)
  double best_lg_ = 0.0;
  int best_level_ = -1;
  int best_side_ = -1;
};

}  // namespace

TuningResult optimize_tuning(const LoopFactory& make_loop, Integrator& integ,
                             const IntegratorOptions& iopt, const RoaOptions& ropt,
                             const TuningOptions& topt, const TuningWarmStart* warm) {
  require_valid(iopt);
  require_valid(ropt);
  require_valid(topt);
  if (topt.search == TuningSearch::classic) return classic_search(make_loop, integ, iopt, ropt, topt);
  TuningResult out;
  FastSearch(make_loop, integ, iopt, ropt, topt, warm, out).run();
  return out;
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
