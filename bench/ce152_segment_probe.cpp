// What limits the ce152 `lqr` loop's extension by segments of starts (docs/certificates.md,
// "ce152 `lqr`: the extension by segments"): at a point of the shipped ce152 sweep, for the
// default E_c and the cover's E_c, single pieces of the line at fractions of ROA′, proven (or
// not) as segments with the step, the steps used and the reason of a failure; and a
// floating-point RK4 run from there: when it enters E_c, its smallest current, its highest
// position and the largest P-log-norm of the point Jacobian on the way (not a proof).
//
//   build/release/bench/roasweep_certified_share ce152 STEPS probe lqr
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "engine/validated_segment.h"
#include "models/ce152.h"

namespace roasweep::bench {

namespace {

// The floating-point run from (x_e + x0, 0, i_e) (z = (x0 / 1 mm, 0, 0)): its entry time into
// {zᵀPz ≤ c} and the largest P-log-norm of the point Jacobian (central differences) on the
// way, with its integral.
void float_run(const ce152::LqrLoop& ll, double c, double x0, double h) {
  const auto fm = ll.flow_model();
  const auto cert = ll.flow_certificate();
  if (!cert) return;
  const Mat& P = cert->P;
  const Mat L = Eigen::LLT<Mat>(P).matrixL();
  const Mat Li = L.inverse();
  double z[3] = {x0 / 1e-3, 0.0, 0.0};
  double t = 0, mu_max = -INFINITY, mu_int = 0, imin = INFINITY, xmax = -INFINITY;
  const ce152::Vec3& sc = ll.lyapunov_scale();
  for (long k = 0; k < static_cast<long>(5.0 / h); ++k) {
    const Vec zv = Eigen::Map<const Vec>(z, 3);
    if (zv.dot(P * zv) <= c) break;
    imin = std::min(imin, ll.plant().i_e + z[2] * sc(2));
    xmax = std::max(xmax, ll.plant().p.set_point_m + z[0] * sc(0));
    Mat Jz(3, 3);
    for (int j = 0; j < 3; ++j) {
      double zp[3] = {z[0], z[1], z[2]}, zm[3] = {z[0], z[1], z[2]}, fp[3], fmn[3];
      const double d = 1e-7 * std::max(1.0, std::abs(z[j]));
      zp[j] += d;
      zm[j] -= d;
      fm.f_point(zp, fp);
      fm.f_point(zm, fmn);
      for (int i = 0; i < 3; ++i) Jz(i, j) = (fp[i] - fmn[i]) / (2 * d);
    }
    const Mat G = L.transpose() * Jz * Li.transpose();  // |u|_P = |Lᵀu|
    const double mu = Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (G + G.transpose())).eigenvalues().maxCoeff();
    mu_max = std::max(mu_max, mu);
    mu_int += h * mu;
    double k1[3], k2[3], k3[3], k4[3], a[3];
    fm.f_point(z, k1);
    for (int i = 0; i < 3; ++i) a[i] = z[i] + 0.5 * h * k1[i];
    fm.f_point(a, k2);
    for (int i = 0; i < 3; ++i) a[i] = z[i] + 0.5 * h * k2[i];
    fm.f_point(a, k3);
    for (int i = 0; i < 3; ++i) a[i] = z[i] + h * k3[i];
    fm.f_point(a, k4);
    for (int i = 0; i < 3; ++i) z[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    t += h;
  }
  std::printf("    float run x0=%.4f mm: enters at t=%.4g s, max mu_P %.4g /s, int mu_P dt %.3g, min i %.4g A "
              "(i_e %.4g), max x %.4g mm\n",
              x0 * 1e3, t, mu_max, mu_int, imin, ll.plant().i_e, xmax * 1e3);
}

void probe_target(const ce152::LqrLoop& ll, const char* name, const CertifiedInterval& ci, double xl, double xh) {
  const auto cert = ll.flow_certificate();
  if (!cert) {
    std::printf("  %s: no certificate\n", name);
    return;
  }
  const double c = ci.level_low;
  const auto fm = ll.flow_model();
  std::printf("  %s: bounds [-%.4f, %.4f] mm, level %.3g, stiffness %.4g /s\n", name, ci.low * 1e3, ci.high * 1e3, c,
              ll.stiffness_hint());
  for (int dir : {-1, 1}) {
    const double roa = dir < 0 ? xl : xh;
    for (double f : {0.25, 0.5, 0.75}) {
      const double s = f * roa;
      float_run(ll, c, dir * s, 0.05 / ll.stiffness_hint());
      // widths, steps (in 1/rate) and halvings in flight; env PROBE_FULL: all combinations
      const bool full = std::getenv("PROBE_FULL") != nullptr;
      for (double w : {1e-6, 1e-5, 1e-4}) {
        if (!full && w != 1e-5) continue;
        const Interval X = dir > 0 ? Interval(s, s + w) : Interval(-s - w, -s);
        for (const auto& [hs, split] :
             {std::pair{0.25, 0}, std::pair{0.05, 0}, std::pair{0.02, 0}, std::pair{0.05, 6}}) {
          if (!full && split > 0) continue;
          validated::FlowOptions fo;
          fo.h = hs / std::max(ll.stiffness_hint(), 1.0);
          fo.t_max = 5.0;
          fo.check_every = 4;
          fo.max_steps = 200000;
          const auto t0 = std::chrono::steady_clock::now();
          const auto fr = ll.prove_piece(fm, *cert, c, X, fo, split);
          const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          std::printf("  %s %c x0=%.4f mm (%.2f ROA') w=%g um h=%.2f/rate split %d: %s steps %ld (%ld halvings) "
                      "t_enter %.4g e_max %.3g (%.3f s)\n",
                      name, dir < 0 ? 'L' : 'H', s * 1e3, f, w * 1e6, hs, split, fr.proven ? "PROVEN" : fr.failed,
                      fr.steps, fr.splits,
                      fr.t_enter, fr.e_max, t);
        }
      }
    }
  }
}

}  // namespace

void ce152_probe(const ClosedLoop& loop, double xl, double xh) {
  const auto* ll = dynamic_cast<const ce152::LqrLoop*>(&loop);
  if (!ll) return;
  if (const auto ci = ll->certified_interval_cover(0)) probe_target(*ll, "cover E_c", *ci, xl, xh);
}

}  // namespace roasweep::bench
