// The plants of a magnet_scale range for the cell certificate (models/pm_cell_certificate.h,
// "magnet_scale"): the enclosures of kC, of the equilibrium distance d and of a′(0) over
// every k of the range, in outward-rounded interval arithmetic.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/error.h"
#include "engine/polyfit.h"
#include "models/pm_cell_certificate.h"

namespace roasweep::pm {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

// F_m/m = kC p′/p² over w (p the fitted 1/B²), enclosed for every kC in `coef`.
Interval force(const MagnetModel& m, const Interval& coef, const Interval& w) {
  Interval pv[2];
  m.inv_b2().eval_derivs(w, pv, 2);
  return coef * (pv[1] / sqr(pv[0]));
}

// (p′/p²)′ < 0 on w (the force decreases with distance), bisected up to 6 times.
bool force_decreasing(const MagnetModel& m, const Interval& w, int depth = 0) {
  Interval pv[3];
  m.inv_b2().eval_derivs(w, pv, 3);
  const Interval ip = Interval(1.0) / pv[0];
  const Interval slope = pv[2] * sqr(ip) - Interval(2.0) * sqr(pv[1]) * sqr(ip) * ip;
  if (slope.hi < 0) return true;
  if (depth >= 6) return false;
  const double c = w.mid();
  return force_decreasing(m, Interval(w.lo, c), depth + 1) && force_decreasing(m, Interval(c, w.hi), depth + 1);
}

}  // namespace

Interval FlCertifier::family_a(const Interval& q, const Interval& direct) const {
  // a(q) = g − kC F̂(q + d) with kC F̂(d) = g + ε (ε = −a(0), |ε| ≤ a0_eps), so
  //   a(q) = (g + ε)(1 − ρ(q, d)) − ε,   ρ(q, d) = F̂(q + d)/F̂(d),
  // which depends on kC only through d; 1 − ρ(q, ·) over d ∈ D by its mean-value form about
  // the midpoint dm (ρ_d vanishes at q = 0: the enclosure's width is O(ΔD (|q| + ΔD)) where
  // the direct one's is O(ΔD)):
  //   1 − ρ(q, D) ⊂ 1 − ρ(q, dm) − ρ_d(q, D)(D − dm),  ρ_d = (F̂′(q+d) F̂(d) − F̂(q+d) F̂′(d))/F̂(d)².
  const ScaledPolynomial& poly = plant_.magnet->inv_b2();
  auto fhat = [&](const Interval& w, Interval* f1) {
    Interval pv[3];
    poly.eval_derivs(w, pv, 3);
    const Interval ip = Interval(1.0) / pv[0];
    *f1 = pv[2] * sqr(ip) - Interval(2.0) * sqr(pv[1]) * sqr(ip) * ip;
    return pv[1] * sqr(ip);
  };
  const Interval dm(d_.mid());
  Interval f1m, f1qm, f1D, f1qD;
  const Interval Fm = fhat(dm, &f1m), Fqm = fhat(q + dm, &f1qm);
  const Interval FD = fhat(d_, &f1D), FqD = fhat(q + d_, &f1qD);
  if (!(FD.lo > 0) || !(Fm.lo > 0)) return direct;
  const Interval rho_d = (f1qD * FD - FqD * f1D) / sqr(FD);
  const Interval h = Interval(1.0) - Fqm / Fm - rho_d * (d_ - dm);
  const Interval eps(-family_eps_, family_eps_);
  const Interval a = (g_ + eps) * h - eps;
  // Both enclose every a(q) of the family, so they meet; if rounding says otherwise, the
  // direct enclosure alone.
  return disjoint(a, direct) || !a.is_finite() ? direct : intersect(a, direct);
}

MagnetFamily magnet_family(const Plant& nominal, const Interval& k, const Interval& sigma, double stroke_m) {
  MagnetFamily f;
  const Params& p0 = nominal.p;
  auto plant_at = [&](double kk) {
    Params p = p0;
    p.magnet_scale = kk;
    return make_plant(p, nominal.magnet->rescaled(p));
  };
  std::vector<Plant> ends;
  try {
    for (double kk : {k.lo, k.hi}) ends.push_back(plant_at(kk));
    f.mid = plant_at(0.5 * (k.lo + k.hi));
  } catch (const InputError& e) {
    f.refused = e.what();
    return f;
  }
  f.mid.sigma = sigma.mid();
  // kC: the real k C for every k of the range, and the stored (floating-point) kC of every
  // plant of it, which lies between the stored values at the ends (coefficient_for is
  // non-decreasing in k).
  const Interval chi(p0.susceptibility);
  const Interval C = chi / (Interval(1.0) + chi / Interval(3.0)) /
                     (Interval(2.0) * Interval(p0.density_kg_per_m3) * Interval(p0.mu0));
  Interval coef = hull(k * C, Interval(ends[0].magnet->coefficient(), ends[1].magnet->coefficient()));
  // d: kC F̂(d_a) > g and kC F̂(d_b) < g for every kC of the range and F̂ decreasing on
  // [d_a, d_b], so each plant of the range has exactly one equilibrium there. d_a, d_b lie
  // 1e-9 m beyond the stored equilibria of the ends (make_plant's root, to 1e-12 m).
  const MagnetModel& m = *nominal.magnet;
  const Interval g(p0.g_m_per_s2);
  const double da = std::min(ends[0].d, ends[1].d) - 1e-9, db = std::max(ends[0].d, ends[1].d) + 1e-9;
  const Interval D(da, db);
  if (!(da > m.w_min() && db < m.w_max()) || !(force(m, coef, Interval(da)).lo > g.hi) ||
      !(force(m, coef, Interval(db)).hi < g.lo) || !force_decreasing(m, D)) {
    f.refused = "the equilibrium distance d for k in [" + num(k.lo) + ", " + num(k.hi) +
                "] is not proven unique in [" + mm(da) + ", " + mm(db) + "] mm";
    return f;
  }
  // a′(0) = −kC (p′/p²)′(d) over the enclosures of kC and d, joined with the stored a′(0)
  // of the ends and the middle, and widened by 1e-9 of itself (the floating-point a′(0) of
  // a plant of the range against the real one at its stored d).
  const FlCertifier probe(f.mid, RowVec4::Zero(), stroke_m,
                          FlCertifier::Enclosure{sigma, Interval(f.mid.a1), D, coef});
  Interval ad[2];
  probe.a_derivs(Interval(0.0), ad, 1);
  Interval a1 = hull(hull(ad[1], Interval(ends[0].a1)), hull(Interval(ends[1].a1), Interval(f.mid.a1)));
  a1 = a1 + Interval(-1e-9, 1e-9) * Interval(a1.mag());
  if (!(a1.lo > 0)) {
    f.refused = "a'(0) is not proven positive for k in [" + num(k.lo) + ", " + num(k.hi) + "]";
    return f;
  }
  // |a(0)| of a plant of the range: its stored d is make_plant's root of the floating-point
  // force balance (Brent to 1e-12 m), taken within 1e-10 m of the real root, where |a′| ≤ a1.hi.
  f.enc = FlCertifier::Enclosure{sigma, a1, D, coef, (Interval(a1.hi) * Interval(2e-10)).hi};
  f.ok = true;
  return f;
}

}  // namespace roasweep::pm
