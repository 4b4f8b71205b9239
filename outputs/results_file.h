// The roasweep results file (HDF5), format "roasweep-results" version 2. Layout:
//
//   /                      root attributes: provenance (format, format_version, program,
//                          program_version, git_commit, date_utc, host, threads, config,
//                          config_path, model, mode, axes, points, ...)
//   /axes/<name>           one 1-D dataset per sweep axis, SI values (or strings), with
//                          attributes units, long_name, description, config_key
//   /results/<quantity>    per-point results, shaped like the sweep (grid: one dimension
//                          per axis in axis order, the last fastest; zip: one dimension)
//   /derived/<quantity>    the model's derived quantities per point (e.g. d, a1)
//   /model                 attributes: the fixed model parameters (SI) and their units
//
// Every dataset carries `units` (SI; "1" for dimensionless, "" for text/flags),
// `description` and `long_name` (the description unless the dataset names its own)
// attributes. outputs/ only writes and reads this structure; what the quantities mean is
// decided by the sweep runner (sweeps/run/runner.cpp).
//
// Dimension scales (format version 2 and later; docs/sweeps.md). The axes are HDF5 dimension scales
// (H5DS: CLASS, NAME, REFERENCE_LIST) attached to the dimensions of every per-point dataset
// (DIMENSION_LIST, and DIMENSION_LABELS naming the axis), so that h5py's `dims`, xarray's
// h5netcdf engine and netCDF tools see named coordinates:
//   grid   axis k is the scale of dimension k.
//   zip    the one dimension's scale is the first axis; the other axes are auxiliary
//          coordinates as in netCDF/CF: not scales themselves (a scale cannot carry a
//          scale), each with the first axis attached to its dimension, and named in the
//          `coordinates` attribute ("slew_rate radius") of every per-point dataset.
//   shard  the per-point datasets of a shard file run over the shard's points: their scale
//          is /shard/point_index (outputs/merge.h); the whole sweep's axes are scales
//          attached to nothing (grid) or as in zip.
// netCDF's rule is that a variable's dimensions and coordinates are found in its own group
// or a parent, so each scale or auxiliary coordinate that a group's per-point datasets use
// is also linked into that group under its own name (/results/medium is a second name of
// the same object as /axes/medium, no copy): xarray.open_dataset(path, engine="h5netcdf",
// group="results") then has every axis as a coordinate. Where a group already holds a
// per-point dataset of the axis's name (a swept `beta` next to /results/beta) that link is
// left out: the dimension is still attached and labelled, but netCDF readers of that group
// need roasweep.open_results (python/roasweep), which reads every layout.
//
// Version 1 files (no scales, no links, no long_name) still read: read_results,
// print_results_summary, regress and merge accept both; the writer always writes version 2.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include "outputs/h5.h"

namespace roasweep {

inline constexpr const char* kResultsFormat = "roasweep-results";
inline constexpr int kResultsFormatVersion = 2;
inline constexpr int kResultsFormatOldestReadable = 1;

struct ResultAttr {
  std::string name;
  enum class Kind { text, integer, real } kind = Kind::text;
  std::string text;
  double number = 0;
  static ResultAttr txt(std::string n, std::string v) { return {std::move(n), Kind::text, std::move(v), 0}; }
  static ResultAttr integer(std::string n, long v) { return {std::move(n), Kind::integer, "", static_cast<double>(v)}; }
  static ResultAttr real(std::string n, double v) { return {std::move(n), Kind::real, "", v}; }
};

struct ResultDataset {
  std::string name;
  std::string units;        // SI unit, "1" dimensionless, "" none
  std::string description;
  h5::DType type = h5::DType::f64;
  std::vector<double> values;        // numeric types
  std::vector<std::string> texts;    // DType::str
  std::vector<ResultAttr> attrs;     // extra attributes
};

struct ResultsFile {
  std::vector<ResultAttr> root;           // provenance
  std::vector<hsize_t> shape;             // shape of every per-point dataset
  std::vector<ResultDataset> axes;        // 1-D each
  std::vector<ResultDataset> results;     // shaped like `shape`
  std::vector<ResultDataset> derived;     // shaped like `shape`
  std::vector<ResultAttr> model;          // attributes of /model
  std::vector<ResultDataset> shard;       // /shard (only in the file of one shard): 1-D each
  // As found by read_results: the NAME of the scale attached to each dimension of the
  // per-point datasets ("" where none; empty for version-1 files). The writer ignores it and
  // attaches dimension_layout(*this).
  std::vector<std::string> dims;
};

// Which scales a writer attaches (see "Dimension scales" above).
struct DimensionLayout {
  // What the per-point datasets run over: the grid of the axes, the zipped axes, or the
  // points of one shard.
  enum class Kind { grid, zip, shard } kind = Kind::grid;
  bool zip = false;                    // the axes are zipped (also in a shard of a zip sweep)
  std::vector<std::string> dims;       // the scale of each per-point dimension
  std::vector<std::string> auxiliary;  // zip: the other axes (the `coordinates` attribute)
};
// From the root attribute `mode` ("zip" or else grid), the axes, `shape` and /shard. Throws
// std::runtime_error naming the axis when the axes do not fit the per-point shape.
DimensionLayout dimension_layout(const ResultsFile& f);

// Attributes the writer derives from the layout, and HDF5's own dimension-scale
// attributes: read_results does not return them (they are rebuilt on writing).
bool is_structural_attr(const std::string& name);

// Writes `file` to `path` atomically: to "<path>.tmp-<pid>" first, fsync'd, then renamed
// over `path` (and the directory fsync'd). Throws std::runtime_error naming the path.
void write_results_atomically(const std::string& path, const ResultsFile& file);
// The same for the bytes of any file built in memory (h5::file_image), e.g. a region file
// (outputs/slice_file.h).
void write_image_atomically(const std::string& path, const std::string& image);

// Reads a results file back completely (every attribute with its stored kind, every dataset
// with its type; the links of axes into /results and /derived are not returned as per-point
// datasets). write_results_atomically(read_results(p)) reproduces p's contents (a version-1
// file comes back as version 2: the same data with dimension scales). Throws
// std::runtime_error naming the path if it cannot be read, is not a roasweep results file,
// or is of a format version this program does not know.
ResultsFile read_results(const std::string& path);

// The per-point datasets of `group` ("results", "derived") of an open results file, in name
// order: every member except the second names of /axes or /shard objects (format version 2).
std::vector<std::string> per_point_members(hid_t file, const std::string& group);

}  // namespace roasweep
