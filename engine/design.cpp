#include "engine/design.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "engine/scheduler.h"

namespace roasweep {

std::vector<double> halton_point(long i, int dim) {
  static const int primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};
  if (dim > static_cast<int>(std::size(primes))) throw std::invalid_argument("halton_point: dim > 16");
  std::vector<double> u(dim);
  for (int d = 0; d < dim; ++d) {
    const int b = primes[d];
    double f = 1.0, r = 0.0;
    for (long k = i; k > 0; k /= b) {
      f /= b;
      r += f * static_cast<double>(k % b);
    }
    u[d] = r;
  }
  return u;
}

const std::vector<OptionField<DesignOptions>>& DesignOptions::fields() {
  using O = DesignOptions;
  static const std::vector<OptionField<O>> f = {
      {"global_points", &O::global_points, {0, 1e5}},
      {"initial_step", &O::initial_step, {0, 1, true}},
      {"min_step", &O::min_step, {0, 1, true}},
      {"max_rounds", &O::max_rounds, {0, 1e6}},
      {"restarts", &O::restarts, {0, 1e5}},
      {"max_evaluations", &O::max_evaluations, {1, 1e6}},
      {"improvement", &O::improvement, {0, 1e6}},
      {"threads", &O::threads, {0, 4096}},
  };
  return f;
}

std::optional<OptionViolation> DesignOptions::IsValid() const {
  if (auto v = check_fields(*this, fields(), "DesignOptions")) return v;
  if (!(min_step <= initial_step))
    return OptionViolation{.owner = "DesignOptions", .rule = OptionViolation::Rule::at_most, .field = "min_step",
                           .value = min_step, .other = "initial_step", .other_value = initial_step};
  return std::nullopt;
}

namespace {

struct Job {
  DesignEvaluation e;
  OutcomeCounts counts;
};

// One candidate: can it beat `threshold` (both ±threshold converge; skipped when 0), does
// it settle, and its ROA' (warm-started from `hint` when given).
Job evaluate(const DesignProblem& pb, const std::vector<double>& z, int round, double threshold,
             const RoaHint* hint, Integrator& integ, const IntegratorOptions& iopt,
             const IntegratorOptions& classify, const RoaOptions& ropt, const TuningOptions& topt) {
  Job j;
  j.e.z = z;
  j.e.round = round;
  std::shared_ptr<const ClosedLoop> loop;
  try {
    loop = pb.make(z);
  } catch (const std::exception& ex) {
    j.e.note = ex.what();
    return j;
  }
  j.e.built = true;
  const long before = j.counts.total();
  if (threshold > 0) {
    RunResult run;
    for (int dir : {-1, +1}) {
      integ.run_displacement(*loop, dir * threshold, classify, run);
      j.counts.add(run.outcome, run.message);
      if (run.outcome != Outcome::converged) {
        j.e.excluded = true;
        j.e.simulations = j.counts.total() - before;
        return j;
      }
    }
  }
  j.e.settling_s = settling_time(*loop, integ, iopt, topt.settling, &j.counts);
  j.e.feasible = j.e.settling_s <= topt.settling_max_s;
  if (j.e.feasible && pb.objective) {
    j.e.payoff = pb.objective(*loop, integ, j.counts);
  } else if (j.e.feasible) {
    RoaOptions ro = ropt;
    ro.certify = false;
    const RoaResult r = find_roa(*loop, integ, iopt, ro, hint);
    j.counts += r.counts;
    j.e.x_L = r.low.boundary;
    j.e.x_H = r.high.boundary;
    j.e.payoff = r.payoff();
  }
  j.e.simulations = j.counts.total() - before;
  return j;
}

}  // namespace

namespace {

struct Incumbent {
  bool have = false;  // a feasible one
  DesignEvaluation e;
};

// The search of optimize_design, stage by stage: its problem and options, the history and
// the candidates seen so far.
class DesignSearch {
 public:
  DesignSearch(const DesignProblem& pb, const IntegratorOptions& iopt, const RoaOptions& ropt,
               const TuningOptions& topt, const DesignOptions& dopt)
      : pb_(pb), iopt_(iopt), ropt_(ropt), topt_(topt), dopt_(dopt), classify_(classifying_options(iopt, ropt)),
        n_(pb.start.size()), margin_(dopt.improvement * (pb.objective ? pb.resolution : ropt.tol)) {}

  DesignResult run() {
    // Start: the model's controller (the incumbent).
    Incumbent overall;
    seen_.insert(pb_.start);
    batch({pb_.start}, round_, overall, false);
    out_.start_feasible = overall.have;
    if (!overall.have) overall.e = out_.evaluations.front();
    out_.rounds.push_back({round_, "start", 0.0, 1, overall.have, overall.have ? overall.e.payoff : 0.0});
    const std::vector<DesignEvaluation> seeds = global_stage(overall);
    const std::vector<DesignEvaluation> given = seed_stage(overall);
    // Local stage: compass search around the incumbent, then around each seed (each with its
    // own incumbent); the overall incumbent changes only for a gain of `margin`.
    overall = local(overall, "local");
    for (std::size_t k = 0; k < given.size() && budget_left(); ++k)
      local_from(given[k], "seed " + std::to_string(k + 1), overall);
    for (std::size_t k = 0; k < seeds.size() && budget_left(); ++k)
      local_from(seeds[k], "restart " + std::to_string(k + 1), overall);
    out_.best = overall.e;
    out_.z = overall.e.z;
    return std::move(out_);
  }

 private:
  bool budget_left() const { return static_cast<int>(out_.evaluations.size()) < dopt_.max_evaluations; }

  // Evaluates a batch in parallel (fixed candidates, fixed incumbent) and makes the best
  // candidate that beats `inc` the incumbent; true if one did. With `measure_all` no
  // candidate is excluded (every feasible one gets its P: the global stage, whose feasible
  // points seed the restarts).
  bool batch(const std::vector<std::vector<double>>& cands, int round, Incumbent& inc, bool measure_all) {
    // The exclusion shortcut (both ±(P + margin) must converge) holds for P only.
    const double threshold = inc.have && !measure_all && !pb_.objective ? inc.e.payoff + margin_ : 0.0;
    RoaHint hint{inc.e.x_L, inc.e.x_H};
    const RoaHint* h = inc.have ? &hint : nullptr;
    std::vector<Job> res(cands.size());
    run_jobs(
        cands.size(), dopt_.threads,
        [&](std::size_t i, Integrator& integ) {
          return evaluate(pb_, cands[i], round, threshold, h, integ, iopt_, classify_, ropt_, topt_);
        },
        [&](std::size_t i, Job&& j) { res[i] = std::move(j); }, [] { return false; });
    long best = -1;
    const double need = inc.have ? inc.e.payoff + margin_ : -1.0;
    for (std::size_t i = 0; i < res.size(); ++i) {
      const DesignEvaluation& e = res[i].e;
      out_.counts += res[i].counts;
      if (e.feasible && !e.excluded && (inc.have ? e.payoff >= need : e.payoff > need) &&
          (best < 0 || e.payoff > res[best].e.payoff))
        best = static_cast<long>(i);
    }
    for (Job& j : res) out_.evaluations.push_back(j.e);
    if (best < 0) return false;
    inc.e = res[best].e;
    inc.have = true;
    return true;
  }

  // Global stage: Halton points in the box. Returns the feasible ones, best first, for the
  // restarts.
  std::vector<DesignEvaluation> global_stage(Incumbent& overall) {
    std::vector<DesignEvaluation> seeds;
    if (!(dopt_.global_points > 0 && budget_left())) return seeds;
    std::vector<std::vector<double>> cands;
    for (long k = 1; static_cast<int>(cands.size()) < dopt_.global_points; ++k) {
      std::vector<double> u = halton_point(k, static_cast<int>(n_));
      for (std::size_t i = 0; i < n_; ++i) u[i] = pb_.lo[i] + (pb_.hi[i] - pb_.lo[i]) * u[i];
      if (seen_.insert(u).second) cands.push_back(u);
    }
    const std::size_t first = out_.evaluations.size();
    ++round_;
    const bool b = batch(cands, round_, overall, dopt_.restarts > 0);
    out_.rounds.push_back({round_, "global", 0.0, static_cast<int>(cands.size()), b, overall.have ? overall.e.payoff : 0.0});
    for (std::size_t i = first; i < out_.evaluations.size(); ++i)
      if (out_.evaluations[i].feasible && out_.evaluations[i].z != overall.e.z) seeds.push_back(out_.evaluations[i]);
    std::stable_sort(seeds.begin(), seeds.end(),
                     [](const DesignEvaluation& a, const DesignEvaluation& b) { return a.payoff > b.payoff; });
    if (static_cast<int>(seeds.size()) > dopt_.restarts) seeds.resize(dopt_.restarts);
    return seeds;
  }

  // The caller's seeds, measured (they may beat the incumbent themselves). Returns the
  // feasible ones that did not become the incumbent.
  std::vector<DesignEvaluation> seed_stage(Incumbent& overall) {
    std::vector<DesignEvaluation> given;
    std::vector<std::vector<double>> cands;
    for (std::vector<double> z : pb_.seeds) {
      if (z.size() != n_) throw std::invalid_argument("optimize_design: a seed has the wrong size");
      for (std::size_t i = 0; i < n_; ++i) z[i] = std::clamp(z[i], pb_.lo[i], pb_.hi[i]);
      if (seen_.insert(z).second) cands.push_back(z);
    }
    if (!cands.empty() && budget_left()) {
      const std::size_t first = out_.evaluations.size();
      ++round_;
      const bool b = batch(cands, round_, overall, true);
      out_.rounds.push_back({round_, "seeds", 0.0, static_cast<int>(cands.size()), b, overall.have ? overall.e.payoff : 0.0});
      for (std::size_t i = first; i < out_.evaluations.size(); ++i)
        if (out_.evaluations[i].feasible && out_.evaluations[i].z != overall.e.z) given.push_back(out_.evaluations[i]);
    }
    return given;
  }

  // A local search from a seed point (its own incumbent); its result replaces `overall`
  // when it gains `margin`.
  void local_from(const DesignEvaluation& seed, const std::string& stage, Incumbent& overall) {
    Incumbent s;
    s.have = true;
    s.e = seed;
    const Incumbent r = local(s, stage);
    if (r.have && (!overall.have || r.e.payoff >= overall.e.payoff + margin_)) overall = r;
  }

  // A compass search around `inc` (its own incumbent), steps doubled on success, halved
  // otherwise.
  Incumbent local(Incumbent inc, const std::string& stage) {
    std::set<std::vector<double>> polled = {inc.e.z};
    double step = dopt_.initial_step;
    for (int r = 0; r < dopt_.max_rounds && step >= dopt_.min_step && budget_left(); ++r) {
      std::vector<std::vector<double>> cands;
      for (std::size_t i = 0; i < n_; ++i)
        for (double sgn : {+1.0, -1.0}) {
          std::vector<double> c = inc.e.z;
          c[i] = std::clamp(c[i] + sgn * step * (pb_.hi[i] - pb_.lo[i]), pb_.lo[i], pb_.hi[i]);
          if (polled.insert(c).second) cands.push_back(c);
        }
      ++round_;
      const bool b = !cands.empty() && batch(cands, round_, inc, false);
      out_.rounds.push_back({round_, stage, step, static_cast<int>(cands.size()), b, inc.have ? inc.e.payoff : 0.0});
      step = b ? std::min(2 * step, dopt_.initial_step) : step / 2;
    }
    return inc;
  }

  const DesignProblem& pb_;
  const IntegratorOptions& iopt_;
  const RoaOptions& ropt_;
  const TuningOptions& topt_;
  const DesignOptions& dopt_;
  const IntegratorOptions classify_;
  const std::size_t n_;
  const double margin_;
  DesignResult out_;
  std::set<std::vector<double>> seen_;
  int round_ = 0;
};

}  // namespace

DesignResult optimize_design(const DesignProblem& pb, const IntegratorOptions& iopt, const RoaOptions& ropt,
                             const TuningOptions& topt, const DesignOptions& dopt) {
  require_valid(dopt);
  const std::size_t n = pb.start.size();
  if (n == 0 || pb.lo.size() != n || pb.hi.size() != n)
    throw std::invalid_argument("optimize_design: start, lo and hi must have the same size > 0");
  for (std::size_t i = 0; i < n; ++i)
    if (!(pb.lo[i] < pb.hi[i]) || pb.start[i] < pb.lo[i] || pb.start[i] > pb.hi[i])
      throw std::invalid_argument("optimize_design: start outside the box or empty box in " +
                                  (i < pb.names.size() ? pb.names[i] : std::to_string(i)));
  if (pb.objective && !(pb.resolution > 0))
    throw std::invalid_argument("optimize_design: an objective needs a resolution > 0");
  return DesignSearch(pb, iopt, ropt, topt, dopt).run();
}

}  // namespace roasweep
