#include "sweeps/run/require.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "engine/error.h"
#include "engine/scheduler.h"
#include "engine/text.h"
#include "sweeps/run/design_point.h"

namespace roasweep {

namespace {

RequireTrial trial(const ModelSpec& spec, const ParamValues& base, const DataSource& data, const SolveSettings& st,
                   const RequireSpec& req, double v, bool scan, Integrator& integ) {
  RequireTrial t;
  t.value = v;
  t.scan = scan;
  ParamValues pv = base;
  pv.set_number(req.param, v, true);
  try {
    PointResult p;
    long sims = 0;
    if (req.design) {
      const DesignReport r = design_point(spec, pv, data, st, req.design_options);
      p = r.design;
      sims = r.tuned.counts.total() + r.search.counts.total() + r.design.counts.total();
    } else {
      p = solve_point(spec, pv, data, st, integ);
      sims = p.counts.total();
    }
    t.x_L = p.roa.low.boundary;
    t.x_H = p.roa.high.boundary;
    t.margin = std::min(t.x_L - req.need_low, t.x_H - req.need_high);
    t.met = p.feasible && t.margin >= 0;
    t.tuning = p.tunable ? p.tuning : std::nan("");
    t.gains = p.gains;
    t.status = p.status;
    t.simulations = sims;
  } catch (const InputError& e) {
    t.error = e.what();
    t.margin = -std::numeric_limits<double>::infinity();
  }
  return t;
}

// The parameter's row, after checking the request against it (InputError naming the flag).
const Setting& checked_parameter(const ModelSpec& spec, const SolveSettings& st, const RequireSpec& req) {
  const Setting* ps = spec.find(req.param);
  if (!ps || ps->kind == SettingKind::text)
    throw InputError("require: '" + req.param + "' is not a numeric parameter of model " + spec.name);
  const double f = ps->si_per_unit;
  if (!(req.from < req.to))
    throw InputError("require: --from " + fmt_num(req.from / f) + " must be below --to " + fmt_num(req.to / f));
  for (double v : {req.from, req.to})
    if (!ps->range.contains(v / f))
      throw InputError("require: " + req.param + " = " + fmt_num(v / f) + " " + ps->unit + " is out of range; allowed " +
                       ps->range.text(ps->unit));
  if (!(req.tol > 0)) throw InputError("require: --tol must be > 0");
  if (req.scan_points < 2) throw InputError("require: --scan-points must be at least 2");
  if (!st.gains.empty()) throw InputError("require: gains are given; the tuning is optimised at each trial (leave gains out)");
  return *ps;
}

// The scan's values from --from to --to (both exact), geometric over a decade or more.
std::vector<double> scan_values(const RequireSpec& req, bool logscale) {
  const int n = req.scan_points;
  std::vector<double> vs(n);
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    vs[i] = i == 0 ? req.from : i == n - 1 ? req.to
            : logscale ? req.from * std::pow(req.to / req.from, s) : req.from + (req.to - req.from) * s;
  }
  return vs;
}

// Monotonicity along the bracket: the margin should grow with the parameter (smallest)
// or fall with it (largest); out.monotone and a note for each step against it.
void check_monotone(const ModelSpec& spec, const Setting& ps, const SolveSettings& st, const RequireSpec& req,
                    RequireResult& out) {
  const double f = ps.si_per_unit;
  std::vector<RequireTrial> sorted = out.trials;
  std::stable_sort(sorted.begin(), sorted.end(), [](const RequireTrial& a, const RequireTrial& b) { return a.value < b.value; });
  const double slack = st.roa.tol;
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    const RequireTrial &a = sorted[i - 1], &b = sorted[i];
    const double drop = req.smallest ? a.margin - b.margin : b.margin - a.margin;
    const bool flip = req.smallest ? (a.met && !b.met) : (!a.met && b.met);
    if (drop > slack || flip) {
      out.monotone = false;
      const double u = 1.0 / spec.line_si_per_unit;
      out.monotonicity_notes.push_back(
          req.param + " " + fmt_num(a.value / f, "%.6g") + " -> " + fmt_num(b.value / f, "%.6g") + " " + ps.unit +
          ": margin " + (std::isfinite(a.margin) ? fmt_num(a.margin * u, "%.4f") : std::string("-inf")) + " -> " +
          (std::isfinite(b.margin) ? fmt_num(b.margin * u, "%.4f") : std::string("-inf")) + " " + spec.line_unit +
          (flip ? " (met, then not met)" : ""));
    }
  }
}

}  // namespace

RequireResult require_parameter(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                                const SolveSettings& st, const RequireSpec& req) {
  const auto t0 = std::chrono::steady_clock::now();
  const Setting& ps = checked_parameter(spec, st, req);
  RequireResult out;
  // The scan, in parameter order.
  const int n = req.scan_points;
  const bool logscale = req.from > 0 && req.to / req.from >= 10;
  const std::vector<double> vs = scan_values(req, logscale);
  std::vector<RequireTrial> scan(n);
  if (req.design) {
    Integrator integ;
    for (int i = 0; i < n; ++i) scan[i] = trial(spec, params, data, st, req, vs[i], true, integ);
  } else {
    run_jobs(
        static_cast<std::size_t>(n), req.threads,
        [&](std::size_t i, Integrator& integ) { return trial(spec, params, data, st, req, vs[i], true, integ); },
        [&](std::size_t i, RequireTrial&& t) { scan[i] = std::move(t); }, [] { return false; });
  }
  out.trials = scan;

  // The switch: smallest → the first met scan point; largest → the last.
  int hit = -1;
  if (req.smallest) {
    for (int i = 0; i < n && hit < 0; ++i)
      if (scan[i].met) hit = i;
  } else {
    for (int i = n - 1; i >= 0 && hit < 0; --i)
      if (scan[i].met) hit = i;
  }
  Integrator integ;
  RequireTrial answer;
  if (hit >= 0) {
    out.found = true;
    const int miss = req.smallest ? hit - 1 : hit + 1;
    answer = scan[hit];
    if (miss < 0 || miss >= n) {
      out.at_bracket_end = true;
      out.other = std::nan("");
    } else {
      const double slope = std::abs(scan[hit].margin - scan[miss].margin) / std::abs(vs[hit] - vs[miss]);
      if (std::isfinite(slope) && slope > 0) out.resolution = st.roa.tol / slope;
      double good = vs[hit], bad = vs[miss];
      while (std::abs(good - bad) > req.tol) {
        const double mid = logscale ? std::sqrt(good * bad) : 0.5 * (good + bad);
        if (mid == good || mid == bad) break;
        RequireTrial t = trial(spec, params, data, st, req, mid, false, integ);
        out.trials.push_back(t);
        if (t.met) {
          good = mid;
          answer = t;
        } else {
          bad = mid;
        }
      }
      out.other = bad;
    }
    out.value = answer.value;
    out.status = answer.status;
  }

  check_monotone(spec, ps, st, req, out);
  for (const RequireTrial& t : out.trials) out.simulations += t.simulations;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace roasweep
