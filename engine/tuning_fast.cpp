// The fast tuning search (TuningSearch::fast, engine/tuning.h): payoffs compared on a
// lattice of displacements, each side's level found by the line-search kernel.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "engine/line_search.h"
#include "engine/tuning_detail.h"

namespace roasweep::tuning_detail {

namespace {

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
    bool warm_best = false;
    const int best = grid_pass(grid, warm_best);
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
        lo = std::max(a, best_lg_ - cell);
        hi = std::min(b, best_lg_ + cell);
      }
    } else {
      lo = grid[std::max(0, best - 1)];
      hi = grid[std::min(n - 1, best + 1)];
    }
    // The reported evaluation at θ*: the plain search with the caller's RoaOptions, as
    // the classic search's final step.
    best_lg_ = refine(lo, hi, cell);
    const auto loop = loop_at(best_lg_);
    out_.theta = std::pow(10.0, best_lg_);
    out_.settling_s = settling_.at(best_lg_);
    out_.roa = find_roa(*loop, integ_, iopt_, ropt_);
    out_.counts += out_.roa.counts;
    return out_;
  }

 private:
  // The warm start and the grid; returns the index of the best grid point (−1: none
  // feasible, or the warm start stayed the best: warm_best).
  int grid_pass(const std::vector<double>& grid, bool& warm_best) {
    // Warm start (a solved neighbour's θ* and ROA'): measured first, from its payoff.
    // When its θ* is infeasible here, its payoff is still the guess for the first grid
    // measurement.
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
    for (int i = static_cast<int>(grid.size()) - 1; i >= 0; --i) {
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
    return best;
  }

  // The golden-section refinement of [lo, hi] around the best, then the settling edge;
  // returns the log θ to report (it follows the best only for a gain of kMinGain levels).
  double refine(double lo, double hi, double cell) {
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
    return report_lg;
  }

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
    namespace ls = line_search;
    k0 = std::clamp(k0, 1, std::max(1, cap));
    if (cap < 1) return 0;
    auto conv = [&](int k) { return converges(lg, dir, k); };
    auto none = [] {};
    ls::Bracket<int> b = ls::bracket_around(conv, k0, std::max(1, first_step), cap, /*probe_cap=*/true,
                                            ls::Down::from_newest, none);
    if (b.found) ls::bisect(conv, b, 1, none);
    return b.lo;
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

TuningResult fast_search(const LoopFactory& make_loop, Integrator& integ, const IntegratorOptions& iopt,
                         const RoaOptions& ropt, const TuningOptions& topt, const TuningWarmStart* warm) {
  TuningResult out;
  FastSearch(make_loop, integ, iopt, ropt, topt, warm, out).run();
  return out;
}

}  // namespace roasweep::tuning_detail
