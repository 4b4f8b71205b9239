// What a model is to the rest of roasweep: a named family of closed loops with typed,
// unit-bearing parameters. A new plant or controller is a new file in models/ that
// defines a ModelSpec, plus one line in registry.cpp; the CLI, the sweep configs, the HDF5
// writer and the scheduler handle every model through these types only.
//
// Units: every parameter row (Setting, models/setting.h) states the unit users type (config
// files, CLI) and its factor to SI; ParamValues hold SI values. Models never touch files: tabular data (field samples,
// media) is asked of a DataSource that the caller provides.
#pragma once
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/roa_search.h"
#include "engine/tuning.h"
#include "models/setting.h"

namespace roasweep {

// A parameter set in SI units, with the knowledge of which were set explicitly.
class ParamValues {
 public:
  void set_number(const std::string& name, double value_si, bool explicit_set = true);
  void set_text(const std::string& name, const std::string& value, bool explicit_set = true);
  double number(const std::string& name) const;       // throws std::out_of_range if absent
  const std::string& text(const std::string& name) const;
  bool has(const std::string& name) const;
  bool is_explicit(const std::string& name) const { return explicit_.count(name) > 0; }
  const std::map<std::string, double>& numbers() const { return num_; }
  const std::map<std::string, std::string>& texts() const { return text_; }

 private:
  std::map<std::string, double> num_;
  std::map<std::string, std::string> text_;
  std::set<std::string> explicit_;
};

// The struct P of a model filled from `values` through the model's parameter rows: each row
// whose store is a ParamStore<P> sets its member when `values` has it; the other members
// keep their value in `p` (P's in-class defaults unless given). The one place a model's
// parameters are read by name.
template <class P>
P params_from(const std::vector<Setting>& rows, const ParamValues& values, P p = P{}) {
  for (const Setting& r : rows) {
    const auto* store = std::any_cast<ParamStore<P>>(&r.store);
    if (!store || !values.has(r.name)) continue;
    SettingValue v;
    if (r.kind == SettingKind::text) v.text = values.text(r.name);
    else v.si = values.number(r.name);
    (*store)(p, v);
  }
  return p;
}

// Tabular input data: a CSV file split into cells, with the line number of every row, so
// a model can say exactly where a bad value is.
struct Table {
  std::string path;                              // as resolved, for messages
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;                        // 1-based line of each row
  int column(const std::string& name) const;     // throws InputError if missing
  double number(std::size_t row, int col) const; // throws InputError if not a finite number
  std::string where(std::size_t row) const;      // "path:line"
};

class DataSource {
 public:
  virtual ~DataSource() = default;
  // `path` may start with "data:" for the project's shipped data directory.
  virtual const Table& table(const std::string& path) const = 0;
};

// A derived scalar reported with results (e.g. the equilibrium distance d), as the model
// declares it (ModelSpec::derived); its value for a point is System::derived()'s.
struct Quantity {
  std::string name;          // e.g. "d"
  std::string unit;          // SI unit
  std::string help;
  double display_scale = 1;  // display value = value × display_scale
  std::string display_unit;  // e.g. "mm"; the JSON key is qualified_key(name, display_unit)
};

// A value quoted by the model's seed for the current parameters, to print beside results.
struct PaperRoa {
  double x_L = 0, x_H = 0;  // SI, both positive
  std::string source;
  std::string caveat;  // what differs from the seed's setup, shown beside the comparison
};

// A box of design coordinates for the controller (docs/design.md).
struct DesignSpace {
  std::vector<std::string> names;  // e.g. "log10_beta"
  std::vector<std::string> help;   // one line per coordinate: what it is
  std::vector<double> lo, hi;      // the box
  std::vector<double> start;       // the coordinates of the tuned controller (e.g. beta*)
  std::string description;         // one line: the space and why it contains the family
};

// The scalar tuning parameter of a controller family (β for seed 000).
struct TuningSpec {
  std::string name = "beta";
  double default_lo = TuningOptions{}.lo, default_hi = TuningOptions{}.hi;  // search bounds
  double default_fixed = 1e-6;                   // `simulate`'s value when not optimised
  double min = 0.0;                              // exclusive lower limit
  double max = 1e10;                             // inclusive upper limit
  std::string help;
};

// One uncertain parameter of a parameter cell: a parameter row's name and its range (SI).
struct CellRange {
  std::string name;
  double lo = 0, hi = 0;
};

// A certified inner interval of ROA' valid for every parameter value of a cell, the
// controller held at the point's (docs/certificates.md, "Whole parameter cells").
struct CellCertificate {
  double low = 0, high = 0;  // SI units of the line, > 0
  std::string proof;         // one line: what was proven for which parameters
  int pieces = 0;            // sub-ranges the prover split the cell into
  long boxes = 0;            // boxes of the final interval-arithmetic covers
};

// A configured plant with its controller family.
class System {
 public:
  virtual ~System() = default;
  // The values of the model's derived quantities (ModelSpec::derived, in its order), SI.
  virtual std::vector<double> derived() const = 0;
  // The closed loop for a tuning value (ignored when the model has no tuning). Throws
  // InputError if that controller cannot be built (e.g. no stabilising LQR solution).
  virtual std::shared_ptr<const ClosedLoop> close(double tuning) const = 0;
  // Controller parameters for reports (e.g. the LQR gains k1..k4).
  virtual std::vector<double> gains(double tuning) const = 0;
  // The seed's quoted ROA' for these parameters, if it quotes one.
  virtual std::optional<PaperRoa> paper_roa() const { return std::nullopt; }

  // ---- Controller design (docs/design.md). A model whose ModelSpec names gain_names
  // implements these three; the defaults say the model has no design space.
  // The closed loop for a gain vector as gains() reports it (replay: `roa --gains`).
  // Throws InputError when the gains do not stabilise the loop or have the wrong count.
  virtual std::shared_ptr<const ClosedLoop> close_gains(const std::vector<double>& gains) const;
  // The design space: coordinates z in a box, and the point of the tuned controller.
  virtual std::optional<DesignSpace> design_space(double tuning) const;
  // The gain vector of design coordinates z; throws when z has no controller.
  virtual std::vector<double> design_gains(const std::vector<double>& z) const;

  // The certified interval of `loop` (a loop of this system) for every plant of the cell;
  // throws InputError when the model has no cell certificate, a range is not one it can
  // certify or does not contain the point's value, or the prover refuses the cell (the
  // message says which check failed). `mismatch`: the controller held entirely at the point's
  // parameters (also its model of the plant), not only its gains. `corner_steps` > 0 (roa's
  // certify_corner with certify_extend; cell_corner_steps): the model's extension of the cell's
  // interval by validated integration, at most that many steps per side (and sub-range).
  virtual CellCertificate certify_cell(const ClosedLoop& loop, const std::vector<CellRange>& cell,
                                       bool mismatch = false, long corner_steps = 0) const;
};

// A stop threshold or other modelling assumption that is a parameter of the model, with
// the perturbations under which ROA' should not move (roa_sensitivity, engine/roa_search.h).
struct AssumptionSpec {
  std::string param;            // a parameter row's name, a number in SI units
  std::vector<double> factors;  // multiplicative perturbations, e.g. {0.8, 1.2}
  bool skip_if_zero = false;    // 0 means "off" (an optional cut): nothing to perturb
};

// One state component of a model's closed loop, the one table its loop's state_names(),
// state_units() and state_aliases() come from and that `models()` and `roasweep schema`
// list. One name per quantity across models: x, y positions; v_x, v_y their velocities;
// i a coil current; xi a compensator state. `aliases`: older names accepted as the same.
struct StateSpec {
  std::string name;
  std::string unit;  // SI
  std::string meaning;
  std::vector<std::string> aliases;
};
std::vector<std::string> state_names_of(const std::vector<StateSpec>& states);
std::vector<std::string> state_units_of(const std::vector<StateSpec>& states);
std::vector<std::vector<std::string>> state_aliases_of(const std::vector<StateSpec>& states);

struct ModelSpec {
  std::string name;      // e.g. "pm_levitation"
  std::string summary;   // one line
  std::string source;    // seed and equations
  std::vector<Setting> params;  // section "model", in documentation order
  // The controller's scalar tuning parameter (beta for seed 000, rho for ce152); none for
  // fixed controllers. Its name is the setting's name everywhere (--beta, [controller] beta).
  std::optional<TuningSpec> tuning;
  // The coordinate along which ROA' is measured and the unit users read it in.
  std::string line_name = "x";
  std::string line_unit = "mm";
  std::string line_si_unit = "m";
  double line_si_per_unit = 1e-3;
  // The closed loop's state components (its loops report the same table).
  std::vector<StateSpec> states;
  // The quantities every System of the model reports with results (System::derived()
  // gives their values in this order): the columns of /derived, known without building.
  std::vector<Quantity> derived;
  // Builds the system; throws InputError naming the parameter and value when invalid.
  std::unique_ptr<System> (*build)(const ParamValues&, const DataSource&) = nullptr;
  // ROA' search defaults suited to the model's scale (SI); unless stated, RoaOptions's.
  double default_scan_step = RoaOptions{}.scan_step;
  double default_scan_max = RoaOptions{}.scan_max;
  double default_tol = RoaOptions{}.tol;
  // Assumptions perturbed by the sensitivity analysis (beside the solver's own).
  std::vector<AssumptionSpec> assumptions;
  // Names of the controller's gains as System::gains() lists them (e.g. k1..k4), and what
  // they are with their units; non-empty when System::close_gains replays a gain vector.
  std::vector<std::string> gain_names;
  std::string gain_help;
  const Setting* find(const std::string& param_name) const;
};

// The closed loops of `spec` at `tuning` with each assumption perturbed (one parameter at a
// time, named "<param> x<factor>"), each with the solver options `iopt`; for
// roa_sensitivity together with solver_perturbations(iopt). With `gains`, each perturbed
// loop is System::close_gains(*gains) instead of close(tuning).
std::vector<Perturbation> assumption_perturbations(const ModelSpec& spec, const ParamValues& values,
                                                   const DataSource& data, double tuning,
                                                   const IntegratorOptions& iopt,
                                                   const std::vector<double>* gains = nullptr);

}  // namespace roasweep
