#include "engine/roa_search.h"

#include <algorithm>
#include <cmath>

#include "engine/line_search.h"

namespace roasweep {

IntegratorOptions classifying_options(const IntegratorOptions& iopt, const RoaOptions& ropt) {
  IntegratorOptions o = iopt;
  if (ropt.extend_undecided && o.early_stop) o.horizon_s *= std::pow(ropt.extend_factor, ropt.extend_max);
  return o;
}

namespace {

// Runs one displacement along a side (with the longer horizon for undecided runs, when
// asked) and keeps the evidence of the last run.
struct Prober {
  Prober(const ClosedLoop& l, Integrator& i, const IntegratorOptions& io, const RoaOptions& ro,
         int dir, OutcomeCounts& c)
      : loop(l), integ(i), iopt(io), ropt(ro), classify(classifying_options(io, ro)), direction(dir), counts(c) {}
  const ClosedLoop& loop;
  Integrator& integ;
  const IntegratorOptions& iopt;
  const RoaOptions& ropt;
  const IntegratorOptions classify;  // iopt with the extended horizon (extend_undecided)
  int direction;
  OutcomeCounts& counts;
  long sims = 0;
  long extended = 0;
  RunEvidence last;
  std::vector<double> left_range;  // displacements whose run left the valid range
  RunResult r;                     // reused: a run allocates nothing after the first

  bool operator()(double d) {
    // Extending an undecided run is one run at the extended horizon (classifying_options);
    // the runs that went on past the base horizon are the ones counted as extended.
    integ.run_displacement(loop, direction * d, classify, r);
    ++sims;
    if (r.t_end > iopt.horizon_s) ++extended;
    counts.add(r.outcome, r.message);
    last.displacement = d;
    last.outcome = r.outcome;
    last.t_end_s = r.t_end;
    last.horizon_s = classify.horizon_s;
    last.left_valid_range = r.left_valid_range;
    last.event = r.event;
    last.threshold = r.threshold;
    last.valid_range_event = r.valid_range_event;
    if (r.left_valid_range) left_range.push_back(d);
    return r.outcome == Outcome::converged;
  }

  bool any_left_range_up_to(double boundary) const {
    for (double d : left_range)
      if (d <= boundary) return true;
    return false;
  }
};

void finish_side(RoaSide& side, const Prober& converges, const std::optional<RunEvidence>& decided) {
  side.decided = decided;
  if (decided) {
    side.outside_outcome = decided->outcome;
    side.horizon_limited = decided->outcome == Outcome::undecided;
    side.threshold_limited = decided->threshold;
  }
  side.inside_left_valid_range = converges.any_left_range_up_to(side.boundary);
  side.extended = converges.extended;
  side.simulations = converges.sims;
}

}  // namespace

RoaSide find_roa_side(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                      const RoaOptions& ropt, int direction, double hint, OutcomeCounts& counts) {
  namespace ls = line_search;
  Prober converges(loop, integ, iopt, ropt, direction, counts);
  RoaSide side;
  RunEvidence decided;  // the run at the bracket's failing end
  auto keep = [&] { decided = converges.last; };
  const bool scanned = !(hint > 0 && hint < ropt.scan_max);  // plain path: the scan below
  ls::Bracket<double> b;
  if (!scanned) {
    // Fast path: expand a bracket geometrically around the hint.
    b = ls::bracket_around(converges, hint, std::max(4.0 * ropt.tol, 0.02 * hint), ropt.scan_max,
                           /*probe_cap=*/false, ls::Down::from_start, keep);
  } else {
    // Plain path: scan outward from the equilibrium (this visits every scan point inside the
    // boundary, so the inside half of the interval check below is already done). Scan
    // points up to a proven bound converge without simulation; the scan grid is the same.
    const double proven = std::min(direction < 0 ? ropt.start_low : ropt.start_high, ropt.scan_max);
    side.proven = proven;
    const long k0 = proven > 0 ? static_cast<long>(std::floor(proven / ropt.scan_step)) + 1 : 1;
    b = ls::scan(converges, [&](long k) { return static_cast<double>(k) * ropt.scan_step; }, k0,
                 proven > 0 ? proven : 0.0, ropt.scan_max, keep);
  }
  if (b.found) ls::bisect(converges, b, ropt.tol, keep);
  side.boundary = b.lo;
  side.limited = !b.found;
  // The evidence is that of the bracket; the interval check below does not change it.
  const std::optional<RunEvidence> evidence = b.found ? std::optional<RunEvidence>(decided) : std::nullopt;

  if (ropt.check_interval) {
    std::optional<double> gap;
    if (!scanned) {
      const long n_in = static_cast<long>(std::floor(side.boundary / ropt.scan_step));
      gap = ls::first_failing_inside(converges, [&](long k) { return static_cast<double>(k) * ropt.scan_step; },
                                     n_in, side.boundary);
    }
    if (!gap && !side.limited) {
      const double end =
          std::min(ropt.scan_max, ropt.interval_check_factor * std::max(side.boundary, ropt.scan_step));
      gap = ls::first_converging_beyond(converges, (std::floor(side.boundary / ropt.scan_step) + 1) * ropt.scan_step,
                                        [&](double x) { return x + ropt.scan_step; }, end, b.hi);
    }
    side.interval = !gap;
    if (gap) side.first_gap = direction * *gap;
  }
  finish_side(side, converges, evidence);
  return side;
}

std::optional<CertifiedInterval> certified_interval(const ClosedLoop& loop, const RoaOptions& ropt) {
  const long steps = ropt.certify_extend_steps;
  if (!ropt.certify_saturated && !ropt.certify_corner && !ropt.certify_cover)
    return steps > 0 ? loop.certified_interval_extended(steps) : loop.certified_interval();
  // The opt-in proofs (a model implements the ones that serve it; the others fall back to the
  // default proof): with both asked for, the one whose smaller side is larger.
  std::optional<CertifiedInterval> best;
  const auto take = [&best](std::optional<CertifiedInterval> c) {
    if (c && (!best || std::min(c->low, c->high) > std::min(best->low, best->high))) best = std::move(c);
  };
  if (ropt.certify_corner) take(loop.certified_interval_corner(steps));
  else if (ropt.certify_saturated) take(loop.certified_interval_saturated(steps));
  if (ropt.certify_cover)
    take(ropt.certify_corner ? loop.certified_interval_cover_corner(steps) : loop.certified_interval_cover(steps));
  return best;
}

RoaResult find_roa(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                   const RoaOptions& ropt, const RoaHint* hint) {
  require_valid(iopt);
  require_valid(ropt);
  RoaResult r;
  RoaOptions o = ropt;
  if (ropt.certify && !hint) {
    r.certified = certified_interval(loop, ropt);
    if (r.certified) {
      o.start_low = std::max(o.start_low, r.certified->low);
      o.start_high = std::max(o.start_high, r.certified->high);
    }
  }
  r.low = find_roa_side(loop, integ, iopt, o, -1, hint ? hint->low : 0.0, r.counts);
  r.high = find_roa_side(loop, integ, iopt, o, +1, hint ? hint->high : 0.0, r.counts);
  return r;
}

// --------------------------------------------------------------------------- sensitivity --

std::vector<Perturbation> solver_perturbations(const IntegratorOptions& iopt) {
  std::vector<Perturbation> v;
  Perturbation h{"horizon x2", nullptr, iopt};
  h.iopt.horizon_s *= 2.0;
  v.push_back(h);
  Perturbation t{"tolerances /100", nullptr, iopt};
  t.iopt.rtol /= 100.0;
  t.iopt.atol /= 100.0;
  v.push_back(t);
  return v;
}

namespace {

// Re-bisection of one side from the nominal bracket [lo, hi] under other loop/options.
RoaSide rebisect(const ClosedLoop& loop, Integrator& integ, const IntegratorOptions& iopt,
                 const RoaOptions& ropt, int direction, const RoaSide& nominal,
                 OutcomeCounts& counts) {
  if (nominal.limited || !nominal.decided) return nominal;
  namespace ls = line_search;
  Prober converges(loop, integ, iopt, ropt, direction, counts);
  RoaSide side;
  RunEvidence decided;
  auto keep = [&] { decided = converges.last; };
  ls::Bracket<double> b{nominal.boundary, nominal.decided->displacement, true};
  const double width = std::max(b.hi - b.lo, ropt.tol);
  if (b.lo > 0 && !converges(b.lo)) {
    // The boundary moved inward: expand downward from lo.
    keep();
    b = ls::expand_down(converges, b.lo, width, ls::Down::from_newest, keep);
  } else if (converges(b.hi)) {
    // The boundary moved outward: expand upward from hi.
    b = ls::expand_up(converges, b.hi, width, ropt.scan_max, /*probe_cap=*/false, keep);
  } else {
    keep();
  }
  if (b.found) ls::bisect(converges, b, ropt.tol, keep);
  side.boundary = b.lo;
  side.limited = !b.found;
  const bool have_hi = b.found;
  finish_side(side, converges, have_hi ? std::optional<RunEvidence>(decided) : std::nullopt);
  return side;
}

}  // namespace

RoaSensitivity roa_sensitivity(const ClosedLoop& loop, const RoaResult& nominal, Integrator& integ,
                               const IntegratorOptions& iopt, const RoaOptions& ropt,
                               const std::vector<Perturbation>& perturbations) {
  // The nominal options, checked; each perturbation carries its own (derived from them).
  require_valid(iopt);
  require_valid(ropt);
  RoaSensitivity s;
  double lo_min = nominal.low.boundary, lo_max = lo_min;
  double hi_min = nominal.high.boundary, hi_max = hi_min;
  RoaOptions ro = ropt;
  ro.check_interval = false;
  for (const Perturbation& p : perturbations) {
    const ClosedLoop& l = p.loop ? *p.loop : loop;
    PerturbedRoa pr;
    pr.name = p.name;
    pr.low = rebisect(l, integ, p.iopt, ro, -1, nominal.low, s.counts);
    pr.high = rebisect(l, integ, p.iopt, ro, +1, nominal.high, s.counts);
    lo_min = std::min(lo_min, pr.low.boundary);
    lo_max = std::max(lo_max, pr.low.boundary);
    hi_min = std::min(hi_min, pr.high.boundary);
    hi_max = std::max(hi_max, pr.high.boundary);
    s.perturbations.push_back(std::move(pr));
  }
  s.low_spread = lo_max - lo_min;
  s.high_spread = hi_max - hi_min;
  s.low_sensitive = s.low_spread > ropt.tol;
  s.high_sensitive = s.high_spread > ropt.tol;
  s.assumption_sensitive = s.low_sensitive || s.high_sensitive;
  return s;
}

}  // namespace roasweep
