#include "sweeps/schema/roa_columns.h"

#include <cmath>

#include "engine/interval.h"
#include "engine/text.h"

namespace roasweep {

namespace {

double tri(const std::optional<bool>& b) { return b ? (*b ? 1.0 : 0.0) : -1.0; }

std::string line_value(const PointView& v, double si, const char* f = "%.3f") {
  return fmt_num(si / v.spec.line_si_per_unit, f);
}

// A per-point length along the ROA' line: SI unit in the file, the model's line unit shown
// (x_L, x_H, P, their certified bounds and spreads, the paper's values).
ResultColumn line_length_column(const ModelSpec& spec, std::string name, std::string description) {
  ResultColumn c;
  c.name = std::move(name);
  c.unit = spec.line_si_unit;
  c.display_unit = spec.line_unit;
  c.display_per_si = 1.0 / spec.line_si_per_unit;
  c.description = std::move(description);
  c.views = kViewFile | kViewJson;
  return c;
}

// "[-low, high]" of an interval given in SI, in the display unit (per_si), 3 decimals.
std::string interval_text(double low, double high, double per_si) {
  return "[-" + fmt_num(low * per_si, "%.3f") + ", " + fmt_num(high * per_si, "%.3f") + "]";
}

std::string side_note(const PointView& v, const RoaSide& s) {
  std::string n;
  if (s.limited) n += " (converged up to the scan limit: a lower bound)";
  if (s.interval && !*s.interval)
    n += " (NOT an interval: x0 = " + line_value(v, s.first_gap) + " " + v.spec.line_unit + " breaks it)";
  return n;
}

}  // namespace

// Columns of the controller's tuning parameter (beta, rho), when the model has one.
void tuning_columns(const TuningSpec& t, std::vector<ResultColumn>& cols) {
  ResultColumn c;
  c.name = t.name;
  c.unit = "1";
  c.description = "controller tuning " + t.name + " used (the optimised value, or the fixed one): " + t.help;
  c.number = [](const PointView& v) { return v.result.tunable ? v.result.tuning : NAN; };
  c.regress_rel = 1e-2;
  c.label = t.name;
  c.text_view = [name = t.name](const PointView& v) {
    const SolveSettings& st = v.settings;
    if (!st.gains.empty()) return std::string("- (the controller given by its gains)");
    if (st.design) return std::string("- (a designed controller: see design)");
    const std::string how =
        v.result.optimized
            ? " (optimised over [" + fmt_num(st.tuning.lo, "%.3g") + ", " + fmt_num(st.tuning.hi, "%.3g") +
                  "], T_s <= " + fmt_num(st.tuning.settling_max_s, "%.3g") + " s)"
            : " (fixed)";
    return fmt_num(v.result.tuning, "%.6g") + how;
  };
  cols.push_back(c);
  ResultColumn o;
  o.name = t.name + "_optimized";
  o.type = ColumnType::flag;
  o.description = "whether " + t.name + " was optimised (else fixed)";
  o.number = [](const PointView& v) { return v.result.optimized ? 1.0 : 0.0; };
  o.views = kViewJson;
  cols.push_back(o);
  ResultColumn n;
  n.name = "tuning_name";
  n.type = ColumnType::text;
  n.description = "name of the controller's tuning parameter";
  n.text = [name = t.name](const PointView&) { return name; };
  n.views = kViewJson;
  cols.push_back(n);
}

// x_L, x_H, P, and the text line that shows them.
void roa_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols) {
  auto boundary = [&](const char* name, const char* desc, std::function<double(const PointResult&)> get) {
    ResultColumn c = line_length_column(spec, name, desc);
    c.number = [get](const PointView& v) { return get(v.result); };
    c.regress_abs = st.roa.tol;
    cols.push_back(c);
  };
  boundary("x_L", "ROA' lower side: the loop converges from every displacement in [-x_L, 0] (to within tol)",
           [](const PointResult& r) { return r.roa.low.boundary; });
  boundary("x_H", "ROA' upper side: the loop converges from every displacement in [0, x_H] (to within tol)",
           [](const PointResult& r) { return r.roa.high.boundary; });
  boundary("P", "payoff P = min(x_L, x_H), maximised over the tuning when optimised",
           [](const PointResult& r) { return r.roa.payoff(); });
  ResultColumn line;
  line.name = "roa";
  line.type = ColumnType::text;
  line.views = kViewText;
  line.label = "ROA'";
  line.text_view = [](const PointView& v) {
    std::string s = "[-" + line_value(v, v.result.roa.low.boundary) + ", " +
                    line_value(v, v.result.roa.high.boundary) + "] " + v.spec.line_unit +
                    "  (tolerance " + line_value(v, v.settings.roa.tol, "%.3g") + " " + v.spec.line_unit + ")";
    for (const auto& [side, name] : {std::pair{&v.result.roa.low, "x_L"}, std::pair{&v.result.roa.high, "x_H"}}) {
      const std::string n = side_note(v, *side);
      if (!n.empty()) s += "\n    " + std::string(name) + ":" + n;
    }
    return s;
  };
  cols.push_back(line);
  for (const auto& [name, side] : {std::pair{"x_L_interval", -1}, std::pair{"x_H_interval", +1}}) {
    ResultColumn c;
    c.name = name;
    c.type = ColumnType::tristate;
    c.description = std::string("1 the converging set along the ") + (side < 0 ? "negative" : "positive") +
                    " line is an interval, 0 it is not, -1 not checked";
    c.number = [side](const PointView& v) {
      return tri(side < 0 ? v.result.roa.low.interval : v.result.roa.high.interval);
    };
    c.views = kViewFile;
    cols.push_back(c);
  }
  ResultColumn iv;
  iv.name = "interval";
  iv.type = ColumnType::tristate;
  iv.description = "whether the converging set along the line is an interval on both sides (null: not checked)";
  iv.number = [](const PointView& v) {
    const auto& lo = v.result.roa.low.interval;
    const auto& hi = v.result.roa.high.interval;
    if (!lo || !hi) return -1.0;
    return *lo && *hi ? 1.0 : 0.0;
  };
  iv.views = kViewJson;
  cols.push_back(iv);
}

// What decided each side (engine/roa_search.h RoaSide: the run at the final bracket's upper
// end): its Outcome, time, stop event and whether it left the model's valid range.
void decided_columns(const ModelSpec& spec, std::vector<ResultColumn>& cols) {
  std::vector<std::string> outcomes;
  for (int i = 0; i < kNumOutcomes; ++i) outcomes.emplace_back(outcome_name(static_cast<Outcome>(i)));
  outcomes.push_back("none");  // a side that converged up to the scan limit
  const double per_si = 1.0 / spec.line_si_per_unit;
  for (const auto& [s, low] : {std::pair{"x_L", true}, std::pair{"x_H", false}}) {
    const std::string side = s;
    auto get = [low](const PointView& v) -> const RoaSide& { return low ? v.result.roa.low : v.result.roa.high; };
    ResultColumn d;
    d.name = side + "_decided_by";
    d.type = ColumnType::enumeration;
    d.legend = outcomes;
    d.description = "Outcome of the run that decided " + side + ": the first non-converging run at the final "
                    "bracket (captured, escaped, diverged: the closed loop; undecided: the horizon); none: "
                    "converged up to the scan limit";
    d.number = [get](const PointView& v) {
      const RoaSide& r = get(v);
      return r.decided ? static_cast<double>(r.decided->outcome) : static_cast<double>(kNumOutcomes);
    };
    d.label = side + " decided by";
    d.text_view = [get, per_si, unit = spec.line_unit](const PointView& v) {
      const RoaSide& r = get(v);
      if (!r.decided) return std::string("none: converged up to the scan limit (a lower bound)");
      std::string t = std::string(outcome_name(r.decided->outcome)) + " at " +
                      fmt_num(r.decided->displacement * per_si, "%.3f") + " " + unit + " after " +
                      fmt_num(r.decided->t_end_s, "%.3g") + " s";
      if (!r.decided->event.empty()) t += " (" + r.decided->event + ")";
      if (r.decided->left_valid_range) t += "; left the valid range (" + r.decided->valid_range_event + ")";
      if (r.inside_left_valid_range) t += "; runs inside the interval left the valid range too";
      if (r.horizon_limited)
        t += "\n    still undecided at the " + fmt_num(r.decided->horizon_s, "%g") +
             " s horizon: the horizon, not the loop, decided it; try --extend-undecided or --horizon " +
             fmt_num(4 * r.decided->horizon_s, "%g");
      return t;
    };
    cols.push_back(d);
    ResultColumn t;
    t.name = side + "_decided_t";
    t.unit = "s";
    t.description = "end time of the run that decided " + side + "; NaN: none";
    t.number = [get](const PointView& v) { return get(v).decided ? get(v).decided->t_end_s : NAN; };
    t.regress_rel = 5e-2;
    t.views = kViewFile | kViewJson;
    cols.push_back(t);
    ResultColumn e;
    e.name = side + "_decided_event";
    e.type = ColumnType::text;
    e.description = "stop event that ended the run that decided " + side + " (\"\" if none)";
    e.text = [get](const PointView& v) { return get(v).decided ? get(v).decided->event : std::string(); };
    e.views = kViewFile | kViewJson;
    cols.push_back(e);
    ResultColumn x;
    x.name = side + "_extrapolated";
    x.type = ColumnType::flag;
    x.description = "1 if the run that decided " + side + " left the model's valid range (force extrapolated)";
    x.number = [get](const PointView& v) { return get(v).decided && get(v).decided->left_valid_range ? 1.0 : 0.0; };
    x.views = kViewFile | kViewJson;
    cols.push_back(x);
    ResultColumn i;
    i.name = side + "_inside_extrapolated";
    i.type = ColumnType::flag;
    i.description = "1 if a run inside [0, " + side + "] left the model's valid range";
    i.number = [get](const PointView& v) { return get(v).inside_left_valid_range ? 1.0 : 0.0; };
    i.views = kViewFile | kViewJson;
    cols.push_back(i);
  }
}

// The proven inner interval (x_L_certified, x_H_certified) and what proves it.
void certified_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols) {
  const double per_si = 1.0 / spec.line_si_per_unit;
  for (const auto& [s, low] : {std::pair{"x_L", true}, std::pair{"x_H", false}}) {
    ResultColumn c = line_length_column(spec, std::string(s) + "_certified",
                                        "proven inner bound of ROA' (every displacement up to it converges: "
                                        "interval arithmetic, docs/models.md); NaN: no certificate");
    c.number = [low](const PointView& v) {
      const auto& ci = v.result.roa.certified;
      return ci ? (low ? ci->low : ci->high) : NAN;
    };
    c.lower_bound = true;
    c.regress_rel = 5e-3;
    cols.push_back(c);
  }
  ResultColumn cl;
  cl.name = "certified";
  cl.type = ColumnType::text;
  cl.description = "what the certified inner interval proves and how";
  cl.text = [](const PointView& v) { return v.result.roa.certified ? v.result.roa.certified->proof : std::string(); };
  cl.views = kViewJson | kViewText;
  cl.json_key = "certified_proof";
  cl.json_omit_empty = true;
  cl.label = "certified";
  cl.text_view = [per_si, unit = spec.line_unit, st](const PointView& v) -> std::string {
    const auto& ci = v.result.roa.certified;
    if (!ci) return st.roa.certify ? "none (no proof for this loop)" : "";
    // rounded inward: the printed interval lies inside the proven one
    return "[-" + fixed_toward_zero(mul_down(ci->low, per_si), 3) + ", " +
           fixed_toward_zero(mul_down(ci->high, per_si), 3) + "] " + unit + "  (proven: " + ci->proof + ")";
  };
  cols.push_back(cl);
}

// The sensitivity spread of each side and the boundaries under each perturbed assumption.
void sensitivity_columns(const ModelSpec& spec, const SolveSettings& st, std::vector<ResultColumn>& cols) {
  const double per_si = 1.0 / spec.line_si_per_unit;
  for (const auto& [s, low] : {std::pair{"x_L", true}, std::pair{"x_H", false}}) {
    ResultColumn c = line_length_column(spec, std::string(s) + "_spread",
                                        "max - min of the boundary over the nominal result and every perturbed "
                                        "assumption (sensitivity); NaN: not computed");
    c.number = [low](const PointView& v) {
      const auto& s = v.result.sensitivity;
      return s ? (low ? s->low_spread : s->high_spread) : NAN;
    };
    c.regress_abs = st.roa.tol;
    c.json_omit_empty = true;
    cols.push_back(c);
  }
  ResultColumn sv;
  sv.name = "sensitivity";
  sv.type = ColumnType::text;
  sv.description = "the boundaries under each perturbed assumption";
  sv.text = [per_si](const PointView& v) -> std::string {
    if (!v.result.sensitivity) return "";
    std::string t;
    for (const PerturbedRoa& p : v.result.sensitivity->perturbations)
      t += (t.empty() ? "" : "; ") + p.name + ": " + interval_text(p.low.boundary, p.high.boundary, per_si);
    return t;
  };
  sv.views = kViewJson | kViewText;
  sv.json_omit_empty = true;
  sv.label = "sensitivity";
  sv.text_view = [per_si, unit = spec.line_unit](const PointView& v) -> std::string {
    const auto& s = v.result.sensitivity;
    if (!s) return "";
    std::string t = "spread x_L " + fmt_num(s->low_spread * per_si, "%.3f") + " " + unit + ", x_H " +
                    fmt_num(s->high_spread * per_si, "%.3f") + " " + unit + " over " +
                    std::to_string(s->perturbations.size()) + " perturbed assumptions" +
                    (s->assumption_sensitive ? " (ASSUMPTION SENSITIVE)" : "");
    for (const PerturbedRoa& p : s->perturbations)
      t += "\n    " + p.name + ": " + interval_text(p.low.boundary, p.high.boundary, per_si) + " " + unit;
    return t;
  };
  cols.push_back(sv);
}

void paper_columns(const ModelSpec& spec, std::vector<ResultColumn>& cols) {
  for (const auto& [name, high] : {std::pair{"paper_x_L", false}, std::pair{"paper_x_H", true}}) {
    ResultColumn c = line_length_column(spec, name, std::string(high ? "x_H" : "x_L") +
                                                          " quoted by the model's source paper for this point; NaN if none");
    c.number = [high](const PointView& v) {
      return v.result.paper ? (high ? v.result.paper->x_H : v.result.paper->x_L) : NAN;
    };
    c.json_omit_empty = true;
    cols.push_back(c);
  }
  ResultColumn src;
  src.name = "paper_source";
  src.type = ColumnType::text;
  src.description = "where the paper quotes ROA' for these parameters";
  src.text = [](const PointView& v) { return v.result.paper ? v.result.paper->source : std::string(); };
  src.views = kViewJson | kViewText;
  src.json_omit_empty = true;
  src.label = "paper";
  src.text_view = [](const PointView& v) -> std::string {
    if (!v.result.paper) return "";
    return "[-" + fmt_num(v.result.paper->x_L / v.spec.line_si_per_unit, "%.1f") + ", " +
           fmt_num(v.result.paper->x_H / v.spec.line_si_per_unit, "%.1f") + "] " + v.spec.line_unit + " (" +
           v.result.paper->source + (v.result.paper->caveat.empty() ? "" : "; " + v.result.paper->caveat) + ")";
  };
  cols.push_back(src);
}

void count_columns(std::vector<ResultColumn>& cols) {
  ResultColumn sims;
  sims.name = "simulations";
  sims.type = ColumnType::integer;
  sims.description = "number of simulations run for the point (all outcomes)";
  sims.number = [](const PointView& v) { return static_cast<double>(v.result.counts.total()); };
  sims.label = "simulations";
  sims.text_view = [](const PointView& v) {
    std::string oc;
    for (int i = 0; i < kNumOutcomes; ++i)
      if (v.result.counts.n[i])
        oc += (oc.empty() ? "" : ", ") + std::string(outcome_name(static_cast<Outcome>(i))) + " " +
              std::to_string(v.result.counts.n[i]);
    return std::to_string(v.result.counts.total()) + " (" + oc + ")";
  };
  cols.push_back(sims);
  ResultColumn ext;
  ext.name = "count_extended";
  ext.type = ColumnType::integer;
  ext.description = "runs re-run with a longer horizon because they were undecided (extend_undecided)";
  ext.number = [](const PointView& v) {
    return static_cast<double>(v.result.roa.low.extended + v.result.roa.high.extended);
  };
  ext.views = kViewFile | kViewJson;
  cols.push_back(ext);
  for (int i = 0; i < kNumOutcomes; ++i) {
    const std::string o(outcome_name(static_cast<Outcome>(i)));
    ResultColumn c;
    c.name = "count_" + o;
    c.type = ColumnType::integer;
    c.description = "number of simulations of the point that ended " + o;
    c.number = [i](const PointView& v) { return static_cast<double>(v.result.counts.n[i]); };
    c.views = kViewFile | kViewJson;
    c.json_group = "outcomes";
    c.json_key = o;
    cols.push_back(c);
  }
}

}  // namespace roasweep
