#include "sweeps/schema/results_schema.h"

#include <cmath>

#include "engine/interval.h"
#include "engine/text.h"
#include "sweeps/run/analysis.h"
#include "sweeps/run/cell.h"
#include "sweeps/run/design_point.h"
#include "sweeps/schema/roa_columns.h"

namespace roasweep {

std::string ResultColumn::key() const {
  if (!json_key.empty()) return json_key;
  const std::string u = shown_unit();
  return qualified_key(name, u == "1" ? "" : u);
}

const ResultColumn* ResultSchema::find(const std::string& name) const {
  for (const ResultColumn& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

namespace {

// The model name and its text parameters (medium, controller, ...).
void input_columns(const ModelSpec& spec, std::vector<ResultColumn>& cols) {
  ResultColumn m;
  m.name = "model";
  m.type = ColumnType::text;
  m.description = "model name";
  m.text = [](const PointView& v) { return v.spec.name; };
  m.views = kViewJson;
  cols.push_back(m);
  for (const Setting& p : spec.params) {
    if (p.kind != SettingKind::text) continue;
    ResultColumn c;
    c.name = p.name;
    c.type = ColumnType::text;
    c.description = p.help;
    c.text = [name = p.name](const PointView& v) {
      return v.params.has(name) ? v.params.text(name) : std::string();
    };
    // A path is shown only when the user gave one (the shipped default says nothing).
    c.views = p.is_path ? kViewText : kViewJson | kViewText;
    c.label = p.name;
    if (p.is_path)
      c.text_view = [name = p.name](const PointView& v) {
        return v.params.is_explicit(name) ? v.params.text(name) : std::string();
      };
    cols.push_back(c);
  }
}

// The model's own quantities (ModelSpec::derived, values System::derived()), in /derived.
void derived_columns(const std::vector<Quantity>& derived, std::vector<ResultColumn>& cols) {
  for (std::size_t k = 0; k < derived.size(); ++k) {
    const Quantity& q = derived[k];
    ResultColumn c;
    c.name = q.name;
    c.group = "derived";
    c.unit = q.unit.empty() ? "1" : q.unit;
    c.display_unit = q.display_unit;
    c.display_per_si = q.display_scale;
    c.description = q.help;
    c.number = [k](const PointView& v) { return k < v.result.derived.size() ? v.result.derived[k] : NAN; };
    c.regress_rel = 1e-9;
    c.label = q.name;
    c.text_view = [k, scale = q.display_scale, unit = q.display_unit](const PointView& v) {
      return k < v.result.derived.size() ? fmt_num(v.result.derived[k] * scale, "%.6g") + " " + unit
                                         : std::string("-");
    };
    cols.push_back(c);
  }
}

void gains_column(const ModelSpec& spec, std::vector<ResultColumn>& cols) {
  ResultColumn g;
  g.name = "gains";
  g.type = ColumnType::numbers;
  g.description = spec.gain_names.empty() ? std::string("controller gains")
                                          : "controller gains " + join(spec.gain_names, ", ") + " (" + spec.gain_help + ")";
  g.numbers = [](const PointView& v) { return v.result.gains; };
  g.views = kViewJson | kViewText;
  g.label = "gains";
  g.text_view = [](const PointView& v) {
    std::string s;
    for (std::size_t i = 0; i < v.result.gains.size(); ++i) s += (i ? ", " : "") + fmt_num(v.result.gains[i], "%.10g");
    return "(" + s + ")";
  };
  cols.push_back(g);
}

void settling_columns(std::vector<ResultColumn>& cols) {
  ResultColumn c;
  c.name = "settling_time";
  c.unit = "s";
  c.description = "settling time at the tuning used (2 % of the initial norm, from settling_x0); inf: did not settle";
  c.number = [](const PointView& v) { return v.result.settling_s; };
  c.regress_rel = 1e-3;
  c.label = "settling time";
  c.text_view = [](const PointView& v) {
    return fmt_num(v.result.settling_s, "%.4g") + " s" +
           (v.result.feasible ? "" : "  (ABOVE T_s: no tuning met the constraint)");
  };
  cols.push_back(c);
  ResultColumn f;
  f.name = "settling_feasible";
  f.type = ColumnType::flag;
  f.description = "1 if the settling-time constraint T <= T_s was met, else 0";
  f.number = [](const PointView& v) { return v.result.feasible ? 1.0 : 0.0; };
  f.views = kViewFile | kViewJson;
  cols.push_back(f);
}

void status_columns(std::vector<ResultColumn>& cols) {
  ResultColumn s;
  s.name = "status";
  s.type = ColumnType::bits;
  s.description = "status bits of the point, 0 = ok (see attribute legend)";
  for (const StatusBitInfo& b : status_bits()) s.legend.push_back(b.name);
  s.number = [](const PointView& v) { return static_cast<double>(v.result.status); };
  s.label = "status";
  cols.push_back(s);
  ResultColumn m;
  m.name = "message";
  m.type = ColumnType::text;
  m.description = "error of the point, or the first solver failure's message; empty if none";
  m.text = [](const PointView& v) { return !v.result.error.empty() ? v.result.error : v.result.solver_message; };
  m.json_key = "solver_message";
  m.json_omit_empty = true;
  m.label = "solver failure";
  m.text_view = [](const PointView& v) {
    return v.result.solver_message.empty() ? std::string() : v.result.solver_message + " (the first)";
  };
  cols.push_back(m);
}

void run_columns(std::vector<ResultColumn>& cols) {
  ResultColumn c;
  c.name = "convergence";
  c.type = ColumnType::text;
  c.description = "the stated neighbourhood of the equilibrium counted as converged";
  c.text = [](const PointView& v) { return v.result.convergence; };
  c.views = kViewJson;
  cols.push_back(c);
  ResultColumn vr;
  vr.name = "valid_range";
  vr.type = ColumnType::text;
  vr.description = "where the model holds and what a run outside it does (marked: status extrapolated; or a named stop)";
  vr.text = [](const PointView& v) { return v.result.valid_range; };
  vr.views = kViewJson;
  cols.push_back(vr);
  ResultColumn w;
  w.name = "wall_time";
  w.unit = "s";
  w.description = "wall-clock time spent on the point (a measurement: differs between runs)";
  w.number = [](const PointView& v) { return v.result.wall_s; };
  w.regress_ignore = true;
  w.label = "wall time";
  w.text_view = [](const PointView& v) { return fmt_num(v.result.wall_s, "%.3f") + " s"; };
  cols.push_back(w);
}

}  // namespace

ResultSchema result_schema(const ModelSpec& spec, const SolveSettings& st) {
  std::vector<ResultColumn> cols;
  input_columns(spec, cols);
  derived_columns(spec.derived, cols);
  if (spec.tuning) tuning_columns(*spec.tuning, cols);
  gains_column(spec, cols);
  roa_columns(spec, st, cols);
  decided_columns(spec, cols);
  certified_columns(spec, st, cols);
  sensitivity_columns(spec, st, cols);
  paper_columns(spec, cols);
  settling_columns(cols);
  count_columns(cols);
  analysis_columns(spec, st, cols);  // [analysis] summaries (sweeps/run/analysis.h)
  design_columns(spec, st, cols);    // a designed point's (sweeps/run/design_point.h)
  cell_columns(spec, st, cols);      // a sweep's parameter cells (sweeps/run/cell.h)
  status_columns(cols);
  run_columns(cols);
  return ResultSchema{std::move(cols)};
}

}  // namespace roasweep
