// Parameter cells in sweeps ([roa] certify_cells): the cell axis of a config, a point's cell
// and the cell columns of the results (sweeps/run/cell.h; docs/sweeps.md, "Parameter cells").
#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/error.h"
#include "engine/text.h"
#include "sweeps/run/cell.h"
#include "sweeps/schema/config.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

void plan_sweep_cells(SweepConfig& cfg) {
  SolveSettings& st = cfg.settings;
  if (!st.certify_cells) return;
  const auto line = cfg.key_lines.find("certify_cells");
  const std::string where = cfg.path + ":" + std::to_string(line != cfg.key_lines.end() ? line->second : 1) +
                            ": [roa] certify_cells";
  std::vector<const SweepAxis*> numeric;
  std::vector<std::string> names;
  for (const SweepAxis& a : cfg.axes) {
    names.push_back(a.name);
    if (a.param && !a.is_text && a.param->kind == SettingKind::real) numeric.push_back(&a);
  }
  if (numeric.empty())
    throw InputError(where + ": the sweep has no axis of a real-valued model parameter to make cells along (axes: " +
                     join(names) + "; the tuning and text parameters such as medium are not parameter ranges)");
  if (numeric.size() > 1) {
    std::vector<std::string> n;
    for (const SweepAxis* a : numeric) n.push_back(a->name);
    throw InputError(where + ": cells lie along one axis, and the sweep has " + std::to_string(numeric.size()) +
                     " axes of real-valued parameters (" + join(n) +
                     "); sweep one of them, the others fixed or in another run");
  }
  st.cell_axis = numeric.front()->name;
  st.cell_values = numeric.front()->si;
  std::sort(st.cell_values.begin(), st.cell_values.end());
  st.cell_values.erase(std::unique(st.cell_values.begin(), st.cell_values.end()), st.cell_values.end());
}

SweepCell sweep_cell(const System& system, const ParamValues& params, const SolveSettings& st, const PointResult& r) {
  SweepCell c;
  const double p = params.number(st.cell_axis);
  const auto& v = st.cell_values;
  const auto it = std::lower_bound(v.begin(), v.end(), p);
  if (it == v.begin()) {
    c.reason = "the lowest value of the axis " + st.cell_axis + ": no cell below it";
    return c;
  }
  c.lo = *(it - 1);
  c.hi = p;
  if (r.status & kStatusError) {
    c.reason = "the point has no result (see message)";
    return c;
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const CellResult cr = certify_point_cell(system, r, {CellRange{st.cell_axis, c.lo, c.hi}}, false, cell_corner_steps(st));
    c.status = SweepCell::Status::proven;
    c.low = cr.cert.low;
    c.high = cr.cert.high;
    c.pieces = cr.cert.pieces;
    c.boxes = cr.cert.boxes;
    c.proof = cr.cert.proof;
  } catch (const InputError& e) {
    c.status = SweepCell::Status::refused;
    c.reason = e.what();
  }
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

void cell_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols) {
  if (!st.certify_cells) return;
  const Setting* axis = st.cell_axis.empty() ? nullptr : spec.find(st.cell_axis);
  const std::string axis_name = axis ? axis->name : std::string("the cell axis");
  static const SweepCell none;
  auto cell_of = [](const PointView& v) -> const SweepCell& { return v.result.cell ? *v.result.cell : none; };
  auto base = [&](std::string name, ColumnType type, std::string description) {
    ResultColumn c;
    c.name = std::move(name);
    c.type = type;
    c.description = std::move(description);
    c.views = kViewFile | kViewJson;
    return c;
  };
  for (const auto& [name, lo] : {std::pair{"cell_lo", true}, std::pair{"cell_hi", false}}) {
    ResultColumn c = base(name, ColumnType::real,
                          lo ? "the cell's lower end along " + axis_name +
                                   ": the next lower value of the axis; NaN: no cell (cell_status)"
                             : "the cell's upper end along " + axis_name + ": the point's own value; NaN: no cell");
    if (axis) {
      c.unit = axis->si_unit.empty() ? "1" : axis->si_unit;
      c.display_unit = axis->unit;
      c.display_per_si = 1.0 / axis->si_per_unit;
    }
    c.number = [cell_of, lo](const PointView& v) { return lo ? cell_of(v).lo : cell_of(v).hi; };
    cols.push_back(c);
  }
  for (const auto& [s, low] : {std::pair{"x_L", true}, std::pair{"x_H", false}}) {
    ResultColumn c = base(std::string("cell_") + s + "_certified", ColumnType::real,
                          "proven inner bound of ROA' for every value of the cell [cell_lo, cell_hi], the other "
                          "parameters at the point's, under the point's controller (interval arithmetic, "
                          "docs/certificates.md); NaN: no cell or refused (cell_status)");
    c.unit = spec.line_si_unit;
    c.display_unit = spec.line_unit;
    c.display_per_si = 1.0 / spec.line_si_per_unit;
    c.lower_bound = true;
    c.regress_rel = 5e-3;  // as the point's certified bounds
    c.number = [cell_of, low](const PointView& v) { return low ? cell_of(v).low : cell_of(v).high; };
    cols.push_back(c);
  }
  ResultColumn ctl = base("cell_controller", ColumnType::enumeration,
                          "whose controller the cell's proof holds fixed: upper_end, the point at cell_hi (this "
                          "point's gains; the feedback linearisation at each plant's own parameter, the family of "
                          "roa --cell); none: no cell");
  ctl.legend = {"none", "upper_end"};
  ctl.number = [cell_of](const PointView& v) {
    return cell_of(v).status == SweepCell::Status::not_applicable ? 0.0 : 1.0;
  };
  cols.push_back(ctl);
  ResultColumn st_col = base("cell_status", ColumnType::enumeration,
                             "the cell's proof: proven, refused by the prover or the model (cell_reason says which "
                             "check failed), or not_applicable (no cell: the axis's lowest value, or no point result)");
  st_col.legend = {"proven", "refused", "not_applicable"};
  st_col.number = [cell_of](const PointView& v) { return static_cast<double>(static_cast<int>(cell_of(v).status)); };
  cols.push_back(st_col);
  ResultColumn reason = base("cell_reason", ColumnType::text, "why the cell has no certified interval; empty when proven");
  reason.text = [](const PointView& v) -> std::string {
    if (v.result.cell) return v.result.cell->reason;
    return v.result.error.empty() ? "" : "the point has no result (see message)";
  };
  cols.push_back(reason);
  ResultColumn proof = base("cell_proof", ColumnType::text, "what the cell's proof proves and how; empty when none");
  proof.text = [cell_of](const PointView& v) { return cell_of(v).proof; };
  cols.push_back(proof);
  ResultColumn pieces = base("cell_pieces", ColumnType::integer,
                             "sub-ranges the cell's proof split the cell into (each with its own Lyapunov matrix)");
  pieces.number = [cell_of](const PointView& v) { return static_cast<double>(cell_of(v).pieces); };
  cols.push_back(pieces);
  ResultColumn boxes = base("cell_boxes", ColumnType::integer,
                            "slabs of the cell proof's interval-arithmetic covers, summed over its sub-ranges");
  boxes.number = [cell_of](const PointView& v) { return static_cast<double>(cell_of(v).boxes); };
  cols.push_back(boxes);
  ResultColumn w = base("cell_wall_time", ColumnType::real,
                        "wall-clock time of the cell's proof (a measurement; part of wall_time)");
  w.unit = "s";
  w.number = [cell_of](const PointView& v) { return cell_of(v).wall_s; };
  w.regress_ignore = true;
  cols.push_back(w);
}

}  // namespace roasweep
