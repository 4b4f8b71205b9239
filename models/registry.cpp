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

const ModelSpec& default_model() { return *models().front(); }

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
  for (const Setting& p : spec.params) {
    if (!p.default_value) continue;
    if (p.kind == SettingKind::text) v.set_text(p.name, p.default_value->text, false);
    else v.set_number(p.name, p.default_value->si, false);
  }
  return v;
}

}  // namespace roasweep
