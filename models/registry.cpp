#include "models/registry.h"

#include "engine/error.h"
#include "engine/text.h"
#include "models/ce152.h"
#include "models/em1d.h"
#include "models/em2d.h"
#include "models/pm_levitation.h"

namespace roasweep {

const std::vector<const ModelSpec*>& models() {
  static const std::vector<const ModelSpec*> all = {
      &pm::spec(),
      &em1d::spec(),
      &em2d::vertical_spec(),
      &em2d::horizontal_spec(),
      &ce152::spec(),
  };
  return all;
}

const ModelSpec& find_model(const std::string& name) {
  std::vector<std::string> names;
  for (const ModelSpec* m : models()) {
    if (m->name == name) return *m;
    names.push_back(m->name);
  }
  throw InputError("unknown model '" + name + "'" + did_you_mean(name, names) + " (known: " + join(names) + ")");
}

ParamValues default_params(const ModelSpec& spec) {
  ParamValues v;
  for (const ParamSpec& p : spec.params) {
    if (p.kind == ParamSpec::Kind::text)
      v.set_text(p.name, p.default_text, false);
    else if (!std::isnan(p.default_value))
      v.set_number(p.name, p.default_value * p.si_per_unit, false);
  }
  return v;
}

}  // namespace roasweep
