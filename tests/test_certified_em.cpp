// The certified inner ROA' intervals of the lead-compensated models (models/em_lead.h,
// models/em_lead_certificate.h), checked against simulation (find_roa, the Integrator): the
// certified interval lies inside ROA'.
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

// em1d / em2d (lead compensator on the nonlinear plant): the annulus certificate is small
// but real: inside ROA' and larger than the converged set alone.
TEST(EmCertificate, CertifiedIntervalLiesInsideSimulatedRoa) {
  for (const char* name : {"em1d", "em2d-vertical", "em2d-horizontal"}) {
    const auto sys = model_system(name, {});
    const auto loop = sys->close(0.0);
    expect_certified_inside_roa(*loop, find_model(name), 0.004);
  }
  const auto lim = model_system("em1d", {{"v_min", 0.0}, {"v_max", 12.0}});
  expect_certified_inside_roa(*lim->close(0.0), find_model("em1d"), 0.004);
}

// The em converged sets are proven (prove_converged_set) and a level far beyond the valid
// range is refused; an unstable lead (its gain's sign flipped) has no converged set at all.
TEST(EmCertificate, ConvergedSetIsProvenAndLargeLevelsAreRefused) {
  for (const char* name : {"em1d", "em2d-vertical", "em2d-horizontal"}) {
    const auto sys = model_system(name, {});
    const auto loop = sys->close(0.0);
    const auto* lead = dynamic_cast<const em::LeadLoop*>(loop.get());
    ASSERT_NE(lead, nullptr);
    const double c = lead->lyapunov_level();
    ASSERT_GT(c, 0.0) << name;
    EXPECT_TRUE(lead->prove_converged_set(c)) << name;
    EXPECT_FALSE(lead->prove_converged_set(1e6 * c)) << name;
    EXPECT_NE(lead->describe_convergence().find("proven"), std::string::npos);
  }
  // the lead with its gain's sign flipped destabilises em1d: no converged set, no interval
  const ModelSpec& spec = find_model("em1d");
  const auto sys = model_system("em1d", {});
  const auto nominal = sys->close(0.0);
  const auto* lead = dynamic_cast<const em::LeadLoop*>(nominal.get());
  ASSERT_NE(lead, nullptr);
  em::Lead bad = params_from<em::Lead>(spec.params, default_params(spec));
  bad.gain_v_per_m = -bad.gain_v_per_m;
  const em::LeadLoop unstable(lead->plant(), bad, em::Drive{});
  EXPECT_LE(unstable.lyapunov_level(), 0.0);
  EXPECT_FALSE(unstable.certified_interval().has_value());
}

// em1d: the extension by validated integration keeps what it proves inside ROA′ and its
// end points converge in simulation (the Integrator); never smaller than the base interval.
TEST(EmCertificate, ValidatedIntegrationExtensionConvergesInSimulation) {
  const auto sys = model_system("em1d", {{"v_min", 0.0}, {"v_max", 12.0}});
  const auto loop = sys->close(0.0);
  const auto base = loop->certified_interval();
  ASSERT_TRUE(base);
  const auto ext = loop->certified_interval_extended(20000);
  ASSERT_TRUE(ext);
  EXPECT_GE(ext->low, base->low);
  EXPECT_GE(ext->high, base->high);
  Integrator integ;
  IntegratorOptions io;
  for (double x0 : {-ext->low, ext->high})
    EXPECT_EQ(integ.run_displacement(*loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0 << " " << ext->proof;
}
