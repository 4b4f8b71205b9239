// The options structs' constraints (engine/options.h): every member of every field table is
// refused just outside its declared range, with a message naming the struct, the member,
// the value and the range; the constraints between members; the entry points refuse invalid
// options before any simulation. Source of the expected values: the field tables themselves
// (a range is what its row says) and the seed-000 closed loop at its default parameters.
#include "engine/design.h"
#include "engine/error.h"
#include "engine/integrator.h"
#include "engine/options.h"
#include "engine/region.h"
#include "engine/roa_search.h"
#include "engine/tuning.h"
#include "sweeps/run/point.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_support.h"

namespace roasweep {
namespace {

using testing::error_of;
constexpr auto npos = std::string::npos;

// Values just outside each finite end of a range.
std::vector<double> outside(const Range& r) {
  std::vector<double> v;
  if (std::isfinite(r.min)) v.push_back(r.min_open ? r.min : r.min - std::max(1.0, std::abs(r.min)));
  if (std::isfinite(r.max)) v.push_back(r.max_open ? r.max : r.max + std::max(1.0, std::abs(r.max)));
  return v;
}

// Each member of S's table, set just outside its range (and to NaN for a real member), is
// the first violation of a default S, named "Owner::member = value ... allowed RANGE".
template <class S>
int expect_each_field_refused(const std::string& owner) {
  EXPECT_FALSE(S{}.IsValid()) << owner << ": " << S{}.IsValid()->text();
  int checked = 0;
  for (const OptionField<S>& f : S::fields()) {
    std::vector<double> bad = outside(f.range);
    if (!f.whole()) bad.push_back(std::nan(""));
    EXPECT_FALSE(bad.empty()) << owner << "::" << f.name << " has no bound";
    for (const double v : bad) {
      S s;
      f.set(s, v);
      const auto violation = s.IsValid();
      if (!violation) {
        ADD_FAILURE() << owner << "::" << f.name << " = " << v << " accepted";
        continue;
      }
      EXPECT_EQ(violation->field, f.name);
      EXPECT_EQ(violation->rule, OptionViolation::Rule::range);
      const std::string t = violation->text();
      EXPECT_EQ(t.find(owner + "::" + f.name + " = " + fmt_num(v) + " is out of range; allowed " + f.range.text(f.unit)),
                0u)
          << t;
      ++checked;
    }
  }
  return checked;
}

TEST(OptionsIsValid, RefusesEveryMemberOutsideItsRange) {
  EXPECT_EQ(expect_each_field_refused<IntegratorOptions>("IntegratorOptions"), 17);
  EXPECT_EQ(expect_each_field_refused<RoaOptions>("RoaOptions"), 21);
  EXPECT_EQ(expect_each_field_refused<SettlingOptions>("SettlingOptions"), 12);
  EXPECT_EQ(expect_each_field_refused<TuningOptions>("TuningOptions"), 15);
  EXPECT_EQ(expect_each_field_refused<SolveSettings>("SolveSettings"), 3);
  // 8 members, 16 finite ends, 3 real members (NaN).
  EXPECT_EQ(expect_each_field_refused<DesignOptions>("DesignOptions"), 19);
}

// The controller design's options: their constraint names both members, optimize_design
// refuses them before building any candidate, and the settings check names the setting.
TEST(OptionsIsValid, DesignOptionsAreCheckedByTheEntryPointAndTheSettings) {
  DesignOptions d;
  d.min_step = 0.5;  // above initial_step = 0.25
  ASSERT_TRUE(d.IsValid());
  EXPECT_EQ(d.IsValid()->text(), "DesignOptions::min_step = 0.5 must not exceed DesignOptions::initial_step = 0.25");
  DesignProblem pb;
  pb.names = {"z"};
  pb.lo = {0.0};
  pb.hi = {1.0};
  pb.start = {0.5};
  int built = 0;
  pb.make = [&built](const std::vector<double>&) -> std::shared_ptr<const ClosedLoop> {
    ++built;
    throw std::runtime_error("not reached");
  };
  const std::string e = error_of([&] { optimize_design(pb, {}, {}, {}, d); });
  EXPECT_NE(e.find("DesignOptions::min_step = 0.5 must not exceed"), npos) << e;
  EXPECT_EQ(built, 0);
  SolveSettings st;
  st.design = true;
  st.design_options.max_evaluations = 0;
  ASSERT_TRUE(st.IsValid());
  EXPECT_EQ(st.IsValid()->text().find("SolveSettings::design_options.max_evaluations = 0 is out of range"), 0u)
      << st.IsValid()->text();
  st.design = false;  // not a designed point: its design options are not used
  EXPECT_FALSE(st.IsValid());
}

// The region analyses' options (engine/region.h): counts are the table's finite ends plus
// one NaN per real member (RaySearchOptions: 10 finite ends, 5 NaN).
TEST(OptionsIsValid, RegionOptionsRefuseEveryMemberOutsideItsRange) {
  EXPECT_EQ(expect_each_field_refused<RaySearchOptions>("RaySearchOptions"), 15);
  EXPECT_EQ(expect_each_field_refused<PlaneSpec>("PlaneSpec"), 6);
  EXPECT_EQ(expect_each_field_refused<SliceOptions>("SliceOptions"), 2);
  EXPECT_EQ(expect_each_field_refused<GridOptions>("GridOptions"), 8);
  EXPECT_EQ(expect_each_field_refused<MinDisplacementOptions>("MinDisplacementOptions"), 9);
  EXPECT_EQ(expect_each_field_refused<BasinOptions>("BasinOptions"), 2);
}

TEST(OptionsIsValid, RegionConstraintsBetweenMembersNameBoth) {
  RaySearchOptions r;
  r.tol = 0.5;  // above scan_step = 0.25
  ASSERT_TRUE(r.IsValid());
  EXPECT_EQ(r.IsValid()->text(), "RaySearchOptions::tol = 0.5 must not exceed RaySearchOptions::scan_step = 0.25");
  r = RaySearchOptions{};
  r.scan_max = 0.2;
  r.tol = 0.01;
  EXPECT_EQ(r.IsValid()->text(),
            "RaySearchOptions::scan_step = 0.25 must not exceed RaySearchOptions::scan_max = 0.2");
  r = RaySearchOptions{};
  r.scan_step = 1e-6;
  r.tol = 1e-7;
  r.scan_max = 50;  // 5e7 scan steps
  EXPECT_EQ(r.IsValid()->text(),
            "RaySearchOptions::scan_max / RaySearchOptions::scan_step = 50000000 scan steps to scan_max; allowed at "
            "most 10000000 (raise RaySearchOptions::scan_step)");
  GridOptions g;
  g.b_lo = 0.1;
  g.b_hi = -0.1;
  EXPECT_EQ(g.IsValid()->text(), "GridOptions::b_lo = 0.1 must be below GridOptions::b_hi = -0.1");
  g = GridOptions{};
  g.coarse = 1024;  // 1024 * 2^6 = 65536: levels 6 at most
  g.levels = 6;
  EXPECT_FALSE(g.IsValid());
  g.levels = 7;
  EXPECT_EQ(g.IsValid()->text(),
            "GridOptions::levels = 7 is out of range; allowed [0, 6] (coarse = 1024: coarse * 2^levels <= 65536)");
  // Nested structs are named by their path.
  g = GridOptions{};
  g.plane.scale_a = -1;
  EXPECT_EQ(g.IsValid()->text(), "GridOptions::plane.scale_a = -1 is out of range; allowed (0, inf)");
  MinDisplacementOptions m;
  m.search.beyond_factor = 0.5;
  EXPECT_EQ(m.IsValid()->text(),
            "MinDisplacementOptions::search.beyond_factor = 0.5 is out of range; allowed [1, 100]");
}

TEST(OptionsIsValid, RegionEntryPointsRefuseInvalidOptionsBeforeAnySimulation) {
  const auto sys = testing::pm_system(testing::pm_params());
  const auto loop = sys->close(1e-6);
  SliceOptions s;
  s.search.tol = 0;
  EXPECT_EQ(error_of([&] { ray_slice(*loop, {}, s, {1}); }),
            "SliceOptions::search.tol = 0 is out of range; allowed [1e-09, 1000]");
  GridOptions g;
  g.coarse = 0;
  EXPECT_EQ(error_of([&] { grid_slice(*loop, {}, g, {1}); }), "GridOptions::coarse = 0 is out of range; allowed [1, 1024]");
  MinDisplacementOptions m;
  m.scales = {1e-3, 1e-2, 1e-3, 1e-2};
  m.refine_step = 2;
  EXPECT_EQ(error_of([&] { min_displacement(*loop, {}, m, {1}); }),
            "MinDisplacementOptions::refine_step = 2 is out of range; allowed (0, 1.5708] rad");
  BasinOptions b;
  b.low = {-1e-3, 0, 0, 0};
  b.high = {1e-3, 0, 0, 0};
  b.samples = 0;
  EXPECT_EQ(error_of([&] { basin_fraction(*loop, {}, b, {1}); }), "BasinOptions::samples = 0 is out of range; allowed [1, 1e+09]");
  EXPECT_THROW(ray_slice(*loop, {}, s, {1}), InputError);
}

TEST(OptionsIsValid, ConstraintsBetweenMembersNameBoth) {
  RoaOptions r;
  r.scan_step = 0.01;
  r.scan_max = 0.005;
  ASSERT_TRUE(r.IsValid());
  EXPECT_EQ(r.IsValid()->text(), "RoaOptions::scan_step = 0.01 must not exceed RoaOptions::scan_max = 0.005");
  r = RoaOptions{};
  r.scan_step = 1e-8;  // 0.05 m / 1e-8 m = 5e6 scan points per side
  ASSERT_TRUE(r.IsValid());
  EXPECT_EQ(r.IsValid()->text(),
            "RoaOptions::scan_max / RoaOptions::scan_step = 5000000 scan points per side; allowed at most 1000000 "
            "(raise RoaOptions::scan_step)");
  TuningOptions t;
  t.lo = 1e-3;
  t.hi = 1e-4;
  ASSERT_TRUE(t.IsValid());
  EXPECT_EQ(t.IsValid()->text(), "TuningOptions::lo = 0.001 must be below TuningOptions::hi = 0.0001");
  // A nested struct's member is named by its path in the enclosing one.
  t = TuningOptions{};
  t.settling.x0 = 0;
  ASSERT_TRUE(t.IsValid());
  EXPECT_EQ(t.IsValid()->text(), "TuningOptions::settling.x0 = 0 is out of range; allowed (0, 1]");
  SolveSettings s;
  s.integ.rtol = 0;
  ASSERT_TRUE(s.IsValid());
  EXPECT_EQ(s.IsValid()->field, "integ.rtol");
  EXPECT_EQ(s.IsValid()->text(), "SolveSettings::integ.rtol = 0 is out of range; allowed [1e-14, 0.1]");
  s = SolveSettings{};
  s.tuning.settling.fraction = 1;
  ASSERT_TRUE(s.IsValid());
  EXPECT_EQ(s.IsValid()->field, "tuning.settling.fraction");
}

TEST(OptionsIsValid, EntryPointsRefuseInvalidOptionsBeforeAnySimulation) {
  const auto sys = testing::pm_system(testing::pm_params());
  const auto loop = sys->close(1e-6);
  Integrator integ;
  IntegratorOptions bad_rtol;
  bad_rtol.rtol = 0;  // CVODE would fail every run: refused, named, before the first
  const std::string want = "IntegratorOptions::rtol = 0 is out of range; allowed [1e-14, 0.1]";
  EXPECT_EQ(error_of([&] { find_roa(*loop, integ, bad_rtol, RoaOptions{}); }), want);
  RoaOptions bad_tol;
  bad_tol.tol = -1e-5;
  EXPECT_EQ(error_of([&] { find_roa(*loop, integ, {}, bad_tol); }),
            "RoaOptions::tol = -1e-05 is out of range; allowed [1e-09, 1]");
  SettlingOptions bad_settling;
  bad_settling.sample_dt_s = 0;
  EXPECT_EQ(error_of([&] { settling_time(*loop, integ, {}, bad_settling); }),
            "SettlingOptions::sample_dt_s = 0 is out of range; allowed (0, 1e+06] s");
  TuningOptions bad_bounds;
  bad_bounds.lo = 1e-2;
  bad_bounds.hi = 1e-10;
  const LoopFactory make = [&](double th) { return sys->close(th); };
  const std::string bounds = "TuningOptions::lo = 0.01 must be below TuningOptions::hi = 1e-10";
  EXPECT_EQ(error_of([&] { optimize_tuning(make, integ, {}, {}, bad_bounds); }), bounds);
  EXPECT_EQ(error_of([&] { evaluate_fixed(make, 1e-6, integ, bad_rtol, {}, {}); }), want);
  RoaResult nominal;
  EXPECT_EQ(error_of([&] { roa_sensitivity(*loop, nominal, integ, bad_rtol, {}, {}); }), want);
  // The thrown type is the user's error (exit status 2 at the CLI), not an internal one.
  EXPECT_THROW(find_roa(*loop, integ, bad_rtol, RoaOptions{}), InputError);
}

}  // namespace
}  // namespace roasweep
