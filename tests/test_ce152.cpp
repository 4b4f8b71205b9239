// Seed 003 (Dušek et al. 2023): the CE152 model (models/ce152.h) and its static
// identification (models/ce152_ident.h). Expected values cite the tables and equations of
// ../shared/seeds/003_ba2fbea5633a6095.txt; tolerances are the printed rounding unless stated.
#include "models/ce152.h"
#include "models/ce152_ident.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/error.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"

using namespace roasweep;
using namespace roasweep::ce152;

namespace {

std::unique_ptr<System> build(ParamValues v) {
  static FileDataSource data;
  return spec().build(v, data);
}

const CoilParams kMerStat00{3.300e-3, 79.21e-3, 5.973e-3};  // Table 4

}  // namespace

// (21b) R_L = R + R_s(1 + k_a k_s) = 3.5 + 0.25 (1 + 1333) = 337.0 Ω and k_A = k_a/R_L = 0.297
// (Table 2). SEED SLIP: Table 3 lists k_A = 0.287, which does not follow from Table 2.
TEST(Ce152, AmplifierGainFromTable2) {
  const Params p;
  EXPECT_NEAR(p.load_resistance_ohm(), 337.0, 0.05);
  EXPECT_NEAR(p.dc_gain_a_per_v(), 0.297, 5e-4);
  EXPECT_GT(std::abs(p.dc_gain_a_per_v() - 0.287), 0.009);
}

// Table 1: y = a x + b with a = 842.4561 V/m, b = 4.830 V gives 4.830 V at x = 0 and 0.028 V
// at x = −0.0057 m.
TEST(Ce152, SensorCalibrationTable1) {
  const Params p;
  EXPECT_NEAR(p.sensor_gain_v_per_m * 0.0 + p.sensor_offset_v, 4.830, 5e-4);
  EXPECT_NEAR(p.sensor_gain_v_per_m * p.x_min_m + p.sensor_offset_v, 0.028, 5e-4);
}

// (25): f(0) = l_c/√(l_c² + r_c²); f → 0 far below the coil; analytic derivatives match
// central differences (relative 1e-6).
TEST(Ce152, FunctionF25AndDerivatives) {
  const double lc = kMerStat00.coil_length_m, rc = kMerStat00.coil_radius_m;
  double f[4];
  f_derivs(0.0, lc, rc, f);
  EXPECT_NEAR(f[0], lc / std::hypot(lc, rc), 1e-15);
  f_derivs(-10.0, lc, rc, f);
  EXPECT_NEAR(f[0], 0.0, 1e-4);
  for (double x : {-0.5e-3, -2.85e-3, -5.0e-3}) {
    double fp[4], fm[4], f0[4];
    const double h = 1e-7;
    f_derivs(x + h, lc, rc, fp);
    f_derivs(x - h, lc, rc, fm);
    f_derivs(x, lc, rc, f0);
    for (int k = 0; k < 3; ++k) {
      const double fd = (fp[k] - fm[k]) / (2 * h);
      EXPECT_NEAR(f0[k + 1], fd, 1e-6 * std::abs(fd) + 1e-9) << "x = " << x << ", k = " << k;
    }
  }
}

// (27a): g = (L0/m) f f′ i_e² at the set point; the coil needs more current the farther the
// ball is (the force falls off with distance in the device range).
TEST(Ce152, EquilibriumCurrent27a) {
  Params p;
  const Plant pl = make_plant(p);
  double f[4];
  f_derivs(p.set_point_m, p.coil_length_m, p.coil_radius_m, f);
  EXPECT_NEAR(p.l0_h / p.mass_kg * f[0] * f[1] * pl.i_e * pl.i_e, p.g_m_per_s2, 1e-12);
  EXPECT_NEAR(pl.u_e, pl.i_e / p.dc_gain_a_per_v(), 1e-12);
  p.set_point_m = -1e-3;
  const double near = make_plant(p).i_e;
  p.set_point_m = -5e-3;
  const double far = make_plant(p).i_e;
  EXPECT_LT(near, far);
  EXPECT_GT(pl.a1, 0.0);  // open-loop unstable
}

// The exact (AutoDiff) closed-loop Jacobian at the equilibrium is A − BK: the feedback
// linearisation has the LQR loop's linearisation (relative 1e-8).
TEST(Ce152, FeedbackLinearisationHasLqrLinearisation) {
  const Plant pl = make_plant(Params{});
  const RowVec3 K = lqr_gain(pl, 1e-6);
  const FlLqrLoop loop(pl, K);
  double s[3], J[9];
  loop.initial_state(0.0, s);
  loop.jacobian(s, J);
  const Mat3 Acl = loop.closed_loop_matrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(J[i + 3 * j], Acl(i, j), 1e-8 * Acl.cwiseAbs().maxCoeff()) << i << "," << j;
  EXPECT_LT(eigenvalues(Mat(Acl)).real().maxCoeff(), 0.0);
  EXPECT_NEAR(loop.control(s), pl.u_e, 1e-12);
}

// Exactness away from the equilibrium: along the nonlinear rhs, dζ/dt = (A − BK) ζ (central
// differences of ζ(s) along f, relative 1e-6), also with quadratic drag k_x > 0.
TEST(Ce152, FeedbackLinearisationIsExact) {
  for (double drag : {0.0, 0.02}) {
    Params p;
    p.drag_kg_per_m = drag;
    const Plant pl = make_plant(p);
    const FlLqrLoop loop(pl, lqr_gain(pl, 1e-6));
    const Mat3 Acl = loop.closed_loop_matrix();
    const double states[3][3] = {{-2.0e-3, 0.03, 0.55}, {-4.1e-3, -0.05, 0.8}, {-1.5e-3, 0.01, 0.4}};
    for (const auto& s : states) {
      double f[3];
      loop.rhs(s, f);
      const double h = 1e-7;
      double sp[3], sm[3];
      for (int k = 0; k < 3; ++k) {
        sp[k] = s[k] + h * f[k];
        sm[k] = s[k] - h * f[k];
      }
      const Vec3 dz = (loop.fl_coordinates(sp) - loop.fl_coordinates(sm)) / (2 * h);
      const Vec3 want = Acl * loop.fl_coordinates(s);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(dz(k), want(k), 1e-6 * want.cwiseAbs().maxCoeff()) << "drag " << drag << " k " << k;
    }
  }
}

// ROA' about the mid-range set point at rho = 1e-6 with the FL controller: the pad side
// cannot extend beyond the device range (x_e − x_min = 2.85 mm); both sides are positive;
// no solver failures.
TEST(Ce152, RoaAboutSetPoint) {
  ParamValues v = default_params(spec());
  v.set_text("controller", "fl");
  const auto sys = build(v);
  const auto loop = sys->close(1e-6);
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;
  ro.scan_step = 1e-4;
  ro.scan_max = 6e-3;
  ro.tol = 1e-5;
  const RoaResult r = find_roa(*loop, integ, io, ro);
  EXPECT_LE(r.low.boundary, 2.85e-3 + ro.tol);
  EXPECT_GT(r.low.boundary, 1e-3);
  EXPECT_GT(r.high.boundary, 0.3e-3);
  EXPECT_LT(r.high.boundary, 2.85e-3);
  EXPECT_EQ(r.counts[Outcome::solver_failure], 0);
  std::printf("ce152 rho = 1e-6: ROA' = [-%.3f, %.3f] mm\n", r.low.boundary * 1e3, r.high.boundary * 1e3);
}

// An amplifier limit adds the two restart events and cannot enlarge the certified set.
TEST(Ce152, AmplifierLimits) {
  ParamValues v = default_params(spec());
  v.set_text("controller", "fl");
  v.set_number("u_max", 5.0);
  v.set_number("u_min", 0.0);
  const auto sys = build(v);
  const auto loop = std::dynamic_pointer_cast<const FlLqrLoop>(sys->close(1e-6));
  ASSERT_TRUE(loop);
  EXPECT_EQ(loop->events().size(), 5u);
  ParamValues vf = default_params(spec());
  vf.set_text("controller", "fl");
  const auto free = std::dynamic_pointer_cast<const FlLqrLoop>(build(vf)->close(1e-6));
  EXPECT_LE(loop->lyapunov_level(), free->lyapunov_level());
  v.set_number("u_max", 1.0);  // below u_e = 2.0 V
  EXPECT_THROW(build(v), InputError);
}

// Plain LQR (the default controller): the exact Jacobian at the equilibrium is A − BK, the
// certificate's Lyapunov function decreases along the NONLINEAR rhs on 50 boundary points,
// and a unknown controller name is an InputError.
TEST(Ce152Lqr, LinearisationAndCertificate) {
  for (double drag : {0.0, 0.02}) {
    Params p;
    p.drag_kg_per_m = drag;
    const Plant pl = make_plant(p);
    const LqrLoop loop(pl, lqr_gain(pl, 1e-6));
    double s0[3], J[9];
    loop.initial_state(0.0, s0);
    loop.jacobian(s0, J);
    const Mat3 Acl = loop.closed_loop_matrix();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(J[i + 3 * j], Acl(i, j), 1e-8 * Acl.cwiseAbs().maxCoeff());
    ASSERT_GT(loop.lyapunov_level(), 0.0);
    EXPECT_TRUE(loop.converged(s0));
    std::srand(11);
    const double sc[3] = {1e-3, 1e-1, 1e-1};
    for (int k = 0; k < 50; ++k) {
      double dir[3];
      for (double& d : dir) d = 2.0 * std::rand() / RAND_MAX - 1.0;
      double lo = 0, hi = 1, s[3];
      auto at = [&](double t) {
        for (int i = 0; i < 3; ++i) s[i] = s0[i] + t * dir[i] * sc[i];
      };
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        at(mid);
        (loop.converged(s) ? lo : hi) = mid;
      }
      at(lo);
      EXPECT_LT(loop.lyapunov_derivative(s), 0.0) << "drag " << drag << " direction " << k;
    }
  }
  ParamValues v = default_params(spec());
  v.set_text("controller", "pid");
  EXPECT_THROW(build(v), InputError);
}

// Plain LQR at rho = 1e-6 reaches further towards the coil than the FL law (which runs out
// of current there): measured, docs/models.md.
TEST(Ce152Lqr, RoaComparedWithFl) {
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;
  ro.scan_step = 1e-4;
  ro.scan_max = 6e-3;
  ro.tol = 1e-5;
  ro.check_interval = false;
  ParamValues v = default_params(spec());
  const RoaResult lqr = find_roa(*build(v)->close(1e-6), integ, io, ro);
  v.set_text("controller", "fl");
  const RoaResult fl = find_roa(*build(v)->close(1e-6), integ, io, ro);
  EXPECT_GT(lqr.high.boundary, fl.high.boundary + 0.5e-3);
  EXPECT_LE(lqr.low.boundary, 2.85e-3 + ro.tol);
  EXPECT_EQ(lqr.counts[Outcome::solver_failure], 0);
  std::printf("ce152 rho = 1e-6: LQR [-%.3f, %.3f] mm, FL [-%.3f, %.3f] mm\n", lqr.low.boundary * 1e3,
              lqr.high.boundary * 1e3, fl.low.boundary * 1e3, fl.high.boundary * 1e3);
}

TEST(Ce152, RejectsSetPositionOutsideRange) {
  ParamValues v = default_params(spec());
  v.set_number("set_position", -6e-3);
  EXPECT_THROW(build(v), InputError);
  v.set_number("set_position", 0.0);
  EXPECT_THROW(build(v), InputError);
  EXPECT_EQ(find_model("ce152").name, "ce152");
}

// ----------------------------------------------------------- static identification --

// Noise-free synthetic steady states (24, the protocol of §4.2.1) from MerStat00: the fit
// started at Table 3's initial l_c = 100 mm, r_c = 25 mm recovers the parameters (relative
// 1e-6) with STD (29a) ≈ 0.
TEST(Ce152Ident, RecoversParametersFromExactData) {
  const StaticModel m;
  const auto data = synthesize_steady_states(m, kMerStat00, SynthesisOptions{});
  ASSERT_EQ(data.size(), 24u);
  EXPECT_LT(mismatch_std(data, m, kMerStat00), 1e-12);
  const IdentResult r = identify_static(data, m, CoilParams{0.0, 0.100, 0.025});
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.p.l0_h, kMerStat00.l0_h, 1e-6 * kMerStat00.l0_h);
  EXPECT_NEAR(r.p.coil_length_m, kMerStat00.coil_length_m, 1e-6 * kMerStat00.coil_length_m);
  EXPECT_NEAR(r.p.coil_radius_m, kMerStat00.coil_radius_m, 1e-6 * kMerStat00.coil_radius_m);
  EXPECT_LT(r.std_m_per_s2, 1e-8);
}

// Robust spread (half the 16–84 % percentile range, relative to the truth) and median of
// each parameter over `runs` noisy synthetic data sets.
struct Spread {
  Vec3 median, half_range_rel;
  int fits = 0;
};
Spread monte_carlo(double noise_v, int runs) {
  const StaticModel m;
  std::vector<std::vector<double>> q(3);
  Spread out;
  for (int k = 0; k < runs; ++k) {
    SynthesisOptions o;
    o.noise_u_v = o.noise_y_v = noise_v;
    o.seed = 1000 + k;
    const IdentResult r =
        identify_static(synthesize_steady_states(m, kMerStat00, o), m, CoilParams{0.0, 0.100, 0.025});
    if (!r.converged) continue;
    ++out.fits;
    q[0].push_back(r.p.l0_h);
    q[1].push_back(r.p.coil_length_m);
    q[2].push_back(r.p.coil_radius_m);
  }
  const Vec3 truth(kMerStat00.l0_h, kMerStat00.coil_length_m, kMerStat00.coil_radius_m);
  for (int k = 0; k < 3; ++k) {
    std::sort(q[k].begin(), q[k].end());
    auto pct = [&](double f) { return q[k][static_cast<std::size_t>(f * (q[k].size() - 1))]; };
    out.median(k) = pct(0.5);
    out.half_range_rel(k) = 0.5 * (pct(0.84) - pct(0.16)) / truth(k);
  }
  return out;
}

// With noise on both voltages (σ_u = σ_y = 1 mV on the 1-s averages; 200 synthetic data
// sets): L0 and r_c are recovered without bias to within their spread, and l_c is far less
// well determined than L0 and r_c, as the paper found (Table 4: L0 spread 0.8 %, r_c 0.2 %,
// l_c 49 % across four data sets). Reason: l_c enters f only through the far end of the coil,
// (x − l_c)/√((x − l_c)² + r_c²) ≈ −1 + r_c²/(2 l_c²), a 0.3 % effect nearly constant over the
// 5.7 mm range, and nearly interchangeable with L0.
TEST(Ce152Ident, LcIsPoorlyDetermined) {
  const Spread s = monte_carlo(1e-3, 200);
  ASSERT_GE(s.fits, 190);
  std::printf("sigma 1 mV: relative half 16-84%% range L0 %.3g %%, l_c %.3g %%, r_c %.3g %%; medians %.4g mH, %.4g mm, %.4g mm\n",
              100 * s.half_range_rel(0), 100 * s.half_range_rel(1), 100 * s.half_range_rel(2),
              s.median(0) * 1e3, s.median(1) * 1e3, s.median(2) * 1e3);
  const Vec3 truth(kMerStat00.l0_h, kMerStat00.coil_length_m, kMerStat00.coil_radius_m);
  for (int k : {0, 2}) EXPECT_LT(std::abs(s.median(k) - truth(k)) / truth(k), s.half_range_rel(k)) << k;
  EXPECT_GT(s.half_range_rel(1), 10 * s.half_range_rel(0));
  EXPECT_GT(s.half_range_rel(1), 10 * s.half_range_rel(2));
  // Noise-free linearised standard errors at the truth show the same ordering.
  SynthesisOptions o;
  o.noise_u_v = o.noise_y_v = 1e-3;
  o.seed = 7;
  const IdentResult r = identify_static(synthesize_steady_states(StaticModel{}, kMerStat00, o),
                                        StaticModel{}, CoilParams{0.0, 0.100, 0.025});
  std::printf("one fit: STD %.3g m/s^2, |corr(L0, l_c)| = %.4f\n", r.std_m_per_s2, std::abs(r.correlation(0, 1)));
  EXPECT_GT(std::abs(r.correlation(0, 1)), 0.9);
}

TEST(Ce152Ident, RejectsTooFewSteadyStates) {
  std::vector<SteadyState> d(3, SteadyState{2.0, 2.4});
  EXPECT_THROW(identify_static(d, StaticModel{}, kMerStat00), InputError);
}
