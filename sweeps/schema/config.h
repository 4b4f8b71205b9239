// Sweep configuration files (TOML, read with toml++): the schema, its validation and the
// expansion of the sweep axes into points. The schema is documented in docs/sweeps.md.
//
// Everything a run needs is checked here, before any simulation: unknown sections and keys,
// wrong value types, values outside the model's parameter ranges (the model's parameter rows), empty or
// inconsistent axes, and — by building the model once for every point, which costs no
// simulation — values the model itself rejects (an unknown medium, a magnet too weak to
// levitate). Every error is an InputError "FILE:LINE: [section] key: problem; allowed ...".
//
// Keys and units: the settings schema (sweeps/schema/settings.h) — every key is a setting's one
// name (slew_rate, tol, horizon) with its value in the setting's unit, or the
// unit-qualified key (slew_rate_mm_per_s); values are converted to SI on reading and held
// in SI. Relative paths (field_data) are relative to the config file's folder.
#pragma once
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "models/model.h"
#include "sweeps/run/point.h"

namespace roasweep {

struct SweepAxis {
  std::string key;                 // the key as written in the config
  std::string name;                // the setting's name: dataset name of the axis
  const Setting* param = nullptr;  // nullptr: the controller's tuning parameter
  std::string unit;                // the config's unit of the values ("mm/s"; "" none)
  double si_per_unit = 1.0;
  bool is_text = false;
  std::vector<double> user;        // values in the config's units (numbers)
  std::vector<double> si;          // the same in SI
  std::vector<std::string> texts;  // text parameters (e.g. medium names)
  std::string si_unit;             // "1" when dimensionless, "" for text
  std::string description;
  std::string spacing;             // "list", "linear", "log"
  int line = 0;                    // where the axis is defined
  std::size_t size() const { return is_text ? texts.size() : si.size(); }
};

struct SweepPoint {
  std::size_t index = 0;             // row-major position in the sweep (grid: last axis fastest)
  std::vector<std::size_t> coords;   // position along each axis
  ParamValues params;                // SI, axis values marked explicit
  bool fixed_tuning = false;         // beta given by an axis
  double tuning = 0.0;
};

struct SweepConfig {
  std::string path;                  // as given
  std::string text;                  // the file, verbatim
  const ModelSpec* spec = nullptr;
  ParamValues base;                  // [model] over the model defaults (SI)
  int model_line = 1;                // where [model] starts (1 when absent)
  SolveSettings settings;            // [controller], [roa], [simulation]
  std::map<std::string, int> key_lines;  // setting name -> line where the config gives it
  std::vector<SweepAxis> axes;       // [[sweep.axis]] in file order
  enum class Mode { grid, zip } mode = Mode::grid;
  std::string output;                // [output] path (may be overridden by -o)
  int output_line = 1;               // where [output] path is given (1 when defaulted)
  std::vector<std::size_t> shape;    // grid: axis sizes; zip: {n}
  std::vector<SweepPoint> points;
  std::string mode_name() const { return mode == Mode::grid ? "grid" : "zip"; }
};

// Parses and validates the text of a config file and expands its points; `path` names the
// file in messages. Throws InputError.
SweepConfig parse_config(const std::string& text, const std::string& path);
// Reads `path` and parses it. Throws InputError (also when the file cannot be read).
SweepConfig load_config(const std::string& path);
// Builds the model for every point (no simulation) and reports the first point the model
// rejects, naming the axis line and the point's values. Throws InputError. With `built`,
// keeps each point's System there (indexed as cfg.points) for the run to solve it from,
// so a point is built once.
void check_points_buildable(const SweepConfig& cfg, const DataSource& data,
                            std::vector<std::shared_ptr<const System>>* built = nullptr);

// Axis expansion, exposed for tests. Linear: start + (stop-start) i/(n-1), endpoints exact;
// log: geometric from start to stop (both > 0), endpoints exact; n = 1 gives {start}.
std::vector<double> linear_range(double start, double stop, std::size_t count);
std::vector<double> log_range(double start, double stop, std::size_t count);

// A short text of a point's axis values in config units, e.g. "medium = corn_syrup,
// slew_rate_mm_per_s = 81.62".
std::string describe_point(const SweepConfig& cfg, const SweepPoint& p);

}  // namespace roasweep
