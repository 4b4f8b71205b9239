// The common setup of the region analyses' tests (tests/test_region_*.cpp): test systems
// whose regions of attraction are known analytically, their integrator and search settings,
// the options of a ray slice, a square grid and a basin box, and the headers they all use.
#pragma once
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "engine/error.h"
#include "engine/integrator.h"
#include "engine/region.h"
#include "engine/roa_search.h"
#include "outputs/h5.h"
#include "outputs/slice_file.h"
#include "sweeps/schema/region_schema.h"
#include "test_support.h"

using namespace roasweep;
using roasweep::testing::pm_plant;

namespace {

using A = EventSpec::Action;

// ẋ = −x + x³ (1-D): equilibria 0 (stable), ±1 (unstable); the region of attraction of 0 is
// exactly (−1, 1). |x| ≥ 2 ends as escaped (the solution then blows up in finite time).
class Cubic1D final : public ClosedLoop {
 public:
  int dim() const override { return 1; }
  void rhs(const double* x, double* dx) const override { dx[0] = -x[0] + x[0] * x[0] * x[0]; }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override { g[0] = x[0] * x[0] - 4.0; }
  bool converged(const double* x) const override { return std::abs(x[0]) < 0.1; }
  std::string describe_convergence() const override { return "|x| < 0.1"; }
  void initial_state(double d, double* x) const override { x[0] = d; }
  double stiffness_hint() const override { return 1.0; }
  std::vector<std::string> state_names() const override { return {"x"}; }

 private:
  std::array<EventSpec, 1> events_{EventSpec{"|x| >= 2", A::stop, Outcome::escaped, +1, -1}};
};

// Radial (Hopf-type) system ẋ = −x + x r², ẏ = −y + y r², i.e. ṙ = −r + r³ with the angle
// fixed: the region of attraction is exactly the open unit disk.
class RadialDisk final : public ClosedLoop {
 public:
  int dim() const override { return 2; }
  void rhs(const double* x, double* dx) const override {
    const double r2 = x[0] * x[0] + x[1] * x[1];
    dx[0] = -x[0] + x[0] * r2;
    dx[1] = -x[1] + x[1] * r2;
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override { g[0] = x[0] * x[0] + x[1] * x[1] - 4.0; }
  bool converged(const double* x) const override { return x[0] * x[0] + x[1] * x[1] < 0.01; }
  std::string describe_convergence() const override { return "r < 0.1"; }
  void initial_state(double d, double* x) const override {
    x[0] = d;
    x[1] = 0;
  }
  double stiffness_hint() const override { return 1.0; }
  std::vector<std::string> state_names() const override { return {"x", "y"}; }
  std::vector<std::string> state_units() const override { return {"m", "m/s"}; }

 private:
  std::array<EventSpec, 1> events_{EventSpec{"r >= 2", A::stop, Outcome::escaped, +1, -1}};
};

// Decoupled ẋ = −x + x³, ẏ = −y + y³: the region of attraction is exactly the open square
// (−1, 1)²; along the ray at angle θ its boundary is at r = 1/max(|cos θ|, |sin θ|).
class DecoupledSquare final : public ClosedLoop {
 public:
  int dim() const override { return 2; }
  void rhs(const double* x, double* dx) const override {
    dx[0] = -x[0] + x[0] * x[0] * x[0];
    dx[1] = -x[1] + x[1] * x[1] * x[1];
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override {
    g[0] = x[0] * x[0] - 4.0;
    g[1] = x[1] * x[1] - 4.0;
  }
  bool converged(const double* x) const override { return x[0] * x[0] + x[1] * x[1] < 0.01; }
  std::string describe_convergence() const override { return "r < 0.1"; }
  void initial_state(double d, double* x) const override {
    x[0] = d;
    x[1] = 0;
  }
  double stiffness_hint() const override { return 1.0; }

 private:
  std::array<EventSpec, 2> events_{EventSpec{"|x| >= 2", A::stop, Outcome::escaped, +1, -1},
                                   EventSpec{"|y| >= 2", A::stop, Outcome::escaped, +1, -1}};
};

inline IntegratorOptions tight(double horizon = 40.0) {
  IntegratorOptions o;
  o.rtol = 1e-9;
  o.atol = 1e-12;
  o.horizon_s = horizon;
  return o;
}

inline RaySearchOptions unit_search() {
  RaySearchOptions s;
  s.scan_step = 0.25;
  s.tol = 1e-3;
  s.scan_max = 5.0;
  return s;
}

// Rays in the plane of components 0 and 1 at scales (scale_a, scale_b), searched by
// unit_search() with its scan step set to `scan_step`.
inline SliceOptions unit_rays(int rays, double scale_a, double scale_b, double scan_step) {
  SliceOptions o;
  o.plane = {0, 1, scale_a, scale_b};
  o.rays = rays;
  o.search = unit_search();
  o.search.scan_step = scan_step;
  return o;
}

// The quadtree grid over the square [lo, hi]² of components 0 and 1 (unit scales).
inline GridOptions square_grid(double lo, double hi, int coarse, int levels) {
  GridOptions o;
  o.plane = {0, 1, 1.0, 1.0};
  o.a_lo = o.b_lo = lo;
  o.a_hi = o.b_hi = hi;
  o.coarse = coarse;
  o.levels = levels;
  return o;
}

// `samples` uniform samples of the box [low, high] (BasinOptions' default seed).
inline BasinOptions basin_box(std::vector<double> low, std::vector<double> high, long samples) {
  BasinOptions o;
  o.low = std::move(low);
  o.high = std::move(high);
  o.samples = samples;
  return o;
}

inline std::shared_ptr<const pm::PmClosedLoop> region_pm_loop(double beta = 1e-6) {
  const pm::Plant plant = pm_plant();
  return std::make_shared<pm::PmClosedLoop>(plant, pm::lqr_gains(plant.a1, plant.sigma, plant.p, beta).K);
}

template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace
