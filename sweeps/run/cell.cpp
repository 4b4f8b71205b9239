#include "sweeps/run/cell.h"

#include <chrono>
#include <ostream>
#include <set>

#include "engine/error.h"
#include "engine/interval.h"
#include "engine/text.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

std::vector<CellRange> parse_cells(const ModelSpec& spec, const std::vector<std::string>& items,
                                   const std::string& where) {
  std::vector<CellRange> out;
  std::set<std::string> seen;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    const auto colon = eq == std::string::npos ? std::string::npos : item.find(':', eq + 1);
    if (eq == std::string::npos || colon == std::string::npos || eq == 0)
      throw InputError(where + " '" + item + "': expected NAME=LO:HI (e.g. viscosity=0.8:2.5)");
    const std::string name = item.substr(0, eq);
    const Setting* row = spec.find(name);
    if (!row) {
      std::vector<std::string> names;
      for (const Setting& s : spec.params)
        if (s.kind == SettingKind::real) names.push_back(s.name);
      throw InputError(where + " " + name + ": unknown parameter of " + spec.name + did_you_mean(name, names) +
                       " (parameters: " + join(names) + ")");
    }
    if (row->kind != SettingKind::real)
      throw InputError(where + " " + name + ": not a real-valued parameter (a cell is a range of numbers)");
    if (!seen.insert(row->name).second) throw InputError(where + " " + row->name + ": given twice");
    const std::string what = where + " " + row->name;
    const double lo = parse_setting_text(*row, item.substr(eq + 1, colon - eq - 1), what + " low end").si;
    const double hi = parse_setting_text(*row, item.substr(colon + 1), what + " high end").si;
    if (!(lo <= hi))
      throw InputError(what + " = " + item.substr(eq + 1) + ": the low end exceeds the high end");
    out.push_back({row->name, lo, hi});
  }
  return out;
}

CellResult certify_point_cell(const ModelSpec& spec, const ParamValues& params, const DataSource& data,
                              const PointResult& r, const std::vector<CellRange>& cell, bool mismatch,
                              long corner_steps) {
  return certify_point_cell(*spec.build(params, data), r, cell, mismatch, corner_steps);
}

long cell_corner_steps(const SolveSettings& st) {
  return st.roa.certify && st.roa.certify_corner ? st.roa.certify_extend_steps : 0;
}

CellResult certify_point_cell(const System& system, const PointResult& r, const std::vector<CellRange>& cell,
                              bool mismatch, long corner_steps) {
  CellResult c;
  c.cell = cell;
  c.mismatch = mismatch;
  const auto loop = system.close_gains(r.gains);
  const auto t0 = std::chrono::steady_clock::now();
  c.cert = system.certify_cell(*loop, cell, mismatch, corner_steps);
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

namespace {
const Setting& row_of(const ModelSpec& spec, const std::string& name) {
  const Setting* s = spec.find(name);
  if (!s) throw InputError("cell " + name + ": unknown parameter");
  return *s;
}
}  // namespace

std::vector<CellJsonKey> cell_json_keys(const ModelSpec& spec) {
  const std::string lu = spec.line_unit;
  return {
      {"ranges", "", "the cell: one object per uncertain parameter, {name, unit, lo, hi} in the parameter's unit "
                     "(as --cell and --set take it)"},
      {"controller", "", "gains: the point's gains, the feedback linearisation at each plant's own parameters (the "
                         "family); point: the whole controller of the point, its model of the plant included "
                         "(--cell-mismatch)"},
      {qualified_key("x_L_certified", lu), lu,
       "proven inner bound of ROA' for every plant of the cell, low side (rounded toward zero)"},
      {qualified_key("x_H_certified", lu), lu,
       "proven inner bound of ROA' for every plant of the cell, high side (rounded toward zero)"},
      {"proof", "", "what was proven: the parameter ranges, the sub-ranges, the checks"},
      {"pieces", "", "sub-ranges the prover split the cell into, each with its own Lyapunov matrix"},
      {"boxes", "", "slabs of the final interval-arithmetic covers, summed over the sub-ranges"},
      {"wall_time_s", "s", "the cell proof's time (a measurement)"},
  };
}

nlohmann::ordered_json cell_json(const ModelSpec& spec, const CellResult& c) {
  nlohmann::ordered_json o;
  nlohmann::ordered_json ranges = nlohmann::ordered_json::array();
  for (const CellRange& r : c.cell) {
    const Setting& s = row_of(spec, r.name);
    nlohmann::ordered_json x;
    x["name"] = r.name;
    x["unit"] = s.unit;
    x["lo"] = r.lo / s.si_per_unit;
    x["hi"] = r.hi / s.si_per_unit;
    ranges.push_back(x);
  }
  o["ranges"] = ranges;
  o["controller"] = c.mismatch ? "point" : "gains";
  const double f = 1.0 / spec.line_si_per_unit;
  o[qualified_key("x_L_certified", spec.line_unit)] = mul_down(c.cert.low, f);
  o[qualified_key("x_H_certified", spec.line_unit)] = mul_down(c.cert.high, f);
  o["proof"] = c.cert.proof;
  o["pieces"] = c.cert.pieces;
  o["boxes"] = c.cert.boxes;
  o["wall_time_s"] = c.wall_s;
  return o;
}

void print_cell_text(const ModelSpec& spec, const CellResult& c, std::ostream& os) {
  std::string names;
  for (const CellRange& r : c.cell) {
    const Setting& s = row_of(spec, r.name);
    names += (names.empty() ? "" : ", ") + r.name + " " + fmt_num(r.lo / s.si_per_unit, "%g") + " .. " +
             fmt_num(r.hi / s.si_per_unit, "%g") + (s.unit.empty() ? "" : " " + s.unit);
  }
  const double f = 1.0 / spec.line_si_per_unit;
  os << "cell               " << names
     << (c.mismatch ? " (the point's controller, its model of the plant included)" : " (the point's gains)") << "\n";
  os << "cell certified     [-" << fixed_toward_zero(mul_down(c.cert.low, f), 3) << ", "
     << fixed_toward_zero(mul_down(c.cert.high, f), 3) << "] " << spec.line_unit
     << " for every value of the cell (" << c.cert.pieces << " sub-range(s), " << fmt_num(c.wall_s, "%.3g")
     << " s)\n";
  os << "cell proof         " << c.cert.proof << "\n";
}

}  // namespace roasweep
