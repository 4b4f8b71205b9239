// A parameter cell of one point (`roa --cell NAME=LO:HI`, Python's roa(cell=...)): the
// certified inner interval of ROA' valid for every parameter value of the cell, the point's
// controller held fixed (docs/certificates.md, "Whole parameter cells"; the proof is the
// model's, System::certify_cell).
#pragma once
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "models/model.h"
#include "sweeps/run/point.h"

namespace roasweep {

// "NAME=LO:HI" items (names and units of the model's parameter rows, as --set takes them),
// each checked: a known numeric parameter given once, LO and HI in its range, LO <= HI.
// `where` prefixes every message ("--cell"). Throws InputError.
std::vector<CellRange> parse_cells(const ModelSpec& spec, const std::vector<std::string>& items,
                                   const std::string& where);

struct CellResult {
  std::vector<CellRange> cell;
  bool mismatch = false;  // the controller's model of the plant held at the point too
  CellCertificate cert;
  double wall_s = 0;  // the cell proof's time
};
// The cell certificate of the point's controller (its gains as `r` reports them).
// Throws InputError when the model refuses the cell (the message says why). `corner_steps`:
// System::certify_cell's (cell_corner_steps of the point's settings).
CellResult certify_point_cell(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                              const PointResult& r, const std::vector<CellRange>& cell, bool mismatch = false,
                              long corner_steps = 0);
// The same on the point's System (as spec.build(params, data) gives it).
CellResult certify_point_cell(const System& system, const PointResult& r, const std::vector<CellRange>& cell,
                              bool mismatch = false, long corner_steps = 0);
// The cell's extension as the point's certificate asks for it: `[roa] certify_corner` with
// `certify_extend` = N (and certify on) gives N validated steps per side; 0 otherwise.
long cell_corner_steps(const SolveSettings& st);

// The keys of the "cell" object of roa's JSON, in order, with the unit they are shown in
// (the line's unit for the certified bounds) and their meaning (docs/schema.md).
struct CellJsonKey {
  std::string key, unit, meaning;
};
std::vector<CellJsonKey> cell_json_keys(const ModelSpec& spec);

// The "cell" object of roa's JSON: the ranges in the rows' units, the certified bounds in
// the line's unit (rounded toward zero), the proof, its sub-ranges and time.
nlohmann::ordered_json cell_json(const ModelSpec& spec, const CellResult& c);
// The same as text lines after roa's own.
void print_cell_text(const ModelSpec& spec, const CellResult& c, std::ostream& os);

// ---- Parameter cells in sweeps ([roa] certify_cells; docs/sweeps.md, "Parameter cells").
//
// The cells of a sweep lie along one axis: its one axis of a real-valued model parameter
// (the tuning and text axes such as medium are not parameter ranges). The point at axis
// value p proves the cell [p', p], p' the next lower distinct value of that axis, with the
// other parameters at the point's own values and the point's controller (its gains; the
// feedback linearisation at each plant's own parameter: the family claim of roa --cell).
// The lowest value has no cell below it. A point's cell is a function of the point and the
// axis's values alone: the same for any thread count, shard or resume.

struct SweepConfig;
struct ResultColumn;

// With cfg.settings.certify_cells: the cell axis and its values into cfg.settings; throws
// InputError (FILE:LINE: [roa] certify_cells: ...) when the sweep has no such axis or more
// than one.
void plan_sweep_cells(SweepConfig& cfg);

// The cell of a sweep point (settings.cell_axis, cell_values) as roa --cell AXIS=p':p gives
// it for the same point, bit for bit; a cell the model refuses is returned with its reason.
SweepCell sweep_cell(const System& system, const ParamValues& params, const SolveSettings& settings,
                     const PointResult& r);

// The cell columns of a sweep's results (with certify_cells; docs/schema.md).
void cell_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols);

}  // namespace roasweep
