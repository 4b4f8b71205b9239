// The result-column schema (docs/architecture.md, "One schema, many views"): one table of
// every quantity a point's result reports — name, SI unit, display unit, type, description,
// how it is read off a PointResult, its default regression tolerance — built per run from
// the model's spec (its tuning parameter's name, its derived quantities). The journal
// record, the HDF5 results file (dataset, units and the metadata attributes `regress` and
// `info` read back), `roa --json`, `roa`'s text and `simulate` iterate this table; none of
// them lists a quantity by hand. Adding a quantity is adding a row here (or, for a model's
// own quantity, a Quantity in its ModelSpec::derived with its value in System::derived()).
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "models/model.h"
#include "outputs/journal.h"
#include "outputs/results_file.h"
#include "sweeps/run/point.h"

namespace roasweep {

// Everything a column's getter may read.
struct PointView {
  const ModelSpec& spec;
  const ParamValues& params;
  const SolveSettings& settings;
  const PointResult& result;
};

enum class ColumnType {
  real,         // f64, SI unit, shown × display_per_si in display_unit
  integer,      // i64 (counts)
  flag,         // i8 0/1; JSON true/false
  tristate,     // i8 1/0/-1; JSON true/false/null
  enumeration,  // i8 index into `legend`; JSON the name
  bits,         // i32 status bits; JSON "ok" or "a+b" (legend: bit names)
  text,         // string
  numbers,      // a list of reals (JSON/text only)
};

// Which views show a column.
enum ColumnViews : unsigned {
  kViewFile = 1,  // journal + HDF5 (+ info, regress, merge)
  kViewJson = 2,
  kViewText = 4,
  kViewAll = 7,
};

struct ResultColumn {
  std::string name;               // dataset name, regress name, JSON key stem
  std::string group = "results";  // HDF5 group: "results" or "derived"
  ColumnType type = ColumnType::real;
  std::string unit;               // SI unit of the stored value ("m"; "1" dimensionless; "" none)
  std::string display_unit;       // unit of JSON / text values ("mm"); "" = unit
  double display_per_si = 1.0;
  // A proven lower bound (a certified length): shown values rounded toward zero, never up.
  bool lower_bound = false;
  std::string description;
  std::vector<std::string> legend;  // enumeration names by value; bits: see status_bits()
  std::function<double(const PointView&)> number;               // numeric types
  std::function<std::string(const PointView&)> text;            // text type
  std::function<std::vector<double>(const PointView&)> numbers;  // numbers type
  // Default regression tolerance: |cand - base| <= max(abs, rel |base|), abs in SI.
  double regress_abs = 0, regress_rel = 0;
  bool regress_ignore = false;    // a measurement (wall time): never compared
  unsigned views = kViewAll;
  std::string json_key;           // "" = qualified_key(name, display unit)
  std::string json_group;         // nest under this JSON object (e.g. "outcomes")
  bool json_omit_empty = false;   // leave out when NaN / empty text
  std::string label;              // text view label; "" = not in the text view
  // Text view value; default: the number in the display unit (%.6g) or the text.
  std::function<std::string(const PointView&)> text_view;

  std::string key() const;        // the JSON key
  std::string shown_unit() const { return display_unit.empty() ? unit : display_unit; }
};

struct ResultSchema {
  std::vector<ResultColumn> columns;
  const ResultColumn* find(const std::string& name) const;
};

// The columns of every point of `spec`'s results (its derived quantities: ModelSpec::derived).
ResultSchema result_schema(const ModelSpec& spec, const SolveSettings& settings);

// ---- views ------------------------------------------------------------------------------

// A point as a journal record: every file column by name (numbers SI, texts).
JournalRecord record_of(const ResultSchema& schema, const PointView& v);
// A point that could not be evaluated (status error, message), as a record.
JournalRecord error_record(const ResultSchema& schema, const std::string& message, double wall_s);

// The per-point datasets of /results and /derived from the records (in point order), each
// with units, description and the metadata attributes (display_unit, display_per_si,
// regress_abs, regress_rel, regress_ignore, legend) that info and regress read.
void add_result_datasets(const ResultSchema& schema, const std::vector<JournalRecord>& recs,
                         ResultsFile& file);

// `roa --json`: one object, keys in schema order.
nlohmann::ordered_json point_json(const ResultSchema& schema, const PointView& v);
// `roa`'s text: a header line, then one "label  value" line per text column.
void print_point_text(const ResultSchema& schema, const PointView& v, std::ostream& os);

}  // namespace roasweep
