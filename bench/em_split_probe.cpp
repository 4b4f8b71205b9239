// What stops the em loops' extension by segments of the cover's E_c on one side
// (docs/certificates.md, "The em loops' extension by segments"): the extension's pieces as
// LeadLoop::extend tries them on one side within its own budget (steps of the proven and of the refused pieces, how the side
// stopped), then single pieces at the side's bound with halving in flight, smaller steps and
// depths, each with the reason of a failure, the error bound against |s|_P and √c, and the
// time and the growth of the bound while the segment's ends lie on different sides of a
// drive corner.
//
//   build/release/bench/roasweep_certified_share emlimit MODEL KEY VALUE SIDE(-1|1) [STEPS]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "bench/common.h"
#include "models/em_lead.h"
#include "sweeps/run/point.h"

namespace roasweep::bench {

namespace {

struct Trace {
  double t_straddle = 0.0, e_straddle = 0.0, e_other = 0.0, t = 0.0, e = 0.0, s_norm = 0.0, z_norm = 0.0;
  int straddle_now = 0;
};

// One piece X with halvings up to `split` and the step hs/rate: the result and the trace.
void try_piece(const em::LeadLoop& ll, const validated::FlowModel& fm, const validated::LyapunovCertificate& cert,
               double c, const Interval& X, double hs, int split, long steps) {
  const Vec4 sc = ll.lyapunov_scale();
  double se[4];
  ll.equilibrium_state(se);
  const auto sat = [&](const Vec& z) {  // 0: linear, 1: saturated
    double s[4];
    for (int i = 0; i < 4; ++i) s[i] = se[i] + z(i) * sc(i);
    const double v = ll.voltage(s);
    return v <= 0.0 || v >= 12.0 ? 1 : 0;  // the drive of em_limit: 0–12 V
  };
  Trace tr;
  double t_last = 0.0, e_last = 0.0;
  validated::SegmentOptions so;
  so.flow.h = hs / std::max(ll.stiffness_hint(), 1.0);
  so.flow.t_max = 5.0;
  so.flow.check_every = 4;
  so.flow.max_steps = steps;
  so.branches = true;
  so.max_split = split;
  so.observe_part = [&](double, double) { t_last = -1.0; };
  so.observe = [&](double t, const Vec& z, const Vec& s, double e) {
    const int st = sat(z - s) != sat(z + s);
    if (t_last >= 0.0) {
      (st || tr.straddle_now ? tr.e_straddle : tr.e_other) += e - e_last;
      if (st || tr.straddle_now) tr.t_straddle += t - t_last;
    }
    tr.straddle_now = st;
    t_last = t, e_last = e;
    tr.t = t, tr.e = e;
    tr.s_norm = std::sqrt(s.dot(cert.P * s));
    tr.z_norm = std::sqrt(z.dot(cert.P * z));
  };
  const auto fr = ll.prove_segment(fm, cert, c, X, so);
  std::printf("    [%.4f, %.4f] mm h=%.3f/rate split %d: %s, %ld steps, %ld splits, e_max %.3g; last part at t %.4g s: "
              "e %.3g, |s|_P %.3g, |z~|_P %.3g vs sqrt(c) %.3g; straddling a corner %.4g s, e grown %.3g there, %.3g "
              "elsewhere\n",
              X.lo * 1e3, X.hi * 1e3, hs, split, fr.proven ? "PROVEN" : fr.failed, fr.steps, fr.splits, fr.e_max,
              tr.t, tr.e, tr.s_norm, tr.z_norm, std::sqrt(c), tr.t_straddle, tr.e_straddle, tr.e_other);
}

}  // namespace

void em_limit(const std::string& model, const std::string& key, double value, int dir, long budget) {
  const ModelSpec& spec = find_model(model);
  ParamValues v = default_params(spec);
  v.set_number("v_min", 0.0);
  v.set_number("v_max", 12.0);
  v.set_number(key, value);
  SolveSettings st = default_settings(spec);
  st.roa.certify = true;
  st.tuning.lo = 1e-10;
  st.roa.tol = 0.01e-3;
  Integrator integ;
  const PointResult r = solve_point(spec, v, data(), st, integ);
  const auto loop = spec.build(v, data())->close(r.tuning);
  const auto* ll = dynamic_cast<const em::LeadLoop*>(loop.get());
  const auto cc = ll->certified_interval_cover(0);
  if (!cc) return;
  const auto cert = ll->flow_certificate(ll->cover_matrix());
  const double c = cc->level_low, roa = dir < 0 ? r.roa.low.boundary : r.roa.high.boundary;
  const auto fm = ll->flow_model(true);
  // the extension's loop (LeadLoop::extend) on this side, logged
  const double room = dir > 0 ? ll->plant().x_high_m - ll->plant().set_point_m
                              : ll->plant().set_point_m - ll->plant().x_low_m;
  double b = dir < 0 ? cc->low : cc->high, w = std::max(1e-6, 0.05 * b);
  long used = 0, ok_steps = 0, bad_steps = 0, oks = 0, bads = 0;
  bool after_failure = false;
  const double h = em::LeadLoop::kSegmentStep / std::max(ll->stiffness_hint(), 1.0);
  while (w >= 1e-6 && b < room && used < budget) {
    validated::FlowOptions fo;
    fo.h = h;
    fo.t_max = 5.0;
    fo.check_every = 4;
    fo.max_steps = std::min<long>(static_cast<long>(fo.t_max / fo.h) + 1, budget - used);
    const double e = std::min(b + w, room);
    const Interval X = dir > 0 ? Interval(b, e) : Interval(-e, -b);
    const auto fr = ll->prove_piece(fm, *cert, c, X, true, fo);
    used += std::max<long>(fr.steps, 1);
    (fr.proven ? ok_steps : bad_steps) += fr.steps;
    ++(fr.proven ? oks : bads);
    if (fr.proven) b = e, w *= after_failure ? 1.0 : 2.0;
    else w *= 0.5;
    after_failure = !fr.proven;
  }
  std::printf("%s %s=%g side %d: ROA' %.3f mm, cover bound %.4f mm, extended %.4f mm (share %.3f); stopped by %s; "
              "%ld pieces proven in %ld steps, %ld refused in %ld steps\n",
              model.c_str(), key.c_str(), value, dir, roa * 1e3, (dir < 0 ? cc->low : cc->high) * 1e3, b * 1e3,
              b / roa, used >= budget ? "the budget" : "pieces below 1 um", oks, ok_steps, bads, bad_steps);
  for (double wp : {1e-6, 1e-5, 1e-4})
    for (auto [hs, split] : {std::pair{0.01, 0}, std::pair{0.01, 4}, std::pair{0.01, 8}, std::pair{0.002, 0},
                             std::pair{0.002, 4}}) {
      const Interval X = dir > 0 ? Interval(b, b + wp) : Interval(-b - wp, -b);
      try_piece(*ll, fm, *cert, c, X, hs, split, 200000);
    }
  std::fflush(stdout);
}

}  // namespace roasweep::bench
