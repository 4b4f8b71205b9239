// The region file (outputs/slice_file.h, sweeps/schema/region_schema.h): every analysis's group
// with its units and legends.
#include "test_region_support.h"

// ------------------------------------------------------------------ region file --

// Every analysis written to one file and read back with the HDF5 layer: values bit-exact,
// units from the loop's state_units, legends, optional ROA'/certified datasets only when set.
TEST(RegionFile, WritesEveryAnalysisWithUnitsAndLegends) {
  RadialDisk loop;
  const SliceOptions so = unit_rays(8, 0.5, 2.0, 0.3);
  const RaySlice s = ray_slice(loop, tight(), so, {2});
  const GridSlice g = grid_slice(loop, tight(), square_grid(-1.3, 1.37, 3, 2), {2});
  MinDisplacementOptions mo;
  mo.scales = {1.0, 0.5};
  mo.directions = 3;
  mo.search = so.search;
  const MinDisplacement m = min_displacement(loop, tight(), mo, {2});
  BasinOptions bo = basin_box({-1.0, -1.0}, {1.0, 1.0}, 200);
  bo.seed = 18446744073709551557ULL;  // needs all 64 bits: written as decimal text
  const BasinResult b = basin_fraction(loop, tight(), bo, {2});

  RegionFile f;
  f.root = {ResultAttr::txt("program", "roasweep"), ResultAttr::integer("threads", 2)};
  f.model = {ResultAttr::real("stiffness_per_s", 1.0)};
  set_state(f, loop);
  RegionResults r;
  r.slice = &s;
  r.line.roa_x_L = 0.999;
  r.line.roa_x_H = 0.998;
  r.grid = &g;
  r.min_displacement = &m;
  r.basin = &b;
  add_region_groups(f, r);
  const std::string path = ::testing::TempDir() + "/region_file_test.h5";
  std::remove(path.c_str());
  write_region_file(path, f);

  h5::Handle file = h5::open_file_read(path);
  EXPECT_EQ(h5::read_attr_string(file, "format"), "roasweep-region");
  EXPECT_EQ(h5::read_attr_number(file, "format_version"), 1);
  EXPECT_EQ(h5::read_attr_string(file, "analyses"), "slice+grid+min_displacement+basin");
  EXPECT_EQ(h5::read_attr_string(file, "program"), "roasweep");
  EXPECT_EQ(h5::read_strings(file, "state/names"), (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(h5::read_strings(file, "state/units"), (std::vector<std::string>{"m", "m/s"}));
  EXPECT_EQ(h5::read_numbers(file, "state/equilibrium"), (std::vector<double>{0.0, 0.0}));

  h5::Handle sl = h5::open_group(file, "slice");
  EXPECT_EQ(h5::read_attr_string(sl, "name_b"), "y");
  EXPECT_EQ(h5::read_attr_string(sl, "unit_b"), "m/s");
  EXPECT_EQ(h5::read_attr_string(sl, "area_units"), "m*m/s");
  EXPECT_EQ(h5::read_attr_number(sl, "scale_b"), 2.0);
  EXPECT_EQ(h5::read_attr_number(sl, "area"), s.area());
  EXPECT_EQ(h5::read_attr_number(sl, "simulations"), static_cast<double>(s.counts.total()));
  std::vector<double> radius, outcome;
  for (const RayResult& r : s.ray) {
    radius.push_back(r.radius);
    outcome.push_back(static_cast<double>(r.outcome));
  }
  EXPECT_EQ(h5::read_numbers(sl, "radius"), radius);
  EXPECT_EQ(h5::read_numbers(sl, "outcome"), outcome);
  EXPECT_EQ(h5::read_numbers(sl, "boundary_b"), s.boundary_b);
  EXPECT_EQ(h5::dataset_info(sl, "outcome").type_name, "int8");
  {
    h5::Handle d = h5::open_dataset(sl, "outcome");
    EXPECT_EQ(h5::read_attr_string(d, "legend"), outcome_legend());
    EXPECT_NE(outcome_legend().find("2 escaped"), std::string::npos);
    h5::Handle ba = h5::open_dataset(sl, "boundary_a");
    EXPECT_EQ(h5::read_attr_string(ba, "units"), "m");
  }
  EXPECT_EQ(h5::read_numbers(sl, "roa_x_L"), std::vector<double>{0.999});
  EXPECT_FALSE(h5::exists(sl, "certified_low"));  // not set: not written

  h5::Handle gr = h5::open_group(file, "grid");
  EXPECT_EQ(h5::read_numbers(gr, "leaf_a_lo").size(), g.leaves.size());
  EXPECT_EQ(h5::read_numbers(gr, "point_outcome").size(), g.point_outcome.size());
  EXPECT_EQ(h5::read_attr_number(gr, "area_estimate"), g.area_estimate());

  h5::Handle md = h5::open_group(file, "min_displacement");
  EXPECT_EQ(h5::read_numbers(md, "direction"), m.direction);
  EXPECT_EQ(h5::dataset_info(md, "direction").dims, (std::vector<hsize_t>{7, 2}));
  EXPECT_EQ(h5::read_attr_number(md, "min_radius"), m.min_radius);

  h5::Handle bs = h5::open_group(file, "basin");
  EXPECT_EQ(h5::read_attr_string(bs, "seed"), "18446744073709551557");
  EXPECT_EQ(h5::read_attr_number(bs, "fraction"), b.fraction());
  EXPECT_EQ(h5::read_numbers(bs, "sample_outcome").size(), 200u);
  {
    h5::Handle lo = h5::open_dataset(bs, "low");
    EXPECT_EQ(h5::read_attr_string(lo, "units"), "m,m/s");
  }
  std::remove(path.c_str());
}

TEST(RegionFile, RejectsAStateBlockThatDoesNotFit) {
  RadialDisk loop;
  const RaySlice s = ray_slice(loop, tight(), unit_rays(4, 1.0, 1.0, 0.3), {1});
  RegionFile f;
  RegionResults r;
  r.slice = &s;
  EXPECT_NE(input_error([&] { add_region_groups(f, r); }).find("set_state"), std::string::npos);
  EXPECT_NE(input_error([&] { region_file_image(f); }).find("set_state"), std::string::npos);
  f.state_names = {"x"};
  f.state_units = {"m"};
  f.equilibrium = {0.0};
  EXPECT_NE(input_error([&] { add_region_groups(f, r); }).find("slice component 1 out of range [0, 0]"),
            std::string::npos);
}
