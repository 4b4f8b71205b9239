// The invariant ellipsoid of seed 000's SATURATED loop (models/pm_certificate_sat.cpp): the
// Hu-Lin sector proof in outward-rounded intervals, opt-in ([roa] certify_saturated).
// Sources: simulation (the Integrator, 10 s horizon) for the claim that runs from the proven
// part of the line converge; the proof's own conditions for the refusals (a sector row whose
// band |Hζ| ≤ αS E_c leaves, a row that does not stabilise the saturated vertex, a level
// beyond the proven one); the blessed reduced nightly baseline (tests/baselines/ctest_small.h5,
// computed without this candidate) for the default path being unchanged.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/integrator.h"
#include "engine/outcome.h"
#include "engine/roa_search.h"
#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

namespace {

struct SatCase {
  pm::Plant plant;
  RowVec4 K;
};

SatCase sat_case(double viscosity, double beta) {
  pm::Params p;
  p.viscosity_pa_s = viscosity;
  SatCase c{pm_plant(p), RowVec4::Zero()};
  c.K = pm::lqr_gains(c.plant.a1, c.plant.sigma, c.plant.p, beta).K;
  return c;
}

}  // namespace

// Vacuum and soybean oil at β = 3.16e-6: a saturated-loop ellipsoid is proven (level > 0,
// both line bounds > 0), and runs from its line bounds and from half of them converge.
TEST(SaturatedCertificate, ProvenEllipsoidsLineStartsConverge) {
  for (double visc : {0.0, 0.025}) {
    const SatCase c = sat_case(visc, 3.16e-6);
    const pm::FlCertifier fc(c.plant, c.K);
    const auto eps = fc.saturated_margins();
    ASSERT_EQ(eps.size(), 1u);
    const auto proofs = fc.saturated_proofs(eps);
    ASSERT_FALSE(proofs.empty()) << "viscosity " << visc;
    const pm::PmClosedLoop loop(c.plant, c.K);
    Integrator integ;
    const IntegratorOptions io;
    for (const auto& pr : proofs) {
      EXPECT_EQ(pr.design, 3);
      EXPECT_GT(pr.level, 0.0);
      EXPECT_LE(pr.level, pr.level_linear);
      ASSERT_GT(pr.low, 0.0);
      ASSERT_GT(pr.high, 0.0);
      for (double x0 : {-pr.low, -0.5 * pr.low, 0.5 * pr.high, pr.high})
        EXPECT_EQ(integ.run_displacement(loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
    }
  }
}

// The prover refuses: the proven level times 100 (E_c leaves the band |Hζ| ≤ αS, (3)); the
// row scaled by 3 at the proven level ((3) again); H = 0, which leaves the saturated vertex
// the open loop with its unstable pole (+36.7 1/s in vacuum), so (2) fails at once.
TEST(SaturatedCertificate, WrongRowOrLevelIsRefused) {
  const SatCase c = sat_case(0.0, 3.16e-6);
  const pm::FlCertifier fc(c.plant, c.K);
  const auto eps = fc.saturated_margins();
  const auto proofs = fc.saturated_proofs(eps);
  ASSERT_FALSE(proofs.empty());
  const auto& pr = proofs.back();
  EXPECT_TRUE(fc.prove_level_saturated(pr.cert, pr.H, pr.level));
  EXPECT_FALSE(fc.prove_level_saturated(pr.cert, pr.H, 100.0 * pr.level_linear));
  EXPECT_FALSE(fc.prove_level_saturated(pr.cert, 3.0 * pr.H, pr.level_linear));
  EXPECT_FALSE(fc.prove_level_saturated(pr.cert, Vec4::Zero(), pr.level));
}

// The certified share of ROA′ on three light-media points of Fig. 5 (S = 81.62 mm/s, the
// README's β*), where the saturated-loop ellipsoid is the larger certificate. Source: the
// simulated boundary (find_roa, pm_levitation defaults, undecided runs extended); the
// interval lies inside ROA′ (+ tol), its ends and interior points converge, and the share is
// at least the measured value less 0.02 (measured: vacuum 0.456 / 0.445, soybean oil
// 0.577 / 0.454, olive oil 0.377 / 0.219; without this candidate, the default, 0.39 / 0.38,
// 0.36 / 0.26, 0.32 / 0.18 from the unsaturated ellipsoid).
TEST(SaturatedCertificate, CertifiedShareOfSimulatedRoaInLightMedia) {
  struct Case {
    const char* medium;
    double beta, min_low, min_high;
  };
  Integrator integ;
  const IntegratorOptions io;
  RoaOptions ro;
  ro.extend_undecided = true;
  for (const Case& k : {Case{"vacuum", 3.16e-6, 0.43, 0.42}, Case{"soybean_oil", 3.16e-6, 0.56, 0.43},
                        Case{"olive_oil", 1.99e-6, 0.355, 0.20}}) {
    ParamValues v = roasweep::testing::pm_params();
    v.set_text("medium", k.medium);
    const auto loop = roasweep::testing::pm_system(v)->close(k.beta);
    const auto ci = loop->certified_interval_saturated(0);
    ASSERT_TRUE(ci) << k.medium;
    EXPECT_NE(ci->proof.find("saturated FL loop"), std::string::npos) << ci->proof;
    // The default certificate (no saturated candidate) is smaller on both sides here.
    const auto plain = loop->certified_interval();
    ASSERT_TRUE(plain) << k.medium;
    EXPECT_EQ(plain->proof.find("saturated FL loop"), std::string::npos) << plain->proof;
    EXPECT_GT(ci->low, plain->low) << k.medium;
    EXPECT_GT(ci->high, plain->high) << k.medium;
    const RoaResult r = find_roa(*loop, integ, io, ro);
    EXPECT_GE(ci->low / r.low.boundary, k.min_low) << k.medium << ": " << ci->low << " of " << r.low.boundary;
    EXPECT_GE(ci->high / r.high.boundary, k.min_high) << k.medium << ": " << ci->high << " of " << r.high.boundary;
    EXPECT_LE(ci->low, r.low.boundary + ro.tol) << k.medium;
    EXPECT_LE(ci->high, r.high.boundary + ro.tol) << k.medium;
    for (double x0 : {-ci->low, -0.3 * ci->low, 0.7 * ci->high, ci->high})
      EXPECT_EQ(integ.run_displacement(*loop, x0, io).outcome, Outcome::converged) << k.medium << " x0 = " << x0;
  }
}

// The option reaches the certificate: find_roa reports the saturated-loop interval with
// certify_saturated and the plain one without (the default); the certified start of the
// scan follows it.
TEST(SaturatedCertificate, FindRoaReportsTheIntervalTheOptionAsksFor) {
  ParamValues v = roasweep::testing::pm_params();
  v.set_text("medium", "soybean_oil");
  const auto loop = roasweep::testing::pm_system(v)->close(3.16e-6);
  Integrator integ;
  const IntegratorOptions io;
  RoaOptions ro;
  ASSERT_FALSE(ro.certify_saturated);  // the project's default
  const RoaResult plain = find_roa(*loop, integ, io, ro);
  ro.certify_saturated = true;
  const RoaResult sat = find_roa(*loop, integ, io, ro);
  ASSERT_TRUE(plain.certified && sat.certified);
  EXPECT_EQ(plain.certified->low, loop->certified_interval()->low);
  EXPECT_EQ(plain.certified->high, loop->certified_interval()->high);
  EXPECT_EQ(sat.certified->low, loop->certified_interval_saturated(0)->low);
  EXPECT_EQ(sat.certified->high, loop->certified_interval_saturated(0)->high);
  EXPECT_GT(sat.certified->high, plain.certified->high);
  // Both searches find the same boundaries (to the bisection tolerance).
  EXPECT_NEAR(sat.low.boundary, plain.low.boundary, ro.tol);
  EXPECT_NEAR(sat.high.boundary, plain.high.boundary, ro.tol);
}

// The default path (certify_saturated off) is the blessed certificate: the reduced
// nightly sweep (tests/baselines/ctest_small.toml) reproduces the baseline's certified
// columns exactly (zero tolerance); with `[roa] certify_saturated = true` the same sweep
// proves more: regress finds drift only in the certified columns (each bound at least the
// baseline's, some larger) and in the simulation counts (the scans start beyond the larger
// interval), never in x_L, x_H or P.
TEST(SaturatedCertificate, DefaultSweepKeepsTheBlessedCertifiedColumnsOptInGrowsThem) {
  namespace fs = std::filesystem;
  using roasweep::testing::roasweep_cmd;
  using roasweep::testing::run_command;
  const std::string src = ROASWEEP_SOURCE_DIR;
  const std::string base = src + "/tests/baselines/ctest_small.h5";
  const fs::path dir = fs::path(::testing::TempDir()) / ("roasweep-satcert-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(src + "/tests/baselines/ctest_small.toml");
  std::stringstream toml;
  toml << in.rdbuf();
  std::string cfg = toml.str();
  const std::string tol = "tol_mm = 0.05\n";
  const auto at = cfg.find(tol);
  ASSERT_NE(at, std::string::npos);
  cfg.insert(at + tol.size(), "certify_saturated = true\n");
  const std::string sat_toml = (dir / "sat.toml").string();
  std::ofstream(sat_toml) << cfg;
  auto sweep = [&](const std::string& config, const std::string& out) {
    const auto run = run_command(roasweep_cmd("run '" + config + "' --quiet --threads 2 -o '" + (dir / out).string() + "'"));
    EXPECT_EQ(run.status, 0) << run.err;
    const auto r = run_command(roasweep_cmd("regress '" + base + "' '" + (dir / out).string() +
                                            "' --json --tol x_L_certified=0,0 --tol x_H_certified=0,0"));
    return nlohmann::json::parse(r.out);
  };
  const auto plain = sweep(src + "/tests/baselines/ctest_small.toml", "plain.h5");
  EXPECT_EQ(plain["exit_status"], 0) << plain.dump(1);
  EXPECT_TRUE(plain["deviations"].empty()) << plain.dump(1);
  const auto sat = sweep(sat_toml, "sat.h5");
  EXPECT_EQ(sat["exit_status"], 1) << sat.dump(1);
  int grown = 0;
  for (const auto& d : sat["deviations"]) {
    const std::string q = d["quantity"];
    if (q.find("_certified") != std::string::npos) {  // values as text (12 digits)
      const double b = std::stod(d["baseline"].get<std::string>()), c = std::stod(d["candidate"].get<std::string>());
      EXPECT_GE(c, b) << d.dump();
      grown += c > b;
    } else {
      EXPECT_TRUE(q.find("simulations") != std::string::npos || q.find("count_") != std::string::npos) << d.dump();
    }
  }
  EXPECT_GT(grown, 6) << sat.dump(1);  // measured: all 12 (6 points × 2 sides) grow
  std::error_code ec;
  fs::remove_all(dir, ec);
}

// Both options on (certify_saturated with certify_extend): the extension starts from the
// saturated loop's certificate where that is larger and integrates into its ellipsoid, which
// may contain saturated states. Olive oil, S = 81.62 mm/s, β = 2.02e-6 (the point of Fig. 5):
// on the low side the saturated ellipsoid's bound is the larger (measured: 1.731 mm against
// 1.457 mm) and the extension adds to it (measured: 1.850 mm). Source: simulation (the
// Integrator, 10 s horizon) from the extended ends and from interior points of the added
// pieces, and the simulated ROA′ (find_roa) bounding the certified interval.
TEST(SaturatedCertificate, CombinedWithExtensionGrowsAndItsPointsConverge) {
  const auto loop = roasweep::testing::pm_loop("olive_oil", 2.02e-6);
  const auto sat = loop->certified_interval_saturated(0);
  const auto both = loop->certified_interval_saturated(20000);
  ASSERT_TRUE(sat && both);
  EXPECT_NE(both->proof.find("saturated FL loop"), std::string::npos) << both->proof;
  EXPECT_NE(both->proof.find("validated integration"), std::string::npos) << both->proof;
  EXPECT_GT(both->low, sat->low * 1.03) << both->proof;  // measured: 1.850 / 1.731 = 1.07
  EXPECT_GE(both->high, sat->high);
  Integrator integ;
  const IntegratorOptions io;
  RoaOptions ro;
  ro.extend_undecided = true;
  const RoaResult r = find_roa(*loop, integ, io, ro);
  EXPECT_LE(both->low, r.low.boundary + ro.tol);
  EXPECT_LE(both->high, r.high.boundary + ro.tol);
  for (double x0 : {-both->low, -0.5 * (both->low + sat->low), both->high})
    EXPECT_EQ(integ.run_displacement(*loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
  // find_roa with both options reports this interval
  ro.certify_saturated = true;
  ro.certify_extend_steps = 20000;
  const auto viaSearch = certified_interval(*loop, ro);
  ASSERT_TRUE(viaSearch);
  EXPECT_EQ(viaSearch->low, both->low);
  EXPECT_EQ(viaSearch->high, both->high);
}

// The extension proves its target set before integrating into it: the saturated loop's
// proof with its proven level extends the low side (pieces > 0), the same proof with the
// level raised to 100 times its sector bound c_max (E_c then leaves the band |Hζ| ≤ αS,
// condition (3)) or to 0 extends nothing (bound = start, no pieces). Source: the proof's own
// conditions (prove_level_saturated refuses that level, WrongRowOrLevelIsRefused).
TEST(SaturatedCertificate, ExtensionRefusesAnUnprovenTarget) {
  const auto loop = roasweep::testing::pm_loop("olive_oil", 2.02e-6);
  const auto* pl = dynamic_cast<const pm::PmClosedLoop*>(loop.get());
  ASSERT_NE(pl, nullptr);
  pm::FlCertifier fc(pl->plant(), pl->gains());
  fc.set_saturated(true);
  const auto res = fc.certify_detail();
  ASSERT_TRUE(res.low);
  ASSERT_EQ(res.low->design, 3);
  pm::FlCertifier::ExtendOptions eo;
  eo.max_steps = 20000;
  const auto good = fc.extend(*res.low, -1, res.low->low, eo);
  EXPECT_GT(good.pieces, 0);
  EXPECT_GT(good.bound, res.low->low);
  for (double level : {100.0 * res.low->level_linear, 0.0}) {
    pm::FlCertifier::Proof wrong = *res.low;
    wrong.level = level;
    const auto ext = fc.extend(wrong, -1, res.low->low, eo);
    EXPECT_EQ(ext.pieces, 0) << "level " << level;
    EXPECT_EQ(ext.bound, res.low->low) << "level " << level;
  }
}
