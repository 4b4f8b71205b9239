// The structure of seed 000's recoveries along the ROA' line, and whether a validated flow
// can take over where the first saturated arc ends (docs/certificates.md, "Saturated
// recoveries in corn syrup"). Measurements, not proofs: fixed-step RK4 on the model's own
// right-hand side (h·σ ≤ 0.2).
//
//   build/release/bench/roasweep_saturated_arcs MEDIUM BETA XL_MM XH_MM [S_MM_PER_S] [MODE]
//
// MODE `arcs` (default): for x0 = f·x_H and −f·x_L (f = 0.25, 0.5, 0.9, 0.99) every arc of
// constant saturation sign of ξ (+1, −1; 0 = unsaturated), its duration, the range of
// a′(q) = −d(F_m/m)/dw (the ball subsystem is cooperative where it is ≥ 0) and of w, and the
// time the run enters the certified neighbourhood (converged()). `scan`: one line per x0 on
// a 1 % grid of each side. `handover`: for x0 = 1, 2, 3, 3.4 mm, the reference state when ξ
// has fallen to (1 + δ)·αS at the end of the first arc, and prove_flow_enters
// (engine/validated_flow.h, the loop of FlCertifier::flow_model) from P-balls of radius r0
// around its ζ, in the Lyapunov norm W of M and in P; and |dζ/dx0|_P there. `corner`: the
// affine set model of pieces of the line through the corner (bench/corner_model.cpp) from
// FACTORS (comma list, default 1.02,1.1,1.3,1.6) times each side's certified bound;
// `jacobian`: flow_model's interval Jacobian over boxes around ζ0(XH_MM) against its
// variation at the boxes' corners.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/common.h"
#include "models/pm_certificate.h"

namespace rb = roasweep::bench;
using namespace roasweep;

namespace {

struct Arc {
  int sign = 0;
  double t0 = 0, t1 = 0, kmin = 1e300, kmax = -1e300, wmin = 1e300, wmax = -1e300;
  void add(double k, double w) {
    kmin = std::min(kmin, k);
    kmax = std::max(kmax, k);
    wmin = std::min(wmin, w);
    wmax = std::max(wmax, w);
  }
};

void print_arc(const Arc& a) {
  std::printf("    %+d  t %.4f..%.4f (%.4f s)  a'(q) in [%.4g, %.4g] 1/s^2  w in [%.3f, %.3f] mm\n",
              a.sign, a.t0, a.t1, a.t1 - a.t0, a.kmin, a.kmax, a.wmin * 1e3, a.wmax * 1e3);
}

void rk4(const pm::PmClosedLoop& L, double* s, double h) {
  double k1[4], k2[4], k3[4], k4[4], z[4];
  L.rhs(s, k1);
  for (int i = 0; i < 4; ++i) z[i] = s[i] + 0.5 * h * k1[i];
  L.rhs(z, k2);
  for (int i = 0; i < 4; ++i) z[i] = s[i] + 0.5 * h * k2[i];
  L.rhs(z, k3);
  for (int i = 0; i < 4; ++i) z[i] = s[i] + h * k3[i];
  L.rhs(z, k4);
  for (int i = 0; i < 4; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

int sat_sign(const pm::PmClosedLoop& L, const double* s) {
  const double lim = L.plant().p.alpha_per_s * L.plant().p.slew_rate_m_per_s;
  const double xi = L.saturation_argument(s);
  return xi > lim ? 1 : (xi < -lim ? -1 : 0);
}

struct Summary {
  int arcs = 0, changes = 0;
  bool conv = false;
  double t = 0, first_arc = 0;
  Arc all;
};

// One run from x0 until converged(), capture or t_max; every arc printed unless `quiet`.
Summary run(const pm::PmClosedLoop& L, double x0, double h, double t_max, bool quiet) {
  Summary sm;
  double s[4];
  L.initial_state(x0, s);
  Arc cur;
  cur.sign = sat_sign(L, s);
  if (!quiet) std::printf("  x0 = %+.4f mm\n", x0 * 1e3);
  double t = 0;
  while (t < t_max) {
    const double w = s[0] - s[2] + L.plant().d;
    double f[4];
    L.plant().magnet->accel(w, f);
    cur.add(-f[1], w);
    sm.all.add(-f[1], w);
    if (L.converged(s)) {
      sm.conv = true;
      break;
    }
    rk4(L, s, h);
    t += h;
    if (w < L.plant().p.capture_distance_m) break;
    const int sg = sat_sign(L, s);
    if (sg == cur.sign) continue;
    cur.t1 = t;
    if (cur.sign != 0 && ++sm.arcs == 1) sm.first_arc = t;
    ++sm.changes;
    if (!quiet && (cur.sign != 0 || cur.t1 - cur.t0 > 0.01)) print_arc(cur);
    cur = Arc{};
    cur.sign = sg;
    cur.t0 = t;
  }
  cur.t1 = sm.t = t;
  sm.arcs += cur.sign != 0;
  if (quiet) return sm;
  print_arc(cur);
  std::printf("    %s at t = %.4f s after %d saturated arcs; state (%.4g mm, %.4g mm/s, %.4g mm, %.4g mm/s)\n",
              sm.conv ? "converged (certified neighbourhood)" : "NOT converged", t, sm.arcs, s[0] * 1e3,
              s[1] * 1e3, s[2] * 1e3, s[3] * 1e3);
  return sm;
}

void scan(const pm::PmClosedLoop& L, double xl, double xh, double h) {
  for (int side : {1, -1})
    for (int i = 1; i < 100; ++i) {
      const double x0 = side * 0.01 * i * (side > 0 ? xh : xl);
      const Summary m = run(L, x0, h, 30.0, true);
      std::printf("%+8.4f mm: %s t %.3f s, %d arcs (%d sign changes), first arc ends %.4f s, "
                  "w [%.2f, %.2f] mm, min a' %.3g 1/s^2\n",
                  x0 * 1e3, m.conv ? "conv" : "NOT ", m.t, m.arcs, m.changes, m.first_arc,
                  m.all.wmin * 1e3, m.all.wmax * 1e3, m.all.kmin);
    }
}

// The reference state from x0 when ξ first falls to (1 + δ)αS (h steps), with the state
// from x0 + dx at the same time in `s2`; returns the time.
double to_arc_end(const pm::PmClosedLoop& L, double x0, double dx, double delta, double h, double* s,
                  double* s2) {
  const double lim = L.plant().p.alpha_per_s * L.plant().p.slew_rate_m_per_s;
  L.initial_state(x0, s);
  L.initial_state(x0 + dx, s2);
  double t = 0;
  while (t < 2 && L.saturation_argument(s) > lim * (1 + delta)) {
    rk4(L, s, h);
    rk4(L, s2, h);
    t += h;
  }
  return t;
}

void handover(const pm::PmClosedLoop& L, double h) {
  const pm::FlCertifier fc(L.plant(), L.gains());
  const auto r = fc.certify_detail();
  if (!r.high) return;
  const auto& proof = *r.high;
  const auto fm = fc.flow_model();
  const auto wc = validated::norm_certificate(lyapunov(fc.closed_loop().mid(), Mat::Identity(4, 4)));
  const Mat& P = proof.cert.P;
  const Vec ell = fc.ell();
  std::printf("sqrt(c) = %.3g (P units); xi's spread over a unit P-ball sqrt(l P^-1 l^T) = %.3g m/s^2\n",
              std::sqrt(proof.level), std::sqrt(ell.dot(P.inverse() * ell)));
  for (double x0 : {1e-3, 2e-3, 3e-3, 3.4e-3})
    for (double delta : {0.1, 0.01, 0.0, -0.01, -0.1, -0.3}) {
      double s[4], s2[4];
      const double t = to_arc_end(L, x0, 1e-7, delta, h, s, s2);
      const Vec4 z4 = L.fl_coordinates(s);
      const Vec zc = z4, dz = (L.fl_coordinates(s2) - z4) / 1e-7;
      std::printf("x0 %.1f mm, xi = %.2f alpha S at t = %.4f s, |dzeta/dx0|_P = %.3g /m:\n", x0 * 1e3,
                  1 + delta, t, std::sqrt(dz.dot(P * dz)));
      for (double r0 : {1e-12, 1e-9, 1e-7, 1e-6})
        for (int norm = wc ? 0 : 1; norm < 2; ++norm) {
          validated::FlowOptions fo;
          fo.h = 0.25 / L.stiffness_hint();
          fo.t_max = 10;
          fo.max_steps = 400000;
          fo.check_every = 4;
          fo.norm = norm == 0 ? &*wc : nullptr;
          const auto fr = validated::prove_flow_enters(fm, proof.cert, proof.level, zc, r0, fo);
          std::printf("    r0 %.0e %s: %s, %ld steps, entry %.3f s, e_max %.3g %s\n", r0, norm ? "P" : "W",
                      fr.proven ? "PROVEN" : "not proven", fr.steps, fr.t_enter, fr.e_max, fr.failed);
        }
    }
}

}  // namespace

// bench/corner_model.cpp
void corner_mode(const pm::PmClosedLoop& L, const std::vector<double>& factors);
void corner_jacobian(const pm::PmClosedLoop& L, double x0, const Mat4& N);

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s MEDIUM BETA XL_MM XH_MM [S_MM_PER_S] [arcs|scan|handover|corner [FACTORS]|jacobian]\n", argv[0]);
    return 2;
  }
  const double S = argc > 5 ? std::atof(argv[5]) * 1e-3 : 81.62e-3;
  const std::string mode = argc > 6 ? argv[6] : "arcs";
  const auto loop = rb::pm_loop(argv[1], std::atof(argv[2]), S);
  const auto& L = dynamic_cast<const pm::PmClosedLoop&>(*loop);
  const double xl = std::atof(argv[3]) * 1e-3, xh = std::atof(argv[4]) * 1e-3;
  const double h = 0.2 / std::max(L.plant().sigma, 100.0);
  std::printf("sigma = %.4g 1/s, alpha S = %.4g m/s^2, RK4 step h = %.3g s\n", L.plant().sigma,
              L.plant().p.alpha_per_s * S, h);
  if (mode == "scan") {
    scan(L, xl, xh, h);
  } else if (mode == "handover") {
    handover(L, h);
  } else if (mode == "corner") {
    corner_mode(L, rb::parse_list(argc > 7 ? argv[7] : "1.02,1.1,1.3,1.6"));
  } else if (mode == "jacobian") {  // x0 = XH_MM
    const pm::FlCertifier fc(L.plant(), L.gains());
    corner_jacobian(L, xh, lyapunov(fc.closed_loop().mid(), Mat::Identity(4, 4)));
  } else {
    for (double f : {0.25, 0.5, 0.9, 0.99}) {
      run(L, f * xh, h, 30.0, false);
      run(L, -f * xl, h, 30.0, false);
    }
  }
  return 0;
}
