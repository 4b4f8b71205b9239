// The cover of directions proving V̇ < 0 on an annulus (engine/validated_annulus_cover.h).
// Source of the expected values: a system whose largest level is known in closed form,
// ż = −z + k (u*ᵀz)² u* with V = |z|²: V̇ = −2|z|² + 2k (u*ᵀz)³, negative on
// {eps ≤ V ≤ c} exactly when √c < 1/k (the worst direction is u*, a direction no face
// centre of the cover lies on).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>

#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "engine/validated.h"
#include "engine/validated_annulus_cover.h"
#include "models/em_lead.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

using namespace roasweep;

namespace {

struct Cubic {
  int n;
  double k;
  Vec u;  // the worst direction, unit
  validated::LyapunovCertificate cert;
  validated::IMat M;
  std::vector<Interval> f0;

  Cubic(int dim, double gain) : n(dim), k(gain), u(dim), M(dim, dim), f0(dim, Interval(0.0)) {
    for (int i = 0; i < n; ++i) u(i) = std::cos(0.3 + 1.1 * i);
    u /= u.norm();
    for (int i = 0; i < n; ++i) M(i, i) = Interval(-1.0);
    const auto c = validated::prove_lyapunov(M, Mat::Identity(n, n));
    EXPECT_TRUE(c.has_value());
    cert = *c;
  }
  // R(t y)/t = t k (u*ᵀy)² u*
  validated::RayRemainder remainder() const {
    return [this](std::span<const Interval> y, const Interval& t, Interval* r) {
      Interval s(0.0);
      for (int i = 0; i < n; ++i) s += Interval(u(i)) * y[i];
      for (int i = 0; i < n; ++i) r[i] = t * Interval(k) * sqr(s) * Interval(u(i));
      return true;
    };
  }
  validated::PointDerivative vdot() const {
    return [this](const double* z) {
      const Eigen::Map<const Vec> Z(z, n);
      const double s = u.dot(Z);
      return -2.0 * Z.squaredNorm() + 2.0 * k * s * s * s;
    };
  }
  validated::AnnulusCoverResult prove(double c, bool refute = true) const {
    validated::AnnulusCoverOptions o;
    o.max_pieces = 200000;
    return validated::prove_annulus_decrease(cert, M, f0, 1e-8, c, remainder(), o,
                                             refute ? vdot() : validated::PointDerivative{});
  }
};

}  // namespace

// Proven just below the exact threshold c* = 1/k², refused just above it (V̇ > 0 at √c u*
// there: a piece dropped wrongly, or a bound not enclosing, would let it pass), in 2, 3 and
// 4 dimensions; refused with and without the early refutation.
// The em tests below: simulation (find_roa, the Integrator) for the intervals' convergence,
// the measured shares (docs/certificates.md) with their tolerance.
TEST(AnnulusCover, ProvesBelowAndRefusesAboveTheExactLevel) {
  for (int n : {2, 3, 4}) {
    const Cubic s(n, 2.0);
    const double cstar = 1.0 / (s.k * s.k);
    const auto below = s.prove(0.9 * cstar);
    EXPECT_TRUE(below.proven) << n << " tested " << below.tested;
    const auto above = s.prove(1.02 * cstar);
    EXPECT_FALSE(above.proven) << n;
    const auto above_full = s.prove(1.02 * cstar, false);
    EXPECT_FALSE(above_full.proven) << n;
    EXPECT_FALSE(above_full.refuted) << n;
  }
}

// The inner level matters only through f(0): with f(0) = 0 any eps > 0 is proven, with a
// constant offset f(0) = δ e1 the annulus must stay away from 0 (V̇ = −2|z|² + 2δ z1 + ...
// is positive at z = (δ/2) e1, V = δ²/4), so eps = δ²/16 is refused and eps = 16 δ² proven.
TEST(AnnulusCover, OffsetEquilibriumNeedsTheInnerLevel) {
  Cubic s(3, 2.0);
  const double d = 1e-4;
  s.f0[0] = Interval(d);
  validated::AnnulusCoverOptions o;
  o.max_pieces = 200000;
  EXPECT_TRUE(validated::prove_annulus_decrease(s.cert, s.M, s.f0, 16 * d * d, 0.05, s.remainder(), o).proven);
  EXPECT_FALSE(validated::prove_annulus_decrease(s.cert, s.M, s.f0, d * d / 16, 0.05, s.remainder(), o).proven);
}

// A budget too small refuses (no partial proof), and the bad inputs refuse.
TEST(AnnulusCover, BudgetAndBadInputsRefuse) {
  const Cubic s(4, 2.0);
  validated::AnnulusCoverOptions o;
  o.max_pieces = 8;  // the 8 faces only: near c* they must be bisected
  EXPECT_FALSE(validated::prove_annulus_decrease(s.cert, s.M, s.f0, 1e-8, 0.24, s.remainder(), o).proven);
  EXPECT_FALSE(validated::prove_annulus_decrease(s.cert, s.M, s.f0, 0.0, 0.1, s.remainder()).proven);
  EXPECT_FALSE(validated::prove_annulus_decrease(s.cert, s.M, s.f0, 0.2, 0.1, s.remainder()).proven);
  const validated::RayRemainder undefined = [](std::span<const Interval>, const Interval&, Interval*) {
    return false;
  };
  EXPECT_FALSE(validated::prove_annulus_decrease(s.cert, s.M, s.f0, 1e-8, 0.1, undefined).proven);
}

// ------------------------------------------------------------------ em models --

namespace {

std::shared_ptr<const em::LeadLoop> em_cover_loop(const std::string& name, const std::map<std::string, double>& num) {
  static FileDataSource data;
  const ModelSpec& spec = find_model(name);
  ParamValues v = default_params(spec);
  for (const auto& [k, x] : num) v.set_number(k, x * spec.find(k)->si_per_unit);
  const auto loop = spec.build(v, data)->close(0.0);
  return std::dynamic_pointer_cast<const em::LeadLoop>(loop);
}

}  // namespace

// A level of the converged set's Lyapunov function at which V̇ ≥ 0 at a point of E_c (found
// by sampling rays of the nonlinear loop's V̇, floating point) is refused by the prover; a
// small multiple of the converged set's level is proven. em1d defaults.
TEST(EmCover, LevelWhereVdotIsPositiveIsRefused) {
  const auto loop = em_cover_loop("em1d", {});
  ASSERT_TRUE(loop);
  const double eps = loop->lyapunov_level();
  ASSERT_GT(eps, 0.0);
  EXPECT_TRUE(loop->prove_certified_level(4 * eps));
  double s0[4];
  loop->equilibrium_state(s0);
  // rays in (x, v, i, xi) with physical scales 1 mm, 0.1 m/s, 0.1 A, 1e-5 m s
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  double c_bad = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4000; ++k) {
    const double d[4] = {1e-3 * g(rng), 0.1 * g(rng), 0.1 * g(rng), 1e-5 * g(rng)};
    double s[4];
    for (int i = 0; i < 4; ++i) s[i] = s0[i] + d[i];
    const double v1 = loop->lyapunov_value(s);
    // smallest level on this ray where V̇ ≥ 0 (levels 4^j eps)
    for (double c = eps; c < std::min(c_bad, 1e8 * eps); c *= 4) {
      const double t = std::sqrt(c / v1);
      for (int i = 0; i < 4; ++i) s[i] = s0[i] + t * d[i];
      if (loop->lyapunov_derivative(s) >= 0) {
        c_bad = c;
        break;
      }
    }
  }
  ASSERT_TRUE(std::isfinite(c_bad));
  EXPECT_FALSE(loop->prove_certified_level(c_bad));
  EXPECT_FALSE(loop->prove_certified_level(4 * c_bad));
}

// The opt-in cover proof (LeadLoop::certified_interval_cover) on em1d with the default
// unlimited drive and with the shipped sweeps' 0-12 V drive: never smaller than the norm
// bound's interval, inside the simulated ROA′ (find_roa, the model's search), its end points
// and interior points converge in simulation (the Integrator), and its share of ROA′ is at
// least the measured one less 0.01 (docs/certificates.md: [−0.289, 0.289] mm of
// [−2.294, 1.719], shares 0.126 / 0.168; with 0-12 V [−0.216, 0.216] of [−7.231, 2.875],
// 0.030 / 0.075).
TEST(EmCover, CoverIntervalConvergesAndItsShareAsMeasured) {
  struct Case {
    std::map<std::string, double> num;
    double min_low, min_high;
  };
  Integrator integ;
  IntegratorOptions io;
  const ModelSpec& spec = find_model("em1d");
  for (const Case& k : {Case{{}, 0.116, 0.158},
                        Case{{{"v_min", 0.0}, {"v_max", 12.0}}, 0.019, 0.065}}) {
    const auto loop = em_cover_loop("em1d", k.num);
    ASSERT_TRUE(loop);
    const auto base = loop->certified_interval();
    const auto ci = loop->certified_interval_cover(0);
    ASSERT_TRUE(base && ci);
    EXPECT_GE(ci->low, base->low);
    EXPECT_GE(ci->high, base->high);
    EXPECT_NE(ci->proof.find("cover of directions"), std::string::npos);
    RoaOptions ro;
    ro.tol = spec.default_tol;
    ro.scan_step = spec.default_scan_step;
    ro.scan_max = spec.default_scan_max;
    ro.certify = false;
    const RoaResult r = find_roa(*loop, integ, io, ro);
    EXPECT_LE(ci->low, r.low.boundary + ro.tol);
    EXPECT_LE(ci->high, r.high.boundary + ro.tol);
    EXPECT_GE(ci->low / r.low.boundary, k.min_low) << ci->low << " of " << r.low.boundary;
    EXPECT_GE(ci->high / r.high.boundary, k.min_high) << ci->high << " of " << r.high.boundary;
    for (double f : {-1.0, -0.7, -0.3, 0.2, 0.6, 1.0}) {
      const double x0 = f < 0 ? f * ci->low : f * ci->high;
      EXPECT_EQ(integ.run_displacement(*loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
    }
  }
}

// A lead that does not stabilise the linearisation (its gain's sign flipped) is refused by
// the cover proof too: no converged set, no interval.
TEST(EmCover, NonStabilisingGainIsRefused) {
  const auto loop = em_cover_loop("em1d", {});
  ASSERT_TRUE(loop);
  const ModelSpec& spec = find_model("em1d");
  em::Lead bad = params_from<em::Lead>(spec.params, default_params(spec));
  bad.gain_v_per_m = -bad.gain_v_per_m;
  const em::LeadLoop unstable(loop->plant(), bad, em::Drive{});
  EXPECT_FALSE(unstable.certified_interval_cover(0).has_value());
  EXPECT_FALSE(unstable.prove_certified_level(1e-12));
}
