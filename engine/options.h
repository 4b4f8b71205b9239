// How an options struct states its constraints (docs/architecture.md, "One schema, many
// views"; as Ceres' Solver::Options::IsValid). Each options struct of the engine
// (IntegratorOptions, RoaOptions, SettlingOptions, TuningOptions) lists its numeric members
// once, as a table of OptionField rows: the member, its name and its valid range in SI
// units. The struct's in-class initialisers are the project's defaults; its IsValid()
// checks the table and the constraints between members and returns the first violated one
// (nothing when the options are valid) without throwing, so a caller may check options
// anywhere. The engine's entry points (find_roa, optimize_tuning, ...) call
// require_valid(), which throws InputError with the violation's text. The settings schema
// (sweeps/schema/settings.cpp) builds its rows from the same tables: a default or a range is
// written once, here and in the struct.
#pragma once
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "engine/error.h"
#include "engine/text.h"

namespace roasweep {

// An interval of allowed values, in the units of whoever holds it (SI in the engine).
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  bool contains(double v) const {
    if (!std::isfinite(v)) return false;
    if (min_open ? !(v > min) : !(v >= min)) return false;
    return max_open ? v < max : v <= max;
  }
  // The same interval in a unit `per` times larger (a range in SI -> in mm: per = 1e-3).
  Range in_units_of(double per) const { return {min / per, max / per, min_open, max_open}; }
  std::string text(const std::string& unit) const {  // "(0, 1000] mm/s"
    const std::string lo = std::isinf(min) ? "(-inf" : (min_open ? "(" : "[") + fmt_num(min, "%g");
    const std::string hi = std::isinf(max) ? "inf)" : fmt_num(max, "%g") + (max_open ? ")" : "]");
    return lo + ", " + hi + (unit.empty() ? "" : " " + unit);
  }
};

// One numeric member of an options struct S: its name, the member, its range (SI).
template <class S>
struct OptionField {
  const char* name;
  std::variant<double S::*, long S::*, int S::*> member;
  Range range;
  const char* unit = "";  // SI unit for messages ("" dimensionless or the line's unit)

  // GCC 12 cannot tell which alternative a visit of a member pointer reads and warns, for a
  // default-constructed S whose members are all initialised, that the others may be
  // uninitialised (-Wmaybe-uninitialized): a false positive, silenced here only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  double get(const S& s) const {
    return std::visit([&](auto m) { return static_cast<double>(s.*m); }, member);
  }
#pragma GCC diagnostic pop
  void set(S& s, double v) const {
    std::visit([&](auto m) { s.*m = static_cast<std::remove_reference_t<decltype(s.*m)>>(v); }, member);
  }
  bool whole() const { return member.index() != 0; }  // an integer member (a setting of whole numbers)
};

// The first constraint a set of options violates, with what a message needs: the field
// (and for a constraint between two members, the other one), the values, the rule.
struct OptionViolation {
  enum class Rule {
    range,      // field's value outside `range`
    at_most,    // field must not exceed other
    below,      // field must be below other
    ratio,      // value = field / other must be at most `limit`; `what` says per what
  };
  std::string owner;  // "RoaOptions"
  Rule rule = Rule::range;
  std::string field;  // member name, e.g. "scan_step"
  double value = 0;   // SI (ratio: the ratio)
  Range range;        // Rule::range (SI)
  std::string unit;   // Rule::range: the field's SI unit
  std::string other;  // at_most, below, ratio
  double other_value = 0;
  double limit = 0;   // ratio
  std::string what;   // ratio: "scan points per side"

  // Names and values as the reader of the message knows them: `name` maps a member name to
  // how it is called (default "Owner::field"), `value_text` an SI value of a member to text
  // in the reader's unit (default fmt_num).
  using Namer = std::function<std::string(const std::string& field)>;
  using Shower = std::function<std::string(const std::string& field, double si)>;
  std::string text(const Namer& name = {}, const Shower& show = {}, const std::string& range_text = "") const {
    const auto n = [&](const std::string& f) { return name ? name(f) : owner + "::" + f; };
    const auto v = [&](const std::string& f, double x) { return show ? show(f, x) : fmt_num(x); };
    switch (rule) {
      case Rule::range:
        return n(field) + " = " + v(field, value) + " is out of range; allowed " +
               (range_text.empty() ? range.text(unit) : range_text);
      case Rule::at_most:
        return n(field) + " = " + v(field, value) + " must not exceed " + n(other) + " = " + v(other, other_value);
      case Rule::below:
        return n(field) + " = " + v(field, value) + " must be below " + n(other) + " = " + v(other, other_value);
      case Rule::ratio:
        return n(field) + " / " + n(other) + " = " + fmt_num(value) + " " + what + "; allowed at most " +
               fmt_num(limit, "%.0f") + " (raise " + n(other) + ")";
    }
    return n(field);
  }
  // Names the members of a nested struct as members of the enclosing one: within
  // ("TuningOptions", "settling") makes SettlingOptions::x0 TuningOptions::settling.x0.
  OptionViolation& within(const std::string& outer, const std::string& member) {
    owner = outer;
    field = member + "." + field;
    if (!other.empty()) other = member + "." + other;
    return *this;
  }
};

// The first member of `s` outside its row's range.
template <class S>
std::optional<OptionViolation> check_fields(const S& s, const std::vector<OptionField<S>>& fields,
                                            const char* owner) {
  for (const OptionField<S>& f : fields) {
    const double v = f.get(s);
    if (!f.range.contains(v))
      return OptionViolation{.owner = owner, .rule = OptionViolation::Rule::range, .field = f.name, .value = v,
                             .range = f.range, .unit = f.unit};
  }
  return std::nullopt;
}

// The row of `fields` called `name` (a logic_error if none: a table and its user disagree).
template <class S>
const OptionField<S>& option_field(const std::vector<OptionField<S>>& fields, const std::string& name) {
  for (const OptionField<S>& f : fields)
    if (name == f.name) return f;
  throw std::logic_error("no option field '" + name + "'");
}

// At an engine entry point: invalid options are the caller's error, named, before any run.
template <class Options>
void require_valid(const Options& o) {
  if (const auto v = o.IsValid()) throw InputError(v->text());
}

}  // namespace roasweep
