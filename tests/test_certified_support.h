// Helpers of the certificate tests (tests/test_certified_*.cpp, tests/test_interval.cpp).
#pragma once
#include "models/ce152.h"
#include "models/ce152_certificate.h"
#include "models/em_lead.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <thread>
#include <vector>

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
template <class V>  // Vec3, Vec4
V rk4_flow(const validated::FlowModel& fm, V z, double t, int n) {
  auto f = [&](const V& y) {
    V r;
    fm.f_point(y.data(), r.data());
    return r;
  };
  const double h = t / n;
  for (int i = 0; i < n; ++i) {
    const V k1 = f(z), k2 = f(z + 0.5 * h * k1), k3 = f(z + 0.5 * h * k2), k4 = f(z + h * k3);
    z += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return z;
}


// The nodes a segment proof reports (SegmentOptions::observe), each with the range of u of
// the part carried (observe_part; [−1, 1] without halving), sorted by time after the proof.
struct PartNode {
  double t, u_lo, u_hi;
  Vec z, s;
  double eps;
};
struct PartNodes {
  std::vector<PartNode> nodes;
  double u_lo = -1, u_hi = 1;
  void attach(validated::SegmentOptions& so) {
    so.observe_part = [this](double a, double b) { u_lo = a, u_hi = b; };
    so.observe = [this](double t, const Vec& z, const Vec& s, double e) { nodes.push_back({t, u_lo, u_hi, z, s, e}); };
  }
  void sort() {
    std::stable_sort(nodes.begin(), nodes.end(), [](const PartNode& a, const PartNode& b) { return a.t < b.t; });
  }
};

// The simulated states from 17 points u of [−1, 1] of the piece (start(u): its ζ0; fine-step
// RK4 of fm, substeps(dt) steps between nodes dt apart) lie, at every node of every part
// whose range holds u, within that part's ε of z̃ + u′ s (|·|_P, u′ the point's place in the
// part). Returns the number of checks; stops at the first failure (reported).
template <class Start, class Substeps>
long check_parts(const validated::FlowModel& fm, const Mat& P, const std::vector<PartNode>& nodes, Start start,
                 Substeps substeps) {
  long checked = 0;
  for (int i = 0; i <= 16; ++i) {
    const double u = -1.0 + i / 8.0;
    Vec4 z = start(u);
    double t = 0;
    for (const PartNode& nd : nodes) {
      if (nd.t > t) z = rk4_flow(fm, z, nd.t - t, substeps(nd.t - t)), t = nd.t;
      if (u < nd.u_lo || u > nd.u_hi) continue;
      const double up = (2 * u - nd.u_lo - nd.u_hi) / (nd.u_hi - nd.u_lo);
      const Vec d = z - nd.z - up * nd.s;
      const double err = std::sqrt(d.dot(P * d));
      ++checked;
      if (!(err <= nd.eps * (1 + 1e-9) + 1e-15)) {
        ADD_FAILURE() << "err " << err << " > eps " << nd.eps << " at u " << u << " t " << nd.t << " part ["
                      << nd.u_lo << ", " << nd.u_hi << "]";
        return checked;
      }
    }
  }
  return checked;
}
}  // namespace
