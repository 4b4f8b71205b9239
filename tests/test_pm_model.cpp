// Seed 000 model: the magnet fit, the equilibrium, the servo, the exact Jacobian and the
// feedback linearisation (models/pm_levitation.h).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/error.h"
#include "engine/integrator.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

// The order-5 fit of 1/B² reproduces the shipped samples (relative
// error of B below 1e-3 over 15–50 mm).
TEST(MagnetFit, ReproducesFieldSamples) {
  const pm::Plant plant = pm_plant();
  const Table t = read_csv("data:magnet_axial_field.csv");
  double worst = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const double w = t.number(i, 0) * 1e-3, b = t.number(i, 1);
    worst = std::max(worst, std::abs(plant.magnet->field(w) - b) / b);
  }
  EXPECT_LT(worst, 1e-3);
  // Scaling makes the least-squares problem well conditioned (raw Vandermonde in metres
  // would be ~1e20).
  EXPECT_LT(plant.magnet->inv_b2().vandermonde_condition(), 1e3);
}

// data/README.md: Br was chosen so that this pipeline gives d = 35.33 mm (seed 000, Fig. 3)
// and a'(0) ≈ 1344 s⁻².
TEST(MagnetFit, EquilibriumAndSlope) {
  const pm::Plant plant = pm_plant();
  EXPECT_NEAR(plant.d * 1e3, 35.33, 0.005);
  EXPECT_NEAR(plant.a1, 1344.0, 1.0);
  double a[4];
  plant.a_derivs(0.0, a);
  EXPECT_NEAR(a[0], 0.0, 1e-9);  // a(0) = 0 by definition of d
}

// d is the root of F_m(d)/m = g to the tolerance make_plant asks of brent_root (1e-12 m):
// checked against plain bisection of the same function down to adjacent doubles (an
// independent root finder), over Fig. 7's range of magnet scales.
TEST(MagnetFit, EquilibriumIsTheRootToItsTolerance) {
  for (double k : {0.2, 1.0, 4.0}) {
    pm::Params p;
    p.magnet_scale = k;
    const pm::Plant plant = pm_plant(p);
    const auto f = [&](double w) { return plant.magnet->accel(w) - p.g_m_per_s2; };
    double lo = plant.d - 1e-6, hi = plant.d + 1e-6;
    ASSERT_LT(f(lo) * f(hi), 0) << k;
    while (std::nextafter(lo, hi) < hi) {
      const double mid = 0.5 * (lo + hi);
      if (mid == lo || mid == hi) break;
      (f(mid) * f(lo) > 0 ? lo : hi) = mid;
    }
    EXPECT_NEAR(plant.d, lo, 0.5e-12) << "k = " << k;
  }
}

// Derivatives of F_m/m against central differences of the function itself (independent of
// the analytic formulas); step 1e-5 m, tolerances from the O(h²) truncation.
TEST(MagnetFit, AnalyticDerivativesMatchFiniteDifferences) {
  const pm::Plant plant = pm_plant();
  for (double w : {0.02, 0.03, 0.04, 0.06}) {
    double f[4], fp[4], fm[4];
    const double h = 1e-5;
    plant.magnet->accel(w, f);
    plant.magnet->accel(w + h, fp);
    plant.magnet->accel(w - h, fm);
    for (int k = 0; k < 3; ++k) {
      const double fd = (fp[k] - fm[k]) / (2 * h);
      EXPECT_NEAR(f[k + 1], fd, 1e-5 * std::abs(f[k + 1]) + 1e-9) << "derivative " << k + 1 << " at w=" << w;
    }
  }
}

// Magnet scale k multiplies F_m: at the k = 1 equilibrium the force of k = 2 is twice g.
TEST(MagnetFit, MagnetScaleMultipliesForce) {
  pm::Params p1, p2;
  p2.magnet_scale = 2.0;
  const pm::Plant a = pm_plant(p1), b = pm_plant(p2);
  EXPECT_NEAR(b.magnet->accel(a.d), 2.0 * 9.806, 1e-9);
  EXPECT_GT(b.d, a.d);  // a stronger magnet levitates further away
}

TEST(MagnetFit, NoEquilibriumIsInputError) {
  pm::Params p;
  p.magnet_scale = 200.0;  // F_m/m > g over the whole 15–50 mm data range
  EXPECT_THROW(pm_plant(p), InputError);
}

// Servo eq. (2) alone under a constant 30 mm command (Fig. 4): while saturated,
// v̇_y = −α v_y + αS, so v_y = S (1 − e^{−αt}) and y = S (t − (1 − e^{−αt})/α) exactly:
// the step response rises at slope S.
namespace {
class ServoStep final : public ClosedLoop {
 public:
  explicit ServoStep(pm::Params p, double u) : p_(p), u_(u) {}
  int dim() const override { return 2; }
  void rhs(const double* s, double* ds) const override {
    ds[0] = s[1];
    ds[1] = pm::servo_accel(p_, s[0], s[1], u_);
  }
  std::span<const EventSpec> events() const override { return {}; }
  void event_functions(const double*, double*) const override {}
  bool converged(const double*) const override { return false; }
  std::string describe_convergence() const override { return "never"; }
  void initial_state(double, double* s) const override { s[0] = s[1] = 0; }
  double stiffness_hint() const override { return 100; }
 private:
  pm::Params p_;
  double u_;
};
}  // namespace

TEST(Servo, SaturatedStepRisesAtSlewRate) {
  pm::Params p;
  const double S = p.slew_rate_m_per_s, al = p.alpha_per_s;
  ServoStep loop(p, 0.030);
  Integrator integ;
  IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  o.horizon_s = 0.3;  // saturated until y ≈ 27 mm (t ≈ 0.35 s) for these parameters
  o.method = Method::bdf;
  std::vector<std::array<double, 3>> samples;
  SampleObserver obs{0.01, [&](double t, const double* x) { samples.push_back({t, x[0], x[1]}); }};
  integ.run_displacement(loop, 0.0, o, &obs);
  ASSERT_GT(samples.size(), 20u);
  for (const auto& [t, y, vy] : samples) {
    const double e = std::exp(-al * t);
    EXPECT_NEAR(y, S * (t - (1 - e) / al), 1e-9) << "t=" << t;
    EXPECT_NEAR(vy, S * (1 - e), 1e-9) << "t=" << t;
  }
  // Slope of y between 0.2 s and 0.3 s is S (to e^{-α·0.2} ≈ 1.5e-6 relative).
  const auto& a = samples[20];
  const auto& b = samples[30];
  EXPECT_NEAR((b[1] - a[1]) / (b[0] - a[0]), S, 1e-5 * S);
}

// The exact Jacobian (forward AD) against central differences of the right-hand side.
TEST(ClosedLoop, JacobianMatchesFiniteDifferences) {
  const pm::Plant plant = pm_plant();
  const pm::PmClosedLoop loop(plant, pm::lqr_gains(plant.a1, plant.sigma, plant.p, 1e-6).K);
  const double s[4] = {1.2e-3, -0.01, 0.4e-3, 0.02};
  double J[16];
  loop.jacobian(s, J);
  for (int j = 0; j < 4; ++j) {
    const double h = 1e-7;
    double sp[4], sm[4], fp[4], fm[4];
    std::copy(s, s + 4, sp);
    std::copy(s, s + 4, sm);
    sp[j] += h;
    sm[j] -= h;
    loop.rhs(sp, fp);
    loop.rhs(sm, fm);
    for (int i = 0; i < 4; ++i) {
      const double fd = (fp[i] - fm[i]) / (2 * h);
      EXPECT_NEAR(J[i + 4 * j], fd, 1e-5 * std::abs(fd) + 1e-6) << "J(" << i << "," << j << ")";
    }
  }
}

// Feedback linearisation exactness (seed 000 §III-B): in the unsaturated region the
// nonlinear closed loop, mapped to ζ = (x, v_x, ỹ, ṽ_y) by (9), follows ζ(t) = e^{(A−BK)t} ζ(0)
// of the linear closed loop (6)+(7). With the printed sign of the last term of (10) it
// does not (error of the order of the neglected (a″/a′)(v_x − v_y)² term).
namespace {
double fl_error(bool printed_sign, double* max_xi_ratio) {
  const pm::Plant plant = pm_plant();
  const pm::PmClosedLoop loop(plant, pm::lqr_gains(plant.a1, plant.sigma, plant.p, 1e-6).K,
                              printed_sign);
  const Mat4 Acl = loop.closed_loop_matrix();
  Integrator integ;
  IntegratorOptions o;
  o.rtol = 1e-11;
  o.atol = 1e-15;
  o.horizon_s = 0.5;
  o.early_stop = false;
  o.method = Method::bdf;
  const double x0 = 0.4e-3;
  double s0[4];
  loop.initial_state(x0, s0);
  const Vec4 z0 = loop.fl_coordinates(s0);
  double err = 0, ximax = 0;
  const double lim = plant.p.alpha_per_s * plant.p.slew_rate_m_per_s;
  SampleObserver obs{0.005, [&](double t, const double* s) {
                       const Vec4 z = loop.fl_coordinates(s);
                       const Vec4 zl = expm(Mat4(Acl * t)) * z0;
                       err = std::max(err, (z - zl).norm() / z0.norm());
                       ximax = std::max(ximax, std::abs(loop.saturation_argument(s)) / lim);
                     }};
  integ.run(loop, s0, o, &obs);
  *max_xi_ratio = ximax;
  return err;
}
}  // namespace

TEST(FeedbackLinearization, ExactInUnsaturatedRegion) {
  double xi_ratio = 0;
  const double err = fl_error(false, &xi_ratio);
  ASSERT_LT(xi_ratio, 1.0) << "the test trajectory must stay unsaturated";
  EXPECT_LT(err, 1e-6);  // integration error only (rtol 1e-11)
}

TEST(FeedbackLinearization, PrintedSignOfEq10IsNotExact) {
  double xi_ratio = 0;
  const double err = fl_error(true, &xi_ratio);
  EXPECT_GT(err, 1e-4);  // the printed law leaves a visible O((v_x − v_y)²) mismatch
}
