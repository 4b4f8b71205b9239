// The certified inner ROA' interval of the CE152 loop (models/ce152_certificate.h), checked
// against simulation (find_roa, the Integrator): the certified interval lies inside ROA'.
#include "models/ce152.h"
#include "models/ce152_certificate.h"
#include "models/em_lead.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <thread>

#include "engine/care.h"
#include "engine/ellipsoid_design.h"
#include "engine/integrator.h"
#include "engine/interval.h"
#include "engine/roa_search.h"
#include "engine/roots.h"
#include "engine/validated.h"
#include "models/pm_certificate.h"
#include "test_certified_support.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

// f of (25) and its derivatives over intervals contain f_derivs' point values.
TEST(Ce152Certificate, CoilFunctionEnclosesPointValues) {
  const ce152::Params p;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> mid(-6e-3, 0.0), lw(-8.0, -3.5), u(0.001, 0.999);
  for (int k = 0; k < 2000; ++k) {
    const double m = mid(rng), h = std::pow(10.0, lw(rng));
    const Interval X(m - h, m + h);
    Interval enc[3];
    ce152::f_interval(p, X, enc);
    const double x = X.lo + u(rng) * (X.hi - X.lo);
    double f[4];
    ce152::f_derivs(x, p.coil_length_m, p.coil_radius_m, f);
    for (int d = 0; d < 3; ++d) {
      const double tol = 1e-12 * (std::abs(f[d]) + 1e-12);
      ASSERT_GE(f[d], enc[d].lo - tol) << d;
      ASSERT_LE(f[d], enc[d].hi + tol) << d;
    }
  }
}

// The FL control over a ζ-box contains the loop's own control(s) (its control law) at random
// states whose FL coordinates (fl_coordinates) lie in the box.
TEST(Ce152Certificate, ControlEnclosesTheFlLawAtRandomStates) {
  const auto sys = model_system("ce152", {}, {{"controller", "fl"}});
  const auto loop = sys->close(3.16e-3);
  const auto& fl = dynamic_cast<const ce152::FlLqrLoop&>(*loop);
  const ce152::FlCertifier cert(fl.plant(), fl.gains(), fl.current_floor());
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> dx(-1.5e-3, 1.5e-3), dv(-0.05, 0.05), di(-0.1, 0.1),
      u(-1.0, 1.0);
  const double xe = fl.plant().p.set_point_m, ie = fl.plant().i_e;
  for (int k = 0; k < 500; ++k) {
    const double s[3] = {xe + dx(rng), dv(rng), ie + di(rng)};
    const ce152::Vec3 z = fl.fl_coordinates(s);
    ce152::FlCertifier::Box box;
    const double r[3] = {2e-6, 1e-4, 1e-6};
    for (int i = 0; i < 3; ++i) box[i] = Interval(z(i) - r[i], z(i) + r[i]);
    const Interval U = cert.control(box);
    const auto inv = cert.inverse(box);
    ASSERT_TRUE(U.is_finite() && inv.has_value());
    const double uu = fl.control(s);
    EXPECT_GE(uu, U.lo - 1e-12);
    EXPECT_LE(uu, U.hi + 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE((*inv)[i].contains(s[i])) << i;
  }
}

// ce152 with controller fl (exact FL): certified ⊂ ROA', with and without amplifier limits.
TEST(Ce152Certificate, CertifiedIntervalLiesInsideSimulatedRoa) {
  const ModelSpec& spec = find_model("ce152");
  for (double rho : {1e-6, 3.16e-3}) {
    const auto sys = model_system("ce152", {}, {{"controller", "fl"}});
    expect_certified_inside_roa(*sys->close(rho), spec, 0.3);
  }
  const auto lim = model_system("ce152", {{"u_min", 0.0}, {"u_max", 3.0}}, {{"controller", "fl"}});
  expect_certified_inside_roa(*lim->close(3.16e-3), spec, 0.3);
  // plain LQR on the nonlinear plant: the annulus certificate (models/ce152_lqr_certificate.cpp)
  expect_certified_inside_roa(*model_system("ce152", {})->close(1e-6), spec, 0.009);
}
