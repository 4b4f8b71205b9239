// The JSON views of the region file's groups (sweeps/schema/region_schema.h): each key read
// from its group's attributes and columns in the form it states.
#include <cstdint>
#include <stdexcept>

#include "engine/outcome.h"
#include "engine/region.h"
#include "engine/text.h"
#include "sweeps/run/analysis.h"
#include "sweeps/schema/region_schema.h"

namespace roasweep {

namespace {

using h5::DType;

bool is_integer(DType t) { return t == DType::i64 || t == DType::i32 || t == DType::i8; }

nlohmann::ordered_json number_json(double v, bool integer) {
  if (integer) return static_cast<long>(v);
  return v;
}

// One source (an attribute, else a column) of `g` in the form `form`.
nlohmann::ordered_json source_json(const RegionGroup& g, const RegionFile& f, const std::string& name,
                                   JsonForm form) {
  const double scale = form == JsonForm::milli ? 1e3 : form == JsonForm::milli_squared ? 1e6 : 1.0;
  for (const ResultAttr& a : g.attrs) {
    if (a.name != name) continue;
    if (a.kind == ResultAttr::Kind::text) return form == JsonForm::milli_units ? milli_unit(a.text) : a.text;
    if (a.kind == ResultAttr::Kind::integer) return static_cast<long>(a.number);
    return scale == 1.0 ? a.number : a.number * scale;
  }
  for (const RegionColumn& c : g.columns) {
    if (c.name != name) continue;
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    switch (form) {
      case JsonForm::outcome_names:
        for (double v : c.values)
          out.push_back(v < 0 ? std::string("mixed") : std::string(outcome_name(static_cast<Outcome>(static_cast<int>(v)))));
        return out;
      case JsonForm::ray_flag_texts:
        for (double v : c.values) out.push_back(ray_flags_text(static_cast<std::uint8_t>(v)));
        return out;
      case JsonForm::outcome_counts:
        out = nlohmann::ordered_json::object();
        for (std::size_t i = 0; i < c.values.size(); ++i)
          out[std::string(outcome_name(static_cast<Outcome>(static_cast<int>(i))))] = static_cast<long>(c.values[i]);
        return out;
      case JsonForm::per_state_milli:
        out = nlohmann::ordered_json::object();
        for (std::size_t i = 0; i < c.values.size(); ++i)
          out[qualified_key(f.state_names.at(i), milli_unit(f.state_units.at(i)))] = c.values[i] * 1e3;
        return out;
      default:
        if (c.dims.empty()) return number_json(c.values.at(0) * scale, is_integer(c.type));
        for (double v : c.values) out.push_back(scale == 1.0 ? number_json(v, is_integer(c.type)) : number_json(v * scale, false));
        return out;
    }
  }
  throw std::logic_error("region schema: group " + g.name + " has no attribute or column '" + name + "'");
}

}  // namespace

nlohmann::ordered_json region_json(const RegionView& v, const RegionFile& f,
                                   const std::map<std::string, nlohmann::ordered_json>& given) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const RegionJsonKey& k : v.json) {
    if (k.form == JsonForm::fixed) {
      j[k.key] = k.fixed;
    } else if (k.form == JsonForm::given) {
      const auto it = given.find(k.key);
      if (it != given.end()) j[k.key] = it->second;
    } else if (k.sources.size() == 1) {
      j[k.key] = source_json(v.group, f, k.sources[0], k.form);
    } else {
      nlohmann::ordered_json a = nlohmann::ordered_json::array();
      for (const std::string& s : k.sources) a.push_back(source_json(v.group, f, s, k.form));
      j[k.key] = a;
    }
  }
  return j;
}

}  // namespace roasweep
