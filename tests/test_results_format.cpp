// Results format version 2: the axes as HDF5 dimension scales (outputs/results_file.h,
// "Dimension scales"), and version-1 files still read.
//
// Sources: the layout stated in outputs/results_file.h, checked here with HDF5's own H5DS
// calls (H5DSis_scale, H5DSis_attached, H5DSget_scale_name), independent of the reader
// under test; the version-1 fixtures tests/fixtures/v1_small*.h5, written by the
// format-version-1 writer (roasweep at main a60e685, tests/fixtures/v1_small.toml) and never
// re-blessed. No simulation: every file is built from the fixtures' data.
#include <gtest/gtest.h>
#include <hdf5_hl.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "outputs/h5.h"
#include "outputs/merge.h"
#include "outputs/regress.h"
#include "outputs/results_file.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace roasweep {
namespace {

using testing::roasweep_cmd;
using testing::run_command;

const std::string kFixtures = std::string(ROASWEEP_SOURCE_DIR) + "/tests/fixtures/";
const std::string kV1 = kFixtures + "v1_small.h5";
const std::string kV1Shard0 = kFixtures + "v1_small_shard0of2.h5";
const std::string kV1Shard1 = kFixtures + "v1_small_shard1of2.h5";

struct FormatDir {
  fs::path path;
  FormatDir() {
    std::string tmpl = (fs::temp_directory_path() / "roasweep-format-XXXXXX").string();
    path = ::mkdtemp(tmpl.data());
  }
  ~FormatDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::string scale_name(hid_t scale) {
  char buf[256] = {0};
  H5DSget_scale_name(scale, buf, sizeof buf);
  return buf;
}

std::string text_attr(hid_t obj, const std::string& name) {
  return h5::has_attr(obj, name) ? h5::read_attr_string(obj, name) : "<none>";
}

// Every member of `group` that is a per-point dataset (not a second name of an axis).
std::vector<std::string> per_point(hid_t file, const std::string& group) {
  std::vector<std::string> v;
  h5::Handle g = h5::open_group(file, group);
  h5::Handle axes = h5::open_group(file, "axes");
  for (const std::string& m : h5::members(g)) {
    bool is_axis = false;
    for (const std::string& a : h5::members(axes))
      is_axis = is_axis || h5::object_id(g, m) == h5::object_id(axes, a);
    if (!is_axis) v.push_back(m);
  }
  return v;
}

// A zip sweep over (radius, beta) built from the fixture's data: 3 points, with a per-point
// quantity `beta` in /results (the collision of results_file.h) and one in /derived.
ResultsFile zip_file() {
  const ResultsFile g = read_results(kV1);
  ResultsFile f;
  f.root = {ResultAttr::txt("format", kResultsFormat), ResultAttr::integer("format_version", 1),
            ResultAttr::txt("mode", "zip"), ResultAttr::txt("axes", "radius,beta")};
  f.shape = {3};
  ResultDataset r;
  r.name = "radius";
  r.units = "m";
  r.description = "ball radius r";
  r.values = {2e-4, 5e-4, 1e-3};
  ResultDataset b;
  b.name = "beta";
  b.units = "1";
  b.description = "controller tuning parameter";
  b.values = {1e-7, 1e-6, 1e-5};
  f.axes = {r, b};
  for (const ResultDataset& d : g.results)
    if (d.name == "x_L" || d.name == "beta" || d.name == "message") {
      ResultDataset c = d;
      if (c.type == h5::DType::str) c.texts.resize(3); else c.values.resize(3);
      f.results.push_back(c);
    }
  ResultDataset d = g.derived.front();
  d.values.resize(3);
  f.derived = {d};
  return f;
}

TEST(ResultsFormat, EveryPerPointDatasetHasTheAxesAttachedAsScales) {
  FormatDir t;
  write_results_atomically(t / "v2.h5", read_results(kV1));
  h5::Handle file = h5::open_file_read(t / "v2.h5");
  EXPECT_EQ(h5::read_attr_number(file, "format_version"), 2.0);
  h5::Handle axes = h5::open_group(file, "axes");
  const std::vector<std::string> axis = {"medium", "slew_rate"};  // root attribute axes
  std::vector<h5::Handle> scale;
  for (const std::string& a : axis) {
    scale.push_back(h5::open_dataset(axes, a));
    EXPECT_GT(H5DSis_scale(scale.back()), 0) << a;
    EXPECT_EQ(scale_name(scale.back()), a);
    EXPECT_NE(text_attr(scale.back(), "long_name"), "<none>") << a;
  }
  EXPECT_EQ(text_attr(scale[1], "units"), "m/s");
  std::size_t checked = 0;
  for (const char* group : {"results", "derived"}) {
    h5::Handle g = h5::open_group(file, group);
    for (const std::string& name : per_point(file, group)) {
      h5::Handle ds = h5::open_dataset(g, name);
      for (unsigned k = 0; k < axis.size(); ++k)
        EXPECT_GT(H5DSis_attached(ds, scale[k], k), 0) << group << "/" << name << " dimension " << k;
      EXPECT_EQ(H5DSis_attached(ds, scale[1], 0), 0) << group << "/" << name;  // not on the wrong dimension
      EXPECT_EQ(text_attr(ds, "long_name"), text_attr(ds, "description")) << name;
      ++checked;
    }
    // The scales are also members of the group itself (netCDF's rule), as the same objects.
    for (const std::string& a : axis) EXPECT_EQ(h5::object_id(g, a), h5::object_id(axes, a)) << group << "/" << a;
  }
  EXPECT_EQ(checked, 20u + 4u);  // the fixture's 20 results and 4 derived quantities
}

TEST(ResultsFormat, RoundTripKeepsDataAndScales) {
  FormatDir t;
  const ResultsFile v1 = read_results(kV1);
  EXPECT_TRUE(v1.dims.empty());  // a version-1 file has no scales
  write_results_atomically(t / "a.h5", v1);
  const ResultsFile a = read_results(t / "a.h5");
  EXPECT_EQ(a.dims, (std::vector<std::string>{"medium", "slew_rate"}));
  ASSERT_EQ(a.results.size(), v1.results.size());  // the links of the axes are not read as results
  for (std::size_t i = 0; i < a.results.size(); ++i) {
    EXPECT_EQ(a.results[i].name, v1.results[i].name);
    EXPECT_EQ(a.results[i].texts, v1.results[i].texts);
    ASSERT_EQ(a.results[i].values.size(), v1.results[i].values.size());
    for (std::size_t k = 0; k < a.results[i].values.size(); ++k) {
      const double x = a.results[i].values[k], y = v1.results[i].values[k];
      EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << a.results[i].name << "[" << k << "]";
    }
  }
  // Written again: the same structure (no duplicated long_name, scales rebuilt).
  write_results_atomically(t / "b.h5", a);
  const ResultsFile b = read_results(t / "b.h5");
  EXPECT_EQ(b.dims, a.dims);
  ASSERT_EQ(b.axes.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(b.axes[k].attrs.size(), a.axes[k].attrs.size());
    EXPECT_NE(find_attr(b.axes[k].attrs, "long_name"), nullptr);
    EXPECT_EQ(find_attr(b.axes[k].attrs, "CLASS"), nullptr);  // layout, not data
  }
}

TEST(ResultsFormat, ZipAxesAreOneScaleAndAuxiliaryCoordinates) {
  FormatDir t;
  const ResultsFile f = zip_file();
  const DimensionLayout L = dimension_layout(f);
  EXPECT_EQ(L.kind, DimensionLayout::Kind::zip);
  EXPECT_EQ(L.dims, std::vector<std::string>{"radius"});
  EXPECT_EQ(L.auxiliary, std::vector<std::string>{"beta"});
  write_results_atomically(t / "zip.h5", f);
  h5::Handle file = h5::open_file_read(t / "zip.h5");
  h5::Handle axes = h5::open_group(file, "axes");
  h5::Handle radius = h5::open_dataset(axes, "radius"), beta = h5::open_dataset(axes, "beta");
  EXPECT_GT(H5DSis_scale(radius), 0);
  EXPECT_EQ(H5DSis_scale(beta), 0);              // an auxiliary coordinate, not a scale
  EXPECT_GT(H5DSis_attached(beta, radius, 0), 0);  // running over the zip's dimension
  // /results has its own per-point `beta`: the axis is not linked there, nor named as a
  // coordinate; /derived has none, so there the axis is linked and named.
  h5::Handle res = h5::open_group(file, "results"), der = h5::open_group(file, "derived");
  EXPECT_NE(h5::object_id(res, "beta"), h5::object_id(axes, "beta"));
  EXPECT_EQ(h5::object_id(res, "radius"), h5::object_id(axes, "radius"));
  EXPECT_EQ(h5::object_id(der, "beta"), h5::object_id(axes, "beta"));
  for (const char* name : {"x_L", "beta", "message"}) {
    h5::Handle ds = h5::open_dataset(res, name);
    EXPECT_GT(H5DSis_attached(ds, radius, 0), 0) << name;
    EXPECT_FALSE(h5::has_attr(ds, "coordinates")) << name;
  }
  h5::Handle d = h5::open_dataset(der, f.derived.front().name);
  EXPECT_GT(H5DSis_attached(d, radius, 0), 0);
  EXPECT_EQ(text_attr(d, "coordinates"), "beta");
  const ResultsFile back = read_results(t / "zip.h5");
  EXPECT_EQ(back.dims, std::vector<std::string>{"radius"});
  ASSERT_EQ(back.results.size(), 3u);  // x_L, beta (the per-point one), message
  EXPECT_EQ(back.results[0].name, "beta");
  EXPECT_EQ(back.results[0].values, f.results[0].values);  // the quantity, not the axis
  EXPECT_NE(back.results[0].values, f.axes[1].values);
  EXPECT_EQ(back.derived.size(), 1u);
}

TEST(ResultsFormat, ReadResultsKeepsTheSweepsAxisOrder) {
  // HDF5 lists /axes by name; the per-point dimensions follow the root attribute `axes`.
  FormatDir t;
  const ResultsFile g = read_results(kV1);  // shape (medium 2, slew_rate 3)
  ResultsFile f = g;
  f.axes = {g.axes[1], g.axes[0]};
  for (ResultAttr& a : f.root)
    if (a.name == "axes") a.text = "slew_rate,medium";
  f.shape = {3, 2};
  f.results.resize(1);  // P, transposed
  const std::vector<double> p = g.results[0].values;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 2; ++j) f.results[0].values[i * 2 + j] = p[j * 3 + i];
  f.derived.clear();
  write_results_atomically(t / "order.h5", f);
  const ResultsFile back = read_results(t / "order.h5");
  ASSERT_EQ(back.axes.size(), 2u);
  EXPECT_EQ(back.axes[0].name, "slew_rate");
  EXPECT_EQ(back.dims, (std::vector<std::string>{"slew_rate", "medium"}));
  const std::vector<std::string> labels = point_labels(back);
  EXPECT_EQ(labels[1], "slew_rate_mm_per_s=40, medium=soybean_oil");
}

TEST(ResultsFormat, ShardFilesRunOverPointIndexAndMergeToTheGrid) {
  FormatDir t;
  const ResultsFile whole = read_results(kV1);
  std::vector<std::pair<std::string, ResultsFile>> shards;
  for (std::size_t s = 0; s < 2; ++s) {
    const std::vector<std::size_t> idx = shard_points(6, s, 2);
    ResultsFile f = whole;
    for (auto* g : {&f.results, &f.derived})
      for (ResultDataset& d : *g) {
        ResultDataset sub = d;
        sub.values.clear();
        sub.texts.clear();
        for (std::size_t k : idx)
          if (d.type == h5::DType::str) sub.texts.push_back(d.texts[k]); else sub.values.push_back(d.values[k]);
        d = sub;
      }
    make_shard_file(f, idx, whole.shape, s, 2);
    const std::string path = t / ("s" + std::to_string(s) + ".h5");
    write_results_atomically(path, f);
    shards.emplace_back(path, read_results(path));
  }
  {
    h5::Handle file = h5::open_file_read(shards[1].first);
    h5::Handle pi = h5::open_dataset(file, "shard/point_index");
    EXPECT_GT(H5DSis_scale(pi), 0);
    h5::Handle x = h5::open_dataset(file, "results/x_L");
    EXPECT_GT(H5DSis_attached(x, pi, 0), 0);
    EXPECT_EQ(h5::object_id(file, "results/point_index"), h5::object_id(file, "shard/point_index"));
    EXPECT_GT(H5DSis_scale(h5::open_dataset(file, "axes/slew_rate")), 0);  // the whole sweep's axes
  }
  EXPECT_EQ(shards[1].second.dims, std::vector<std::string>{"point_index"});
  EXPECT_EQ(shards[1].second.results.size(), whole.results.size());
  const ResultsFile merged = merge_shards(shards);
  write_results_atomically(t / "merged.h5", merged);
  const ResultsFile m = read_results(t / "merged.h5");
  EXPECT_EQ(m.dims, (std::vector<std::string>{"medium", "slew_rate"}));
  EXPECT_TRUE(m.shard.empty());
  const RegressReport r = regress(whole, m, {{"*", {0, 0, false}}});  // exact, v1 against v2
  EXPECT_EQ(r.exit_status(), 0);
}

TEST(ResultsFormat, Version1FilesStillReadInfoRegressAndMerge) {
  FormatDir t;
  // info
  auto r = run_command(roasweep_cmd("info '" + kV1 + "'"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("roasweep-results version 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dimensions: no dimension scales (format version 1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("float64 (2, 3)"), std::string::npos) << r.out;
  // merge of version-1 shards: a version-2 file with the grid's scales
  r = run_command(roasweep_cmd("merge '" + t / "m.h5" + "' '" + kV1Shard0 + "' '" + kV1Shard1 + "'"));
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_command(roasweep_cmd("info '" + t / "m.h5" + "'"));
  EXPECT_NE(r.out.find("roasweep-results version 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dimensions: medium x slew_rate\n"), std::string::npos) << r.out;
  // regress: version 1 against version 2 is comparable, the version change is a note
  r = run_command(roasweep_cmd("regress '" + kV1 + "' '" + t / "m.h5" + "' --tol x_L=0 --tol x_H=0 --tol P=0"));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("format_version changed: '1' (baseline) -> '2' (candidate)"), std::string::npos) << r.out;
  r = run_command(roasweep_cmd("regress '" + kV1 + "' '" + kV1 + "'"));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
}

TEST(ResultsFormat, ANewerFormatVersionIsRefusedNamingIt) {
  FormatDir t;
  write_results_atomically(t / "v3.h5", read_results(kV1));
  {
    h5::Handle f(H5Fopen((t / "v3.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose, "open");
    h5::Handle a(H5Aopen(f, "format_version", H5P_DEFAULT), H5Aclose, "attribute");
    const long long v = 3;
    ASSERT_GE(H5Awrite(a, H5T_NATIVE_LLONG, &v), 0);
  }
  try {
    read_results(t / "v3.h5");
    FAIL() << "a version-3 file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("results format version 3; this roasweep reads versions 1 to 2"),
              std::string::npos)
        << e.what();
  }
}

TEST(ResultsFormat, AxesThatDoNotFitTheShapeAreAnError) {
  ResultsFile f = read_results(kV1);
  f.shape = {3, 2};  // the axes are (2, 3)
  EXPECT_THROW(dimension_layout(f), std::runtime_error);
  FormatDir t;
  EXPECT_THROW(write_results_atomically(t / "bad.h5", f), std::runtime_error);
  EXPECT_FALSE(fs::exists(t / "bad.h5"));
}

}  // namespace
}  // namespace roasweep
