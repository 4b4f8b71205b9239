// The views of the result-column schema (sweeps/schema/results_schema.h): journal record, HDF5
// datasets, JSON, text. Each iterates the columns; none names a quantity.
#include <cmath>

#include "engine/interval.h"
#include "engine/text.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

// ---- views ------------------------------------------------------------------------------

namespace {

std::string record_key(const ResultColumn& c) {
  return c.group == "results" ? c.name : c.group + "/" + c.name;
}

h5::DType file_type(ColumnType t) {
  switch (t) {
    case ColumnType::real: return h5::DType::f64;
    case ColumnType::integer: return h5::DType::i64;
    case ColumnType::flag:
    case ColumnType::tristate:
    case ColumnType::enumeration: return h5::DType::i8;
    case ColumnType::bits: return h5::DType::i32;
    case ColumnType::text: return h5::DType::str;
    case ColumnType::numbers: break;
  }
  return h5::DType::f64;
}

std::string legend_text(const ResultColumn& c) {
  std::string s;
  if (c.type == ColumnType::bits) {
    for (const StatusBitInfo& b : status_bits())
      s += (s.empty() ? "" : ", ") + std::to_string(b.bit) + " " + b.name;
  } else {
    for (std::size_t i = 0; i < c.legend.size(); ++i)
      s += (s.empty() ? "" : ", ") + std::to_string(i) + " " + c.legend[i];
  }
  return s;
}

}  // namespace

JournalRecord record_of(const ResultSchema& schema, const PointView& v) {
  JournalRecord j;
  for (const ResultColumn& c : schema.columns) {
    if (!(c.views & kViewFile)) continue;
    if (c.type == ColumnType::text) j.texts[record_key(c)] = c.text(v);
    else j.numbers[record_key(c)] = c.number(v);
  }
  return j;
}

JournalRecord error_record(const ResultSchema& schema, const std::string& message, double wall_s) {
  static const ModelSpec none;
  static const ParamValues no_params;
  static const SolveSettings no_settings;
  PointResult r;
  r.status = kStatusError;
  r.error = message;
  r.roa.low.boundary = r.roa.high.boundary = NAN;
  r.settling_s = NAN;
  r.feasible = false;
  r.wall_s = wall_s;
  return record_of(schema, PointView{none, no_params, no_settings, r});
}

void add_result_datasets(const ResultSchema& schema, const std::vector<JournalRecord>& recs,
                         ResultsFile& file) {
  const std::size_t n = recs.size();
  for (const ResultColumn& c : schema.columns) {
    if (!(c.views & kViewFile)) continue;
    ResultDataset d;
    d.name = c.name;
    d.type = file_type(c.type);
    d.units = c.type == ColumnType::text ? "" : c.type == ColumnType::real ? c.unit : "";
    d.description = c.description;
    const std::string key = record_key(c);
    if (c.type == ColumnType::text) {
      d.texts.resize(n);
      for (std::size_t i = 0; i < n; ++i) d.texts[i] = recs[i].text(key);
    } else {
      d.values.resize(n);
      for (std::size_t i = 0; i < n; ++i) d.values[i] = recs[i].number(key, NAN);
    }
    if (!c.display_unit.empty() && c.display_unit != c.unit) {
      d.attrs.push_back(ResultAttr::txt("display_unit", c.display_unit));
      d.attrs.push_back(ResultAttr::real("display_per_si", c.display_per_si));
    }
    if (c.regress_ignore) d.attrs.push_back(ResultAttr::integer("regress_ignore", 1));
    d.attrs.push_back(ResultAttr::real("regress_abs", c.regress_abs));
    d.attrs.push_back(ResultAttr::real("regress_rel", c.regress_rel));
    if (c.type == ColumnType::bits || c.type == ColumnType::enumeration)
      d.attrs.push_back(ResultAttr::txt("legend", legend_text(c)));
    (c.group == "derived" ? file.derived : file.results).push_back(std::move(d));
  }
}

nlohmann::ordered_json point_json(const ResultSchema& schema, const PointView& v) {
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (const ResultColumn& c : schema.columns) {
    if (!(c.views & kViewJson)) continue;
    nlohmann::ordered_json val;
    switch (c.type) {
      case ColumnType::real: {
        const double x = c.number(v);
        if (c.json_omit_empty && std::isnan(x)) continue;
        val = std::isfinite(x) ? nlohmann::ordered_json(c.lower_bound ? mul_down(x, c.display_per_si)
                                                                      : x * c.display_per_si)
                               : nlohmann::ordered_json();
        break;
      }
      case ColumnType::integer: val = static_cast<long>(c.number(v)); break;
      case ColumnType::flag: val = c.number(v) != 0; break;
      case ColumnType::tristate: {
        const double x = c.number(v);
        if (x >= 0) val = x > 0;
        break;
      }
      case ColumnType::enumeration: {
        const auto i = static_cast<std::size_t>(c.number(v));
        val = i < c.legend.size() ? c.legend[i] : std::string("?");
        break;
      }
      case ColumnType::bits: val = status_text(static_cast<int>(c.number(v))); break;
      case ColumnType::text: {
        const std::string t = c.text(v);
        if (c.json_omit_empty && t.empty()) continue;
        val = t;
        break;
      }
      case ColumnType::numbers: {
        val = nlohmann::ordered_json::array();
        for (double x : c.numbers(v)) val.push_back(std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json());
        break;
      }
    }
    if (c.json_group.empty()) o[c.key()] = val;
    else o[c.json_group][c.key()] = val;
  }
  return o;
}

void print_point_text(const ResultSchema& schema, const PointView& v, std::ostream& os) {
  os << "roasweep roa: " << v.spec.name << " (" << v.spec.source << ")\n";
  for (const ResultColumn& c : schema.columns) {
    if (!(c.views & kViewText) || c.label.empty()) continue;
    std::string value;
    if (c.text_view) value = c.text_view(v);
    else if (c.type == ColumnType::text) value = c.text(v);
    else if (c.type == ColumnType::bits) value = status_text(static_cast<int>(c.number(v)));
    else value = fmt_num(c.number(v) * c.display_per_si, "%.6g") + (c.shown_unit().empty() ? "" : " " + c.shown_unit());
    if (value.empty()) continue;
    const std::string& k = c.label;
    os << "  " << k << std::string(k.size() < 18 ? 18 - k.size() : 1, ' ') << value << "\n";
  }
}

}  // namespace roasweep
