// The plain-LQR loop's bounds over ranges of x shared by its proofs
// (models/ce152_lqr_certificate.cpp, models/ce152_lqr_certificate_flow.cpp): f of (25) and its
// derivatives, c = L0 f f′/m, q = 1/L, e = 2mc/L and their derivatives, in outward-rounded
// interval arithmetic.
#pragma once
#include <array>

#include "engine/interval.h"
#include "models/ce152.h"

namespace roasweep::ce152::lqr_bounds {

using I3 = std::array<Interval, 3>;

// φ(w) = w/√(w² + r²) and φ′ … φ‴ over an interval of w: φ is increasing and φ′ even and
// decreasing in |w|, so their ranges come from the ends; φ″, φ‴ in plain interval arithmetic.
inline void phi4(const Interval& w, double r, Interval o[4]) {
  const Interval r2 = sqr(Interval(r));
  auto val = [&](double x) { return Interval(x) / sqrt(sqr(Interval(x)) + r2); };
  auto der = [&](double x) {
    const Interval q = sqr(Interval(x)) + r2;
    return r2 / (q * sqrt(q));
  };
  o[0] = Interval(val(w.lo).lo, val(w.hi).hi);
  o[1] = Interval(der(w.mag()).lo, der(w.mig()).hi);
  const Interval q = sqr(w) + r2, q32 = q * sqrt(q);
  o[2] = -(Interval(3.0) * r2 * w) / (q32 * q);
  o[3] = Interval(3.0) * r2 * (Interval(4.0) * sqr(w) - r2) / (q32 * sqr(q));
}

// The plant's constants as intervals.
struct Consts {
  Interval m, g, ka, RL, kappa, l0, l1, xe, ie, ue;
  I3 K, lam;  // the gain; ∂λ/∂δ = (−k_a K1, −k_a K2, −k_a K3 − R_L)
};

inline Consts consts_of(const Plant& pl, const RowVec3& K) {
  const Params& p = pl.p;
  Consts k;
  k.m = Interval(p.mass_kg);
  k.g = Interval(p.g_m_per_s2);
  k.ka = Interval(p.amp_gain);
  k.RL = Interval(p.coil_resistance_ohm) +
         Interval(p.sense_resistance_ohm) * (Interval(1.0) + Interval(p.amp_gain) * Interval(p.loop_gain));
  k.kappa = Interval(p.drag_kg_per_m) / k.m;
  k.l0 = Interval(p.l0_h);
  k.l1 = Interval(p.l1_h);
  k.xe = Interval(p.set_point_m);
  k.ie = Interval(pl.i_e);
  k.ue = Interval(pl.u_e);
  for (int j = 0; j < 3; ++j) {
    k.K[j] = Interval(K(j));
    k.lam[j] = -(k.ka * k.K[j]);
  }
  k.lam[2] -= k.RL;
  return k;
}

// c, c′, c″, q = 1/L, q′, e = 2mc/L, e′ over every x of X (the hull over `pieces` equal parts).
struct XBounds {
  Interval c[3], q, dq, e, de;
};

inline XBounds x_bounds(const Params& p, const Consts& k, const Interval& X, int pieces = 1) {
  XBounds b;
  const Interval kc = k.l0 / k.m;
  for (int n = 0; n < pieces; ++n) {
    const double lo = n == 0 ? X.lo : X.lo + (X.hi - X.lo) * n / pieces;
    const double hi = n == pieces - 1 ? X.hi : X.lo + (X.hi - X.lo) * (n + 1) / pieces;
    const Interval Xp(lo, hi);
    Interval a[4], bb[4], f[4];
    phi4(Xp, p.coil_radius_m, a);
    phi4(Xp - Interval(p.coil_length_m), p.coil_radius_m, bb);
    for (int j = 0; j < 4; ++j) f[j] = a[j] - bb[j];
    XBounds t;
    t.c[0] = kc * f[0] * f[1];
    t.c[1] = kc * (sqr(f[1]) + f[0] * f[2]);
    t.c[2] = kc * (Interval(3.0) * f[1] * f[2] + f[0] * f[3]);
    const Interval L = k.l1 + k.l0 * sqr(f[0]);
    const Interval dL = Interval(2.0) * k.l0 * f[0] * f[1];  // L′ = 2 L0 f f′ = 2mc
    t.q = Interval(1.0) / L;
    t.dq = -dL / sqr(L);
    t.e = dL / L;
    t.de = Interval(2.0) * k.m * (t.c[1] * L - t.c[0] * dL) / sqr(L);
    if (n == 0) {
      b = t;
      continue;
    }
    for (int j = 0; j < 3; ++j) b.c[j] = hull(b.c[j], t.c[j]);
    b.q = hull(b.q, t.q), b.dq = hull(b.dq, t.dq), b.e = hull(b.e, t.e), b.de = hull(b.de, t.de);
  }
  return b;
}

}  // namespace roasweep::ce152::lqr_bounds
