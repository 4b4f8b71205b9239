// Differences between two results files outside the provenance of the run itself
// (kVolatileRootAttrs, kVolatileDatasets of sweeps/run/runner.h): every other attribute and
// dataset must be equal bit for bit (doubles compared with memcmp, so NaN equals NaN).
// Shared by the shard/merge and MPI tests.
#pragma once
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "outputs/regress.h"
#include "outputs/results_file.h"
#include "sweeps/run/runner.h"

namespace roasweep {

inline bool is_volatile_attr(const std::string& n) {
  return std::find(kVolatileRootAttrs.begin(), kVolatileRootAttrs.end(), n) != kVolatileRootAttrs.end();
}

inline std::vector<std::string> differences(const std::string& a, const std::string& b) {
  std::vector<std::string> d;
  const ResultsFile fa = read_results(a), fb = read_results(b);
  auto attrs_differ = [&](const std::vector<ResultAttr>& x, const std::vector<ResultAttr>& y,
                          const std::string& where, bool skip_volatile) {
    std::vector<std::string> nx, ny;
    for (const ResultAttr& e : x) if (!skip_volatile || !is_volatile_attr(e.name)) nx.push_back(e.name);
    for (const ResultAttr& e : y) if (!skip_volatile || !is_volatile_attr(e.name)) ny.push_back(e.name);
    if (nx != ny) d.push_back(where + ": attribute names differ");
    for (const ResultAttr& e : x) {
      if (skip_volatile && is_volatile_attr(e.name)) continue;
      const ResultAttr* o = find_attr(y, e.name);
      if (!o || o->kind != e.kind || o->text != e.text ||
          std::memcmp(&o->number, &e.number, sizeof e.number) != 0)
        d.push_back(where + " attribute " + e.name);
    }
  };
  attrs_differ(fa.root, fb.root, "/", true);
  attrs_differ(fa.model, fb.model, "/model", false);
  if (fa.shape != fb.shape) d.push_back("shape");
  auto sets_differ = [&](const std::vector<ResultDataset>& x, const std::vector<ResultDataset>& y,
                         const std::string& group) {
    if (x.size() != y.size()) d.push_back(group + ": different members");
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
      const std::string full = group + "/" + x[i].name;
      if (std::find(kVolatileDatasets.begin(), kVolatileDatasets.end(), full) != kVolatileDatasets.end()) continue;
      const bool same = x[i].name == y[i].name && x[i].type == y[i].type && x[i].units == y[i].units &&
                        x[i].description == y[i].description && x[i].texts == y[i].texts &&
                        x[i].values.size() == y[i].values.size() &&
                        (x[i].values.empty() ||
                         std::memcmp(x[i].values.data(), y[i].values.data(), x[i].values.size() * sizeof(double)) == 0);
      if (!same) d.push_back(full);
      attrs_differ(x[i].attrs, y[i].attrs, full, false);
    }
  };
  sets_differ(fa.axes, fb.axes, "axes");
  sets_differ(fa.results, fb.results, "results");
  sets_differ(fa.derived, fb.derived, "derived");
  if (!fb.shard.empty() || !fa.shard.empty()) d.push_back("/shard present");
  return d;
}


}  // namespace roasweep
