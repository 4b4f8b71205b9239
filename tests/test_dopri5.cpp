// The explicit Dormand–Prince 5(4) path (engine/dopri5.h, Method::dopri5) against the
// CVODE reference path, on seed 000 in the non-stiff media, and against exact solutions.
// Sources of the expected values: CVODE's own results (Adams at the same tolerances, and
// BDF at rtol 1e-10 as a reference trajectory) and closed-form solutions of linear ODEs.
// Tolerances: ROA' within the bisection tolerance (RoaOptions::tol = 0.01 mm); trajectories
// within a stated multiple of rtol. Its events: tests/test_integrator_events.cpp.
#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "engine/tuning.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace roasweep {
namespace {

using roasweep::testing::full_horizon;
using roasweep::testing::pm_loop;
using roasweep::testing::with_method;

// Samples every dt of one run, as (t, x) rows.
struct Trace {
  std::vector<double> t;
  std::vector<std::vector<double>> x;
};
Trace trace(Integrator& integ, const ClosedLoop& loop, double x0, const IntegratorOptions& o,
            double dt, RunResult* out = nullptr) {
  Trace tr;
  SampleObserver obs;
  obs.dt = dt;
  obs.on_sample = [&](double t, const double* x) {
    tr.t.push_back(t);
    tr.x.emplace_back(x, x + loop.dim());
  };
  const RunResult r = integ.run_displacement(loop, x0, o, &obs);
  if (out) *out = r;
  return tr;
}

// max over samples and components of |a − b| / max_t |b_i| (sample times must agree).
double rel_error(const Trace& a, const Trace& b) {
  EXPECT_EQ(a.t.size(), b.t.size());
  const std::size_t m = std::min(a.t.size(), b.t.size());
  const std::size_t n = b.x.empty() ? 0 : b.x[0].size();
  std::vector<double> scale(n, 0.0);
  for (const auto& row : b.x)
    for (std::size_t i = 0; i < n; ++i) scale[i] = std::max(scale[i], std::abs(row[i]));
  double e = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    EXPECT_NEAR(a.t[k], b.t[k], 1e-12) << k;
    for (std::size_t i = 0; i < n; ++i) e = std::max(e, std::abs(a.x[k][i] - b.x[k][i]) / scale[i]);
  }
  return e;
}

const char* const kNonStiff[] = {"vacuum", "soybean_oil", "olive_oil"};

TEST(Dopri5, AutomaticMethodIsDopri5UnlessTheLoopIsStiff) {
  IntegratorOptions o;
  for (const char* m : kNonStiff) EXPECT_EQ(Integrator::choose_method(*pm_loop(m, 1e-6), o), Method::dopri5) << m;
  EXPECT_EQ(Integrator::choose_method(*pm_loop("corn_syrup", 1e-9), o), Method::bdf);
  o.nonstiff_method = Method::adams;  // the CVODE reference path
  EXPECT_EQ(Integrator::choose_method(*pm_loop("vacuum", 1e-6), o), Method::adams);
  EXPECT_STREQ(method_name(Method::dopri5), "dopri5");
}

// ROA' by the same search on both paths: equal within the bisection tolerance; and every
// displacement at least 20 % inside or outside a boundary ends in the same Outcome (and the
// same stop event) on both paths.
TEST(Dopri5, SameRoaAndOutcomesAsCvodeAdams) {
  for (const char* medium : kNonStiff) {
    for (double beta : {1e-6, 3.16e-6}) {
      SCOPED_TRACE(std::string(medium) + " beta " + std::to_string(beta));
      const auto loop = pm_loop(medium, beta);
      Integrator a, d;
      const IntegratorOptions oa = with_method(Method::adams), od = with_method(Method::dopri5);
      RoaOptions ro;
      ro.check_interval = false;
      const RoaResult ra = find_roa(*loop, a, oa, ro), rd = find_roa(*loop, d, od, ro);
      EXPECT_NEAR(rd.low.boundary, ra.low.boundary, ro.tol);
      EXPECT_NEAR(rd.high.boundary, ra.high.boundary, ro.tol);
      EXPECT_EQ(rd.low.outside_outcome, ra.low.outside_outcome);
      EXPECT_EQ(rd.high.outside_outcome, ra.high.outside_outcome);
      for (double f : {0.3, 0.8, 1.2, 2.0}) {
        for (double x0 : {-f * ra.low.boundary, f * ra.high.boundary}) {
          const RunResult qa = a.run_displacement(*loop, x0, oa), qd = d.run_displacement(*loop, x0, od);
          EXPECT_EQ(qd.outcome, qa.outcome) << "x0 = " << x0;
          EXPECT_EQ(qd.event, qa.event) << "x0 = " << x0;
          EXPECT_EQ(qd.method, Method::dopri5);
        }
      }
    }
  }
}

// Full 5 s trajectories sampled every 10 ms against a CVODE BDF reference at rtol 1e-10:
// DOPRI5 at the engine's tolerances (rtol 1e-6, atol 1e-9) is within 20 rtol of it, as
// close as CVODE Adams at the same tolerances is (both measured here, each run from 0.1 to
// 1.2 mm, which includes saturating runs with restart events).
TEST(Dopri5, TrajectoriesAgreeWithAReferenceAsWellAsCvodeAdams) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator ref_i, a, d;
  IntegratorOptions ref = full_horizon(with_method(Method::bdf));
  ref.rtol = 1e-10;
  ref.atol = 1e-13;
  double e_a = 0, e_d = 0;
  for (int k = 1; k <= 12; ++k) {
    const double x0 = 1e-4 * k;
    const Trace tr = trace(ref_i, *loop, x0, ref, 0.01);
    e_a = std::max(e_a, rel_error(trace(a, *loop, x0, full_horizon(with_method(Method::adams)), 0.01), tr));
    e_d = std::max(e_d, rel_error(trace(d, *loop, x0, full_horizon(with_method(Method::dopri5)), 0.01), tr));
  }
  EXPECT_LT(e_d, 20 * IntegratorOptions{}.rtol);
  EXPECT_LT(e_d, 2 * e_a) << "CVODE Adams: " << e_a;
}

// Early stop: the run ends converged, inside the neighbourhood, well before the horizon,
// near where CVODE stops (within 0.05 s: the two step sequences differ).
TEST(Dopri5, EarlyStopOnConvergence) {
  for (const char* medium : kNonStiff) {
    const auto loop = pm_loop(medium, 1e-6);
    Integrator a, d;
    const RunResult ra = a.run_displacement(*loop, 1e-3, with_method(Method::adams));
    const RunResult rd = d.run_displacement(*loop, 1e-3, with_method(Method::dopri5));
    EXPECT_EQ(rd.outcome, Outcome::converged) << medium;
    EXPECT_TRUE(loop->converged(rd.x_end.data())) << medium;
    EXPECT_LT(rd.t_end, 2.0) << medium;
    EXPECT_NEAR(rd.t_end, ra.t_end, 0.05) << medium;
  }
}

// SampleObserver: samples at exactly k·dt from the continuous extension, then t_end; the
// settling time measured through it equals CVODE's to one sample.
TEST(Dopri5, SampleObserverAndSettlingTime) {
  const auto loop = pm_loop("soybean_oil", 3.16e-6);
  Integrator d;
  RunResult r;
  const Trace tr = trace(d, *loop, 1e-3, full_horizon(with_method(Method::dopri5)), 1e-3, &r);
  // t = 0, dt, 2 dt, ... <= t_end (dt accumulated, so the sample at 5 s may round past
  // it), then t_end once more.
  ASSERT_GE(tr.t.size(), 5001u);
  ASSERT_LE(tr.t.size(), 5002u);
  for (std::size_t k = 0; k + 1 < tr.t.size(); ++k) ASSERT_NEAR(tr.t[k], k * 1e-3, 1e-12) << k;
  EXPECT_EQ(tr.t.back(), 5.0);
  EXPECT_EQ(r.t_end, 5.0);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(tr.x.back()[i], r.x_end[i]);
  Integrator a;
  const SettlingOptions so;
  const double ts_a = settling_time(*loop, a, with_method(Method::adams), so);
  const double ts_d = settling_time(*loop, d, with_method(Method::dopri5), so);
  ASSERT_TRUE(std::isfinite(ts_a));
  EXPECT_NEAR(ts_d, ts_a, so.sample_dt_s + 1e-12);
}

// ẋ_i = −λ_i x_i, λ = 1, 2, 3, 5, 8 (a dimension without a compile-time size): the exact
// solution e^{−λ t} x0 to a few rtol; stop event |x_0| < 0.5 located at t = ln(2)/λ_0.
class DecayLoop final : public ClosedLoop {
 public:
  explicit DecayLoop(bool with_event) {
    if (with_event) events_ = {EventSpec{"x0 < 0.5", EventSpec::Action::stop, Outcome::captured, -1}};
  }
  static constexpr double kRate[5] = {1, 2, 3, 5, 8};
  int dim() const override { return 5; }
  void rhs(const double* x, double* dx) const override {
    for (int i = 0; i < 5; ++i) dx[i] = -kRate[i] * x[i];
  }
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* x, double* g) const override {
    if (!events_.empty()) g[0] = x[0] - 0.5;
  }
  bool converged(const double*) const override { return false; }
  std::string describe_convergence() const override { return "never"; }
  void initial_state(double d, double* x) const override {
    for (int i = 0; i < 5; ++i) x[i] = d;
  }
  double stiffness_hint() const override { return 8.0; }

 private:
  std::vector<EventSpec> events_;
};

TEST(Dopri5, ExactSolutionsOfALinearLoop) {
  Integrator d;
  IntegratorOptions o = with_method(Method::dopri5);
  o.horizon_s = 2.0;
  o.early_stop = false;
  const RunResult r = d.run_displacement(DecayLoop(false), 1.0, o);
  EXPECT_EQ(r.outcome, Outcome::undecided);
  EXPECT_EQ(r.t_end, 2.0);  // the horizon is hit exactly
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(r.x_end[i], std::exp(-2.0 * DecayLoop::kRate[i]), 50 * o.rtol) << i;
  const RunResult s = d.run_displacement(DecayLoop(true), 1.0, o);
  EXPECT_EQ(s.outcome, Outcome::captured);
  EXPECT_NEAR(s.t_end, std::log(2.0), 1e-6);
  EXPECT_NEAR(s.x_end[0], 0.5, 1e-12);
}

// Each under the CVODE flag name of the same condition (one vocabulary for solver_message).
TEST(Dopri5, FailuresAreOneSolverFailureWithAMessage) {
  const auto loop = pm_loop("vacuum", 1e-6);
  Integrator d;
  IntegratorOptions o = with_method(Method::dopri5);
  o.max_steps = 3;
  RunResult r = d.run_displacement(*loop, 1e-3, o);
  EXPECT_EQ(r.outcome, Outcome::solver_failure);
  EXPECT_EQ(r.message.rfind("CV_TOO_MUCH_WORK: DOPRI5", 0), 0u) << r.message;
  o = with_method(Method::dopri5);
  o.rtol = -1;
  r = d.run_displacement(*loop, 1e-3, o);
  EXPECT_EQ(r.outcome, Outcome::solver_failure);
  EXPECT_EQ(r.message.rfind("CV_ILL_INPUT: DOPRI5: illegal tolerances", 0), 0u) << r.message;
  o = with_method(Method::dopri5);
  o.rtol = 1e-30;
  o.atol = 1e-40;
  r = d.run_displacement(*loop, 1e-3, o);
  EXPECT_EQ(r.outcome, Outcome::solver_failure);
  EXPECT_EQ(r.message.rfind("CV_TOO_MUCH_ACC: DOPRI5: too much accuracy", 0), 0u) << r.message;
  EXPECT_EQ(d.run_displacement(*loop, 1e-3, with_method(Method::dopri5)).outcome, Outcome::converged);
}

}  // namespace
}  // namespace roasweep
