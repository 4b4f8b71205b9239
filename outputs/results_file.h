// The roasweep results file (HDF5), format "roasweep-results" version 1. Layout:
//
//   /                      root attributes: provenance (format, format_version, program,
//                          program_version, git_commit, date_utc, host, threads, config,
//                          config_path, model, mode, axes, points, ...)
//   /axes/<name>           one 1-D dataset per sweep axis, SI values (or strings), with
//                          attributes units, description, config_key
//   /results/<quantity>    per-point results, shaped like the sweep (grid: one dimension
//                          per axis in axis order, the last fastest; zip: one dimension)
//   /derived/<quantity>    the model's derived quantities per point (e.g. d, a1)
//   /model                 attributes: the fixed model parameters (SI) and their units
//
// Every dataset carries `units` (SI; "1" for dimensionless, "" for text/flags) and
// `description` attributes. outputs/ only writes and reads this structure; what the
// quantities mean is decided by the sweep runner (sweeps/runner.cpp).
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include "outputs/h5.h"

namespace roasweep {

inline constexpr const char* kResultsFormat = "roasweep-results";
inline constexpr int kResultsFormatVersion = 1;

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
};

// Writes `file` to `path` atomically: to "<path>.tmp-<pid>" first, fsync'd, then renamed
// over `path` (and the directory fsync'd). Throws std::runtime_error naming the path.
void write_results_atomically(const std::string& path, const ResultsFile& file);
// The same for the bytes of any file built in memory (h5::file_image), e.g. a region file
// (outputs/slice_file.h).
void write_image_atomically(const std::string& path, const std::string& image);

// Reads a results file back completely (every attribute with its stored kind, every dataset
// with its type). write_results_atomically(read_results(p)) reproduces p's contents.
// Throws std::runtime_error naming the path if it cannot be read or is not a roasweep
// results file.
ResultsFile read_results(const std::string& path);

// Human-readable summary of a results file (`roasweep info`). Throws std::runtime_error if
// the file cannot be read or is not a roasweep results file.
void print_results_summary(const std::string& path, std::ostream& os);

}  // namespace roasweep
