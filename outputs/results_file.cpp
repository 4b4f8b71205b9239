#include "outputs/results_file.h"
#include "engine/text.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <ostream>
#include <set>
#include <stdexcept>

#include "outputs/fault.h"
#include "outputs/file_io.h"

namespace roasweep {

namespace {

void put_attr(hid_t obj, const ResultAttr& a) {
  switch (a.kind) {
    case ResultAttr::Kind::text: h5::write_attr(obj, a.name, a.text); break;
    case ResultAttr::Kind::integer:
      h5::write_attr(obj, a.name, static_cast<std::int64_t>(a.number));
      break;
    case ResultAttr::Kind::real: h5::write_attr(obj, a.name, a.number); break;
  }
}

h5::Handle put_dataset(hid_t loc, const ResultDataset& d, const std::vector<hsize_t>& dims) {
  h5::Handle ds = d.type == h5::DType::str ? h5::write_dataset(loc, d.name, dims, d.texts)
                                            : h5::write_dataset(loc, d.name, dims, d.values, d.type);
  h5::write_attr(ds, "units", d.units);
  h5::write_attr(ds, "description", d.description);
  const bool named = std::any_of(d.attrs.begin(), d.attrs.end(),
                                 [](const ResultAttr& a) { return a.name == "long_name"; });
  if (!named && !d.description.empty()) h5::write_attr(ds, "long_name", d.description);
  for (const ResultAttr& a : d.attrs)
    if (!is_structural_attr(a.name)) put_attr(ds, a);
  return ds;
}

std::size_t length(const ResultDataset& d) {
  return d.type == h5::DType::str ? d.texts.size() : d.values.size();
}

const ResultAttr* root_attr(const ResultsFile& f, const std::string& name) {
  for (const ResultAttr& a : f.root)
    if (a.name == name) return &a;
  return nullptr;
}

// The per-point datasets of one group with the layout's scales attached, and the scales and
// auxiliary coordinates they use linked into the group (results_file.h).
void put_per_point_group(hid_t file, const char* name, const std::vector<ResultDataset>& data,
                         const ResultsFile& f, const DimensionLayout& layout,
                         const std::map<std::string, std::pair<hid_t, std::string>>& scales) {
  h5::Handle g = h5::create_group(file, name);
  std::set<std::string> taken;
  for (const ResultDataset& d : data) taken.insert(d.name);
  std::vector<std::string> linked;  // the auxiliary coordinates linked into this group
  for (const std::string& a : layout.auxiliary)
    if (!taken.count(a)) linked.push_back(a);
  std::string coordinates;
  for (const std::string& a : linked) coordinates += (coordinates.empty() ? "" : " ") + a;
  for (const ResultDataset& d : data) {
    h5::Handle ds = put_dataset(g, d, f.shape);
    for (unsigned k = 0; k < layout.dims.size(); ++k) {
      const auto& [loc, path] = scales.at(layout.dims[k]);
      h5::Handle scale = h5::open_dataset(loc, path);
      h5::attach_scale(ds, scale, k, layout.dims[k]);
    }
    if (!coordinates.empty()) h5::write_attr(ds, "coordinates", coordinates);
  }
  if (data.empty()) return;
  for (const std::string& s : layout.dims)
    if (!taken.count(s)) h5::hard_link(scales.at(s).first, scales.at(s).second, g, s);
  for (const std::string& a : linked) h5::hard_link(scales.at(a).first, scales.at(a).second, g, a);
}

// The complete file, built in memory (bytes of an HDF5 file).
std::string build_image(const std::string& name, const ResultsFile& f) {
  // The memory grows in steps of `increment`: about a quarter of the data, at least 1 MiB,
  // so that even a sweep of millions of points needs only a few reallocations.
  std::size_t bytes = 0;
  for (const auto* group : {&f.axes, &f.results, &f.derived})
    for (const ResultDataset& d : *group) {
      bytes += 8 * d.values.size();
      for (const std::string& t : d.texts) bytes += t.size() + 16;
    }
  h5::Handle file = h5::create_memory_file(name, std::max<std::size_t>(std::size_t{1} << 20, bytes / 4));
  const DimensionLayout layout = dimension_layout(f);
  for (const ResultAttr& a : f.root)
    // The writer writes the current format, whatever the file it was read from had.
    put_attr(file, a.name == "format_version" ? ResultAttr::integer(a.name, kResultsFormatVersion) : a);
  // name -> (group, member) of every scale and auxiliary coordinate
  std::map<std::string, std::pair<hid_t, std::string>> scales;
  h5::Handle axes = h5::create_group(file, "axes");
  {
    std::vector<h5::Handle> ds;
    for (const ResultDataset& d : f.axes) {
      ds.push_back(put_dataset(axes, d, {static_cast<hsize_t>(length(d))}));
      scales[d.name] = {axes.id(), d.name};
    }
    // grid: every axis is a scale; zip: the first, and the others carry it (results_file.h)
    for (std::size_t k = 0; k < ds.size(); ++k)
      if (!layout.zip || k == 0) h5::make_scale(ds[k], f.axes[k].name);
    if (layout.zip)
      for (std::size_t k = 1; k < ds.size(); ++k) h5::attach_scale(ds[k], ds[0], 0, f.axes[0].name);
  }
  h5::Handle shard;
  if (!f.shard.empty()) {
    shard = h5::create_group(file, "shard");
    for (const ResultDataset& d : f.shard) {
      h5::Handle ds = put_dataset(shard, d, {static_cast<hsize_t>(length(d))});
      if (layout.kind == DimensionLayout::Kind::shard && d.name == layout.dims.front()) {
        h5::make_scale(ds, d.name);
        scales[d.name] = {shard.id(), d.name};
      }
    }
  }
  put_per_point_group(file, "results", f.results, f, layout, scales);
  put_per_point_group(file, "derived", f.derived, f, layout, scales);
  {
    h5::Handle g = h5::create_group(file, "model");
    for (const ResultAttr& a : f.model) put_attr(g, a);
  }
  return h5::file_image(file);
}

}  // namespace

bool is_structural_attr(const std::string& name) {
  static const std::set<std::string> kNames = {
      "CLASS", "NAME", "REFERENCE_LIST", "DIMENSION_LIST", "DIMENSION_LABELS",  // H5DS
      "coordinates",                                                             // zip layout
      "_Netcdf4Dimid", "_Netcdf4Coordinates"};                                   // netCDF-4's
  return kNames.count(name) > 0;
}

DimensionLayout dimension_layout(const ResultsFile& f) {
  DimensionLayout L;
  const ResultAttr* mode = root_attr(f, "mode");
  L.zip = mode && mode->kind == ResultAttr::Kind::text && mode->text == "zip";
  auto misfit = [](const ResultDataset& a, std::size_t dim, hsize_t size) {
    return std::runtime_error("results file layout: axis " + a.name + " has " + std::to_string(length(a)) +
                              " values, dimension " + std::to_string(dim) + " of the per-point datasets " +
                              std::to_string(size));
  };
  if (L.zip)
    for (const ResultDataset& a : f.axes)
      if (length(a) != length(f.axes.front()))
        throw std::runtime_error("results file layout: zip axes " + f.axes.front().name + " and " + a.name +
                                 " differ in length");
  for (const ResultDataset& d : f.shard)
    if (d.name == "point_index") {
      L.kind = DimensionLayout::Kind::shard;
      if (f.shape != std::vector<hsize_t>{static_cast<hsize_t>(length(d))})
        throw std::runtime_error("results file layout: /shard/point_index has " + std::to_string(length(d)) +
                                 " values, the per-point datasets another shape");
      L.dims = {d.name};
      return L;
    }
  if (f.axes.empty()) throw std::runtime_error("results file layout: no axes");
  if (L.zip) {
    L.kind = DimensionLayout::Kind::zip;
    if (f.shape.size() != 1 || f.shape[0] != length(f.axes.front()))
      throw misfit(f.axes.front(), 0, f.shape.empty() ? 0 : f.shape[0]);
    L.dims = {f.axes.front().name};
    for (std::size_t k = 1; k < f.axes.size(); ++k) L.auxiliary.push_back(f.axes[k].name);
    return L;
  }
  if (f.shape.size() != f.axes.size())
    throw std::runtime_error("results file layout: " + std::to_string(f.axes.size()) + " axes for " +
                             std::to_string(f.shape.size()) + "-dimensional per-point datasets");
  for (std::size_t k = 0; k < f.axes.size(); ++k) {
    if (f.shape[k] != length(f.axes[k])) throw misfit(f.axes[k], k, f.shape[k]);
    L.dims.push_back(f.axes[k].name);
  }
  return L;
}

void write_results_atomically(const std::string& path, const ResultsFile& f) {
  // Built in memory first (an HDF5 error there touches no file), then written atomically.
  write_image_atomically(path, build_image(path, f));
}

void write_image_atomically(const std::string& path, const std::string& image) {
  // One atomic write for every output (outputs/file_io.h); the injected fault of
  // outputs/fault.h takes the same path as a real write error.
  write_file_atomically(path, image, fault::results_write_errno());
}

}  // namespace roasweep
