// The result columns of a designed point (SolveSettings::design; docs/design.md): the
// designed gains and coordinates (full precision, so each point replays with
// `roa --gains`), the tuned controller it started from, the design's summary and the
// tolerance check. Only a run with tuning = design has them.
#include <cmath>

#include "engine/text.h"
#include "sweeps/run/design_point.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

void design_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols) {
  if (!st.design) return;
  using Get = std::function<double(const DesignSummary&)>;
  auto add = [&](const std::string& name, ColumnType type, const std::string& unit, const std::string& desc, Get get,
                 double fallback, unsigned views = kViewFile | kViewJson) {
    ResultColumn c;
    c.name = name;
    c.type = type;
    c.unit = unit;
    if (unit == spec.line_si_unit) {
      c.display_unit = spec.line_unit;
      c.display_per_si = 1.0 / spec.line_si_per_unit;
      c.regress_abs = st.roa.tol;
    }
    c.description = desc;
    c.number = [get, fallback](const PointView& v) { return v.result.design ? get(*v.result.design) : fallback; };
    c.views = views;
    cols.push_back(c);
    return &cols.back();
  };
  const std::string m = spec.line_si_unit;
  for (std::size_t i = 0; i < spec.gain_names.size(); ++i) {
    ResultColumn* c = add("gain_" + spec.gain_names[i], ColumnType::real, "",
                          "designed controller: gain " + spec.gain_names[i] + " (" + spec.gain_help +
                              "); give all gain_* back as --gains (or [controller] gains) to replay the point",
                          [](const DesignSummary&) { return NAN; }, NAN);
    c->number = [i](const PointView& v) {
      return v.result.design && i < v.result.gains.size() ? v.result.gains[i] : NAN;
    };
    c->regress_rel = 1e-6;
  }
  {
    ResultColumn c;
    c.name = "design_z";
    c.type = ColumnType::text;
    c.description = "the designed controller's coordinates in the model's design space, name=value "
                    "(docs/design.md; the tuned controller's when the design kept it)";
    c.text = [](const PointView& v) {
      std::string t;
      if (v.result.design)
        for (std::size_t i = 0; i < v.result.design->z.size() && i < v.result.design->names.size(); ++i)
          t += (i ? "," : "") + v.result.design->names[i] + "=" + fmt_num(v.result.design->z[i], "%.6g");
      return t;
    };
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  }
  add("tuned_x_L", ColumnType::real, m, "x_L of the tuned controller the design started from (its incumbent)",
      [](const DesignSummary& d) { return d.tuned_x_L; }, NAN);
  add("tuned_x_H", ColumnType::real, m, "x_H of the tuned controller the design started from",
      [](const DesignSummary& d) { return d.tuned_x_H; }, NAN);
  add("tuned_P", ColumnType::real, m, "P = min(x_L, x_H) of the tuned controller the design started from",
      [](const DesignSummary& d) { return std::min(d.tuned_x_L, d.tuned_x_H); }, NAN);
  add("P_gain", ColumnType::real, m, "P of the designed controller minus P of the tuned one (>= 0 when the tuned one is feasible)",
      [](const DesignSummary&) { return NAN; }, NAN)
      ->number = [](const PointView& v) {
    return v.result.design ? v.result.roa.payoff() - std::min(v.result.design->tuned_x_L, v.result.design->tuned_x_H)
                           : NAN;
  };
  if (spec.tuning) {
    ResultColumn* c = add("tuned_" + spec.tuning->name, ColumnType::real, "1",
                          "the tuned controller's " + spec.tuning->name + " (optimised or fixed)",
                          [](const DesignSummary& d) { return d.tuned_tuning; }, NAN);
    c->regress_rel = 1e-2;
  }
  add("tuned_settling_time", ColumnType::real, "s", "settling time of the tuned controller",
      [](const DesignSummary& d) { return d.tuned_settling_s; }, NAN)
      ->regress_rel = 1e-3;
  add("tuned_settling_feasible", ColumnType::flag, "", "1 if the tuned controller met the settling constraint",
      [](const DesignSummary& d) { return d.tuned_feasible ? 1.0 : 0.0; }, 0.0);
  {
    ResultColumn* c = add("tuned_status", ColumnType::bits, "", "status bits of the tuned controller's point",
                          [](const DesignSummary& d) { return static_cast<double>(d.tuned_status); },
                          static_cast<double>(kStatusError));
    for (const StatusBitInfo& b : status_bits()) c->legend.push_back(b.name);
  }
  add("design_candidates", ColumnType::integer, "", "candidate controllers the design evaluated",
      [](const DesignSummary& d) { return static_cast<double>(d.candidates); }, -1.0)
      ->regress_ignore = true;
  add("design_rounds", ColumnType::integer, "", "rounds of the design (start, global, seeds, local searches)",
      [](const DesignSummary& d) { return static_cast<double>(d.rounds); }, -1.0)
      ->regress_ignore = true;
  add("design_search_simulations", ColumnType::integer, "",
      "simulations of the design's search (inner ROA': no certificate, no interval check); the point's "
      "simulation counts are the whole design's",
      [](const DesignSummary& d) { return static_cast<double>(d.search_simulations); }, -1.0)
      ->regress_ignore = true;
  add("design_kept_tuned", ColumnType::flag, "",
      "1 if no candidate beat the tuned controller by a bisection tolerance: the design is the tuned controller",
      [](const DesignSummary& d) { return d.kept_tuned ? 1.0 : 0.0; }, 0.0);
  add("design_fell_back", ColumnType::flag, "",
      "1 if the best candidate was not better than the tuned controller on the full ROA' search: the tuned one is reported",
      [](const DesignSummary& d) { return d.fell_back ? 1.0 : 0.0; }, 0.0);
  {
    ResultColumn c;
    c.name = "design_objective";
    c.type = ColumnType::text;
    c.description = "what the design maximised under the settling constraint: P (min(x_L, x_H)), slice_area, "
                    "min_lost_displacement, basin_fraction or certified ([controller] design_objective)";
    c.text = [](const PointView& v) { return v.result.design ? v.result.design->objective : std::string(); };
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  }
  {
    ResultColumn c;
    c.name = "design_objective_is";
    c.type = ColumnType::text;
    c.description = "what design_objective_value is: sample (a measured value: P's bisected boundaries, a slice's "
                    "sampled rays, a Monte Carlo fraction), upper_bound (the smallest lost displacement found) or "
                    "lower_bound (the certified interval, a proof)";
    c.text = [](const PointView& v) { return v.result.design ? v.result.design->objective_is : std::string(); };
    c.views = kViewFile | kViewJson;
    cols.push_back(c);
  }
  {
    // The objective's unit: the line's (P, certified), the slice area's, or 1.
    const std::string& obj = st.design_options.objective;
    std::string unit = obj == "P" || obj == "certified" ? m : "1";
    bool area = false;  // copied: `add` below grows cols
    ResultColumn proto;
    if (obj == "slice_area")
      for (const ResultColumn& c : cols)
        if (c.name == "slice_area") {
          area = true;
          proto = c;
        }
    auto value_column = [&](const std::string& name, const std::string& desc, Get get) {
      ResultColumn* c = add(name, ColumnType::real, area ? proto.unit : unit, desc, get, NAN);
      if (area) {
        c->display_unit = proto.display_unit;
        c->display_per_si = proto.display_per_si;
        c->regress_abs = proto.regress_abs;
        c->regress_rel = proto.regress_rel;
      }
    };
    value_column("design_objective_value",
                 "the designed controller's design_objective (P and certified in the line's unit, slice_area as "
                 "slice_area, min_lost_displacement in reference magnitudes, basin_fraction as a fraction)",
                 [](const DesignSummary& d) { return d.objective_value; });
    value_column("tuned_objective_value",
                 "the tuned controller's design_objective, the same measurement; design_objective_value >= it "
                 "whenever the tuned controller is feasible",
                 [](const DesignSummary& d) { return d.tuned_objective_value; });
  }
  add("check_x_L", ColumnType::real, m,
      "the check: x_L re-bisected from its bracket with rtol, atol and the bisection tolerance / 100",
      [](const DesignSummary& d) { return d.checked ? d.check_x_L : NAN; }, NAN);
  add("check_x_H", ColumnType::real, m,
      "the check: x_H re-bisected from its bracket with rtol, atol and the bisection tolerance / 100",
      [](const DesignSummary& d) { return d.checked ? d.check_x_H : NAN; }, NAN);
  add("check_agrees", ColumnType::flag, "",
      "1 if both re-bisected boundaries are within the bisection tolerance of x_L and x_H",
      [](const DesignSummary& d) { return d.checked && d.check_agrees ? 1.0 : 0.0; }, 0.0);
  {
    ResultColumn c;
    c.name = "design";
    c.type = ColumnType::text;
    c.description = "the design in one line";
    c.label = "design";
    c.views = kViewText;
    c.text = [](const PointView&) { return std::string(); };
    c.text_view = [spec](const PointView& v) {
      if (!v.result.design) return std::string("-");
      const DesignSummary& d = *v.result.design;
      const double u = 1.0 / spec.line_si_per_unit;
      std::string z;
      for (std::size_t i = 0; i < d.z.size() && i < d.names.size(); ++i)
        z += (i ? ", " : "") + d.names[i] + " = " + fmt_num(d.z[i], "%.4g");
      return "P " + fmt_num(std::min(d.tuned_x_L, d.tuned_x_H) * u, "%.4f") + " -> " +
             fmt_num(v.result.roa.payoff() * u, "%.4f") + " " + spec.line_unit + " (" +
             (d.kept_tuned ? "tuned controller kept" : d.fell_back ? "fell back to the tuned controller" : z) +
             "); " + std::to_string(d.candidates) + " candidates; check " +
             (d.check_agrees ? "agrees" : "DISAGREES") + " [-" + fmt_num(d.check_x_L * u, "%.4f") + ", " +
             fmt_num(d.check_x_H * u, "%.4f") + "]";
    };
    cols.push_back(c);
  }
}

}  // namespace roasweep
