// What limits the em loops' extension by validated integration (docs/certificates.md, "The
// em loops' extension by segments"): at a point of a shipped em sweep, for the default E_c
// and the cover's E_c, single pieces of the line at the certified bound and beyond, proven
// (or not) as a ball and as a segment of starts, with the step, the steps used and the reason
// of a failure; and the time a floating-point run from there takes to enter E_c.
//
//   build/release/bench/roasweep_certified_share emprobe
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <string>

#include "bench/common.h"
#include "engine/care.h"
#include "models/em_lead.h"
#include "sweeps/run/point.h"

namespace roasweep::bench {

namespace {

void lognorm_run(const em::LeadLoop& ll, const Mat4& P, double c, double x0);

void probe_target(const em::LeadLoop& ll, const char* name, const CertifiedInterval& ci, const Mat4& P,
                  double xl, double xh) {
  const auto cert = ll.flow_certificate(P);
  if (!cert) {
    std::printf("  %s: no certificate\n", name);
    return;
  }
  const double c = ci.level_low;
  const auto fm = ll.flow_model(), fmv = ll.flow_model(true);
  std::printf("  %s: bounds [-%.4f, %.4f] mm, level %.3g\n", name, ci.low * 1e3, ci.high * 1e3, c);
  for (double x0 : {-2 * ci.low, 2 * ci.high, -0.25 * xl, 0.25 * xh, -0.5 * xl, 0.5 * xh}) lognorm_run(ll, P, c, x0);
  if (std::getenv("PROBE_RUNS_ONLY")) return;
  for (int dir : {-1, 1}) {
    const double b = dir < 0 ? ci.low : ci.high, roa = dir < 0 ? xl : xh;
    for (double f : {2.0, 0.1 * roa / b, 0.25 * roa / b, 0.5 * roa / b}) {
      for (double w : {1e-5, 1e-4, 1e-3}) {
        const double s = f * b;
        const Interval X = dir > 0 ? Interval(s, s + w) : Interval(-s - w, -s);
        for (int seg = 1; seg < 2; ++seg) {
          for (double hs : {0.05, 0.01, 0.002}) {
            validated::FlowOptions fo;
            fo.h = hs / std::max(ll.stiffness_hint(), 1.0);
            fo.t_max = 5.0;
            fo.check_every = 4;
            fo.max_steps = 100000;
            const auto t0 = std::chrono::steady_clock::now();
            const auto fr = ll.prove_piece(seg == 1 ? fmv : fm, *cert, c, X, seg == 1, fo);
            const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::printf("  %s %c x0=%.4f mm (%.2f b, %.3f ROA') w=%g um %s h=%.2f/rate: %s steps %ld t_enter %.4g e_max %.3g"
                        " (%.3f s)\n",
                        name, dir < 0 ? 'L' : 'H', s * 1e3, f, s / roa, w * 1e6, seg ? "segment" : "ball", hs,
                        fr.proven ? "PROVEN" : fr.failed, fr.steps, fr.t_enter, fr.e_max, t);
            }
          if (w == 0.0) break;
        }
      }
    }
  }
}

// The log-norm of the loop's Jacobian along a floating-point run from x0 (RK4, step
// 0.01/rate) until inside {zᵀPz ≤ c}, in several norms: its maximum and its integral (the
// exponent of the error bound's growth), and the time the drive is saturated.
void lognorm_run(const em::LeadLoop& ll, const Mat4& P, double c, double x0) {
  const Vec4 sc = ll.lyapunov_scale();
  Mat4 Jc;
  double s0[4];
  ll.equilibrium_state(s0);
  ll.jacobian(s0, Jc.data());
  const Mat4 Acl = sc.asDiagonal().inverse() * Jc * sc.asDiagonal();
  Mat4 Asat = Acl;
  Asat(2, 0) = 0.0;
  Asat(2, 3) = 0.0;  // the drive saturated: v constant
  const double re = eigenvalues(Asat).real().maxCoeff();
  std::vector<std::pair<const char*, Mat>> norms = {{"P", P}, {"I", Mat::Identity(4, 4)}};
  for (double a : {1.0, 3.0, 10.0}) {
    static char names[3][32];
    const int k = a == 1.0 ? 0 : (a == 3.0 ? 1 : 2);
    std::snprintf(names[k], sizeof names[k], "Wsat%g", a);
    norms.push_back({names[k], lyapunov(Mat(Asat - (re + a) * Mat4::Identity()), Mat::Identity(4, 4))});
  }
  std::vector<double> integ(norms.size(), 0.0), mx(norms.size(), -1e300);
  double s[4];
  ll.initial_state(x0, s);
  const double h = 0.01 / ll.stiffness_hint();
  double t = 0, tsat = 0;
  for (; t < 2.0; t += h) {
    Vec4 z;
    for (int i = 0; i < 4; ++i) z(i) = (s[i] - s0[i]) / sc(i);
    if (z.dot(P * z) <= c) break;
    Mat4 J;
    ll.jacobian(s, J.data());
    const Mat4 Jz = sc.asDiagonal().inverse() * J * sc.asDiagonal();
    if (J(2, 0) == 0.0) tsat += h;
    for (std::size_t n = 0; n < norms.size(); ++n) {
      const Mat L = Eigen::LLT<Mat>(norms[n].second).matrixL();
      const Mat Li = L.inverse();
      const Mat S = Li * (Jz.transpose() * norms[n].second + norms[n].second * Jz) * Li.transpose();
      const double mu = 0.5 * symmetric_eigenvalues(S).maxCoeff();
      integ[n] += mu * h;
      mx[n] = std::max(mx[n], mu);
    }
    double k[4][4], tmp[4];
    ll.rhs(s, k[0]);
    for (int st = 1; st < 4; ++st) {
      const double f = st == 3 ? h : 0.5 * h;
      for (int i = 0; i < 4; ++i) tmp[i] = s[i] + f * k[st - 1][i];
      ll.rhs(tmp, k[st]);
    }
    for (int i = 0; i < 4; ++i) s[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
  }
  std::printf("    run x0=%.4f mm: enters after %.4f s (saturated %.4f s); open-loop max Re %.3g /s;", x0 * 1e3, t, tsat, re);
  for (std::size_t n = 0; n < norms.size(); ++n)
    std::printf(" %s: max mu %.3g, int %.3g;", norms[n].first, mx[n], integ[n]);
  std::printf("\n");
}

}  // namespace

void em_probe(const std::string& model, const std::string& key, double value) {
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
  const double xl = r.roa.low.boundary, xh = r.roa.high.boundary;
  std::printf("%s %s=%g: ROA' [-%.3f, %.3f] mm, stiffness %.3g /s\n", model.c_str(), key.c_str(), value, xl * 1e3,
              xh * 1e3, ll->stiffness_hint());
  if (const auto ci = ll->certified_interval(); ci && !std::getenv("PROBE_COVER_ONLY"))
    probe_target(*ll, "default", *ci, ll->lyapunov_matrix(), xl, xh);
  if (const auto cc = ll->certified_interval_cover(0)) probe_target(*ll, "cover", *cc, ll->cover_matrix(), xl, xh);
  std::fflush(stdout);
}

}  // namespace roasweep::bench
