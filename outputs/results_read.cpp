// read_results (outputs/results_file.h): a results file back into a ResultsFile, keeping
// every attribute's stored kind and every dataset's type, so that `roasweep merge` and
// `roasweep regress` work on the same structure the runner writes. Version-1 files (no
// dimension scales) and version-2 files read alike; the scale attributes and the links of
// axes into /results and /derived are layout, rebuilt by the writer, not data.
#include <algorithm>
#include <set>
#include <stdexcept>

#include "outputs/results_file.h"

namespace roasweep {

namespace {

ResultAttr read_attr(hid_t obj, const std::string& name) {
  switch (h5::attr_kind(obj, name)) {
    case h5::AttrKind::text: return ResultAttr::txt(name, h5::read_attr_string(obj, name));
    case h5::AttrKind::integer:
      return ResultAttr::integer(name, static_cast<long>(h5::read_attr_number(obj, name)));
    case h5::AttrKind::real: break;
  }
  return ResultAttr::real(name, h5::read_attr_number(obj, name));
}

std::vector<ResultAttr> read_attrs(hid_t obj, bool skip_structural) {
  std::vector<ResultAttr> v;
  for (const std::string& n : h5::attr_names(obj))
    if (!skip_structural || !is_structural_attr(n)) v.push_back(read_attr(obj, n));
  return v;
}

// The identities of the objects in /axes and /shard.
std::set<std::string> layout_objects(hid_t file) {
  std::set<std::string> ids;
  for (const char* g : {"axes", "shard"}) {
    if (!h5::exists(file, g)) continue;
    h5::Handle group = h5::open_group(file, g);
    for (const std::string& m : h5::members(group)) ids.insert(h5::object_id(group, m));
  }
  return ids;
}

h5::DType dtype_of(const h5::DatasetInfo& info, const std::string& what) {
  if (info.is_string) return h5::DType::str;
  if (info.type_name == "float64") return h5::DType::f64;
  if (info.type_name == "int64") return h5::DType::i64;
  if (info.type_name == "int32") return h5::DType::i32;
  if (info.type_name == "int8") return h5::DType::i8;
  throw std::runtime_error(what + ": unsupported dataset type " + info.type_name);
}

ResultDataset read_dataset(hid_t group, const std::string& name, const std::string& where,
                           std::vector<hsize_t>* dims) {
  const h5::DatasetInfo info = h5::dataset_info(group, name);
  ResultDataset d;
  d.name = name;
  d.type = dtype_of(info, where + "/" + name);
  if (d.type == h5::DType::str)
    d.texts = h5::read_strings(group, name);
  else
    d.values = h5::read_numbers(group, name);
  h5::Handle ds = h5::open_dataset(group, name);
  for (ResultAttr& a : read_attrs(ds, true)) {
    if (a.name == "units" && a.kind == ResultAttr::Kind::text)
      d.units = a.text;
    else if (a.name == "description" && a.kind == ResultAttr::Kind::text)
      d.description = a.text;
    else
      d.attrs.push_back(std::move(a));
  }
  if (dims) *dims = info.dims;
  return d;
}

std::vector<ResultDataset> read_group(hid_t file, const std::string& group, const std::string& path,
                                      std::vector<hsize_t>* shape) {
  std::vector<ResultDataset> v;
  if (!h5::exists(file, group)) return v;
  h5::Handle g = h5::open_group(file, group);
  const std::vector<std::string> names = shape ? per_point_members(file, group) : h5::members(g);
  for (const std::string& m : names) {
    std::vector<hsize_t> dims;
    v.push_back(read_dataset(g, m, path + ": /" + group, &dims));
    if (shape) {
      if (v.size() == 1)
        *shape = dims;
      else if (dims != *shape)
        throw std::runtime_error(path + ": /" + group + "/" + m +
                                 " is not shaped like the other per-point datasets");
    }
  }
  return v;
}

}  // namespace

std::vector<std::string> per_point_members(hid_t file, const std::string& group) {
  const std::set<std::string> layout = layout_objects(file);
  h5::Handle g = h5::open_group(file, group);
  std::vector<std::string> v;
  for (const std::string& m : h5::members(g))
    if (!layout.count(h5::object_id(g, m))) v.push_back(m);
  return v;
}

ResultsFile read_results(const std::string& path) {
  h5::Handle file = h5::open_file_read(path);
  if (!h5::has_attr(file, "format") || h5::attr_kind(file, "format") != h5::AttrKind::text ||
      h5::read_attr_string(file, "format") != kResultsFormat)
    throw std::runtime_error(path + ": not a roasweep results file (no format = '" +
                             std::string(kResultsFormat) + "' root attribute)");
  for (const char* g : {"axes", "results"})
    if (!h5::exists(file, g)) throw std::runtime_error(path + ": no /" + std::string(g) + " group");
  if (h5::has_attr(file, "format_version")) {
    const double v = h5::read_attr_number(file, "format_version");
    if (!(v >= kResultsFormatOldestReadable && v <= kResultsFormatVersion))
      throw std::runtime_error(path + ": results format version " + std::to_string(static_cast<long>(v)) +
                               "; this roasweep reads versions " + std::to_string(kResultsFormatOldestReadable) +
                               " to " + std::to_string(kResultsFormatVersion));
  }
  ResultsFile f;
  f.root = read_attrs(file, false);
  f.axes = read_group(file, "axes", path, nullptr);
  // HDF5 lists members by name; the sweep's order (that of the per-point dimensions, and of
  // the first axis of a zip) is the root attribute `axes`.
  if (h5::has_attr(file, "axes") && h5::attr_kind(file, "axes") == h5::AttrKind::text) {
    const std::string order = h5::read_attr_string(file, "axes");
    auto rank = [&](const ResultDataset& d) {
      std::size_t pos = 0, k = 0;
      while (pos <= order.size()) {
        const std::size_t comma = std::min(order.find(',', pos), order.size());
        if (order.compare(pos, comma - pos, d.name) == 0 && comma - pos == d.name.size()) return k;
        pos = comma + 1;
        ++k;
      }
      return k + 1;  // not listed: after the listed ones, in name order
    };
    std::stable_sort(f.axes.begin(), f.axes.end(),
                     [&](const ResultDataset& a, const ResultDataset& b) { return rank(a) < rank(b); });
  }
  f.results = read_group(file, "results", path, &f.shape);
  std::vector<hsize_t> dshape;
  f.derived = read_group(file, "derived", path, &dshape);
  if (!f.derived.empty() && dshape != f.shape)
    throw std::runtime_error(path + ": /derived is not shaped like /results");
  if (h5::exists(file, "model")) f.model = read_attrs(h5::open_group(file, "model"), false);
  f.shard = read_group(file, "shard", path, nullptr);
  if (!f.results.empty()) {
    h5::Handle g = h5::open_group(file, "results");
    h5::Handle ds = h5::open_dataset(g, f.results.front().name);
    for (const std::vector<std::string>& names : h5::attached_scales(ds)) {
      if (names.empty()) {
        f.dims.clear();  // a dimension without a scale: the file has no (complete) scales
        break;
      }
      f.dims.push_back(names.back());
    }
  }
  return f;
}

}  // namespace roasweep
