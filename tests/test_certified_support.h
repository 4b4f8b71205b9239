// Helpers of the certificate tests (tests/test_certified_*.cpp, tests/test_interval.cpp).
#pragma once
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
#include "engine/validated_flow.h"
#include "models/pm_certificate.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

namespace {

// ------------------------------------------------------------------ other models --
inline std::unique_ptr<System> model_system(const std::string& name, const std::map<std::string, double>& num,
                                            const std::map<std::string, std::string>& text = {}) {
  static FileDataSource data;
  const ModelSpec& spec = find_model(name);
  ParamValues v = default_params(spec);
  for (const auto& [k, x] : num) v.set_number(k, x * spec.find(k)->si_per_unit);
  for (const auto& [k, t] : text) v.set_text(k, t);
  return spec.build(v, data);
}

// Certified ⊂ ROA' (find_roa with the model's default search) and a fixed-seed sample of
// x0 inside converges, for any model loop.
inline void expect_certified_inside_roa(const ClosedLoop& loop, const ModelSpec& spec, double min_mm) {
  const auto ci = loop.certified_interval();
  ASSERT_TRUE(ci.has_value());
  EXPECT_GT(std::min(ci->low, ci->high), min_mm * 1e-3) << ci->proof;
  Integrator integ;
  IntegratorOptions io;
  RoaOptions ro;
  ro.tol = spec.default_tol;
  ro.scan_step = spec.default_scan_step;
  ro.scan_max = spec.default_scan_max;
  const RoaResult r = find_roa(loop, integ, io, ro);
  EXPECT_LE(ci->low, r.low.boundary + ro.tol);
  EXPECT_LE(ci->high, r.high.boundary + ro.tol);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 10; ++k) {
    const double x0 = -ci->low + u(rng) * (ci->low + ci->high);
    EXPECT_EQ(integ.run_displacement(loop, x0, io).outcome, Outcome::converged) << "x0 = " << x0;
  }
}

// Fixed-step RK4 of ζ̇ = f(ζ) (the flow model's floating-point right-hand side) over [0, t]
// in n steps: the simulations the validated enclosures are checked against.
inline Vec4 rk4_flow(const validated::FlowModel& fm, Vec4 z, double t, int n) {
  auto f = [&](const Vec4& y) {
    Vec4 r;
    fm.f_point(y.data(), r.data());
    return r;
  };
  const double h = t / n;
  for (int i = 0; i < n; ++i) {
    const Vec4 k1 = f(z), k2 = f(z + 0.5 * h * k1), k3 = f(z + 0.5 * h * k2), k4 = f(z + h * k3);
    z += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return z;
}

}  // namespace
