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
// Throws InputError when the model refuses the cell (the message says why).
CellResult certify_point_cell(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                              const PointResult& r, const std::vector<CellRange>& cell, bool mismatch = false);

// The "cell" object of roa's JSON: the ranges in the rows' units, the certified bounds in
// the line's unit (rounded toward zero), the proof, its sub-ranges and time.
nlohmann::ordered_json cell_json(const ModelSpec& spec, const CellResult& c);
// The same as text lines after roa's own.
void print_cell_text(const ModelSpec& spec, const CellResult& c, std::ostream& os);

}  // namespace roasweep
