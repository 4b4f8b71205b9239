#include "outputs/slice_file.h"

#include "engine/error.h"
#include "engine/text.h"

namespace roasweep {

namespace {

void put_region_attr(hid_t obj, const ResultAttr& a) {
  switch (a.kind) {
    case ResultAttr::Kind::text: h5::write_attr(obj, a.name, a.text); break;
    case ResultAttr::Kind::integer: h5::write_attr(obj, a.name, static_cast<std::int64_t>(a.number)); break;
    case ResultAttr::Kind::real: h5::write_attr(obj, a.name, a.number); break;
  }
}

void put_column(hid_t g, const RegionColumn& c) {
  h5::Handle d = h5::write_dataset(g, c.name, c.dims, c.values, c.type);
  h5::write_attr(d, "units", c.units);
  h5::write_attr(d, "description", c.description);
  if (!c.legend.empty()) h5::write_attr(d, "legend", c.legend);
}

}  // namespace

void check_state_block(const RegionFile& f) {
  const std::size_t dim = f.state_names.size();
  if (dim == 0 || f.state_units.size() != dim || f.equilibrium.size() != dim)
    throw InputError("region file: the state block (names, units, equilibrium) has sizes " +
                     std::to_string(f.state_names.size()) + ", " + std::to_string(f.state_units.size()) +
                     ", " + std::to_string(f.equilibrium.size()) + "; set_state(file, loop) fills it");
}

std::string region_file_image(const RegionFile& f, const std::string& name) {
  check_state_block(f);
  const std::size_t dim = f.state_names.size();
  std::string analyses;
  for (const RegionGroup& g : f.groups) analyses += (analyses.empty() ? "" : "+") + g.name;

  h5::Handle file = h5::create_memory_file(name);
  h5::write_attr(file, "format", std::string(kRegionFormat));
  h5::write_attr(file, "format_version", static_cast<std::int64_t>(kRegionFormatVersion));
  h5::write_attr(file, "analyses", analyses);
  for (const ResultAttr& a : f.root)
    if (a.name != "format" && a.name != "format_version" && a.name != "analyses")
      put_region_attr(file, a);
  {
    h5::Handle g = h5::create_group(file, "state");
    h5::Handle n = h5::write_dataset(g, "names", {dim}, f.state_names);
    h5::write_attr(n, "units", "");
    h5::write_attr(n, "description", "state component names (ClosedLoop::state_names)");
    h5::Handle u = h5::write_dataset(g, "units", {dim}, f.state_units);
    h5::write_attr(u, "units", "");
    h5::write_attr(u, "description", "SI unit of each state component");
    put_column(g, RegionColumn{"equilibrium", {dim}, f.equilibrium, h5::DType::f64, join(f.state_units, ","),
                               "the equilibrium every offset is measured from, in the model's state coordinates; "
                               "units per component", ""});
  }
  if (!f.model.empty()) {
    h5::Handle g = h5::create_group(file, "model");
    for (const ResultAttr& a : f.model) put_region_attr(g, a);
  }
  for (const RegionGroup& rg : f.groups) {
    h5::Handle g = h5::create_group(file, rg.name);
    for (const ResultAttr& a : rg.attrs) put_region_attr(g, a);
    for (const RegionColumn& c : rg.columns) put_column(g, c);
  }
  return h5::file_image(file);
}

void write_region_file(const std::string& path, const RegionFile& f) {
  write_image_atomically(path, region_file_image(f, path));
}

}  // namespace roasweep
