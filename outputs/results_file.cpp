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
#include "outputs/slice_file.h"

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

std::string shape_text(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (std::size_t i = 0; i < dims.size(); ++i)
    s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

std::string attr_text(hid_t obj, const std::string& name) {
  try {
    return h5::read_attr_string(obj, name);
  } catch (const std::exception&) {
    try {
      return fmt_num(h5::read_attr_number(obj, name), "%g");
    } catch (const std::exception&) {
      return "?";
    }
  }
}

// "0 converged, 1 captured" -> {(0, converged), (1, captured)}
std::vector<std::pair<long, std::string>> parse_legend(const std::string& legend) {
  std::vector<std::pair<long, std::string>> out;
  std::size_t i = 0;
  while (i < legend.size()) {
    const std::size_t comma = legend.find(", ", i);
    const std::string item = legend.substr(i, comma == std::string::npos ? std::string::npos : comma - i);
    const std::size_t sp = item.find(' ');
    if (sp != std::string::npos && sp > 0 && item.find_first_not_of("0123456789") == sp)
      out.emplace_back(std::stol(item.substr(0, sp)), item.substr(sp + 1));
    if (comma == std::string::npos) break;
    i = comma + 2;
  }
  return out;
}

// The status bit called `name` in the legend of the status dataset `ds` (attribute
// `legend`, or `bits` in format 1, whose labels carry a parenthesised note: "16 error (point
// not evaluated; see message)"); 0 when the legend does not name it.
long status_bit(hid_t ds, const std::string& name) {
  for (const char* attr : {"legend", "bits"}) {
    if (!h5::has_attr(ds, attr)) continue;
    for (const auto& [bit, label] : parse_legend(h5::read_attr_string(ds, attr)))
      if (label.substr(0, label.find(' ')) == name) return bit;
  }
  return 0;
}

// For every dataset with a legend (enumerations: how many points have each value; status
// bits: how many points have each bit), one line: what decided the results.
void print_legend_counts(hid_t file, std::ostream& os) {
  bool header = false;
  for (const char* group : {"results", "derived"}) {
    if (!h5::exists(file, group)) continue;
    h5::Handle g = h5::open_group(file, group);
    for (const std::string& name : h5::members(g)) {
      h5::Handle ds = h5::open_dataset(g, name);
      if (!h5::has_attr(ds, "legend")) continue;
      const auto legend = parse_legend(h5::read_attr_string(ds, "legend"));
      const h5::DatasetInfo info = h5::dataset_info(g, name);
      const bool bits = info.type_name == "int32";
      const auto v = h5::read_numbers(g, name);
      std::string line;
      for (const auto& [k, label] : legend) {
        std::size_t n = 0;
        for (double x : v) {
          const long b = std::isfinite(x) ? static_cast<long>(x) : -1;
          n += bits ? (b >= 0 && (b & k) != 0) : b == k;
        }
        if (n) line += (line.empty() ? "" : ", ") + label + " " + std::to_string(n);
      }
      if (!header) os << "counts (points per value; status: per bit):\n";
      header = true;
      os << "  " << name << std::string(name.size() < 22 ? 22 - name.size() : 1, ' ')
         << (line.empty() ? "none" : line) << "\n";
    }
  }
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

void print_results_summary(const std::string& path, std::ostream& os) {
  h5::Handle file = h5::open_file_read(path);
  if (!h5::has_attr(file, "format") || h5::read_attr_string(file, "format") != kResultsFormat)
    throw std::runtime_error(path + ": not a roasweep results file (no format = '" +
                             std::string(kResultsFormat) + "' root attribute)");
  os << path << ": " << kResultsFormat << " version " << attr_text(file, "format_version") << "\n";
  os << "provenance:\n";
  for (const std::string& a : h5::attr_names(file)) {
    if (a == "format" || a == "format_version") continue;
    std::string v = attr_text(file, a);
    if (a == "config") {
      std::size_t lines = 0;
      for (char c : v) lines += c == '\n';
      v = "(" + std::to_string(v.size()) + " bytes, " + std::to_string(lines) +
          " lines; h5dump -a /config to see it)";
    }
    os << "  " << a << std::string(a.size() < 16 ? 16 - a.size() : 1, ' ') << v << "\n";
  }
  h5::Handle axes = h5::open_group(file, "axes");
  os << "axes:\n";
  for (const std::string& name : h5::members(axes)) {
    const h5::DatasetInfo info = h5::dataset_info(axes, name);
    h5::Handle ds = h5::open_dataset(axes, name);
    const std::string units = attr_text(ds, "units");
    os << "  " << name << ": " << (info.dims.empty() ? 0 : info.dims[0]) << " values";
    if (info.is_string) {
      const auto v = h5::read_strings(axes, name);
      os << " {";
      for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
      os << "}\n";
    } else {
      const auto v = h5::read_numbers(axes, name);
      if (!v.empty()) os << " from " << fmt_num(v.front(), "%g") << " to " << fmt_num(v.back(), "%g");
      os << " " << units << "\n";
    }
  }
  {
    // Format version 2: the scales attached to the per-point datasets (results_file.h).
    const std::vector<std::string> results = per_point_members(file, "results");
    std::string dims;
    if (!results.empty()) {
      h5::Handle g = h5::open_group(file, "results");
      h5::Handle ds = h5::open_dataset(g, results.front());
      for (const auto& names : h5::attached_scales(ds)) {
        if (names.empty()) {  // a dimension without a scale: none (complete) in this file
          dims.clear();
          break;
        }
        dims += (dims.empty() ? "" : " x ") + names.back();
      }
      if (!dims.empty() && h5::has_attr(ds, "coordinates"))
        dims += " (auxiliary coordinates: " + attr_text(ds, "coordinates") + ")";
    }
    os << "dimensions: " << (dims.empty() ? "no dimension scales (format version 1)" : dims) << "\n";
  }
  for (const char* group : {"results", "derived"}) {
    h5::Handle g = h5::open_group(file, group);
    os << group << ":\n";
    for (const std::string& name : per_point_members(file, group)) {
      const h5::DatasetInfo info = h5::dataset_info(g, name);
      h5::Handle ds = h5::open_dataset(g, name);
      os << "  " << name << std::string(name.size() < 22 ? 22 - name.size() : 1, ' ')
         << info.type_name << " " << shape_text(info.dims);
      if (!info.is_string) {
        const auto v = h5::read_numbers(g, name);
        double lo = INFINITY, hi = -INFINITY;
        std::size_t nan = 0;
        for (double x : v) {
          if (std::isnan(x)) { ++nan; continue; }
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        if (lo <= hi) os << "  [" << fmt_num(lo, "%g") << ", " << fmt_num(hi, "%g") << "]";
        if (nan) os << "  " << nan << " NaN";
        const std::string u = attr_text(ds, "units");
        if (!u.empty() && u != "1") os << " " << u;
      }
      os << "\n";
    }
  }
  print_legend_counts(file, os);
  h5::Handle results = h5::open_group(file, "results");
  if (h5::exists(results, "status")) {
    const auto st = h5::read_numbers(results, "status");
    std::size_t ok = 0;
    for (double s : st) ok += s == 0;
    h5::Handle ds = h5::open_dataset(results, "status");
    os << "status: " << ok << " of " << st.size() << " points ok";
    if (ok != st.size() && h5::has_attr(ds, "bits")) os << " (bits: " << attr_text(ds, "bits") << ")";
    os << "\n";
    // Failures are spelled out: how many points, and the first messages with their index.
    // The bits of a solver failure and of an error (a point not evaluated) are read from the
    // file's own legend (attribute `legend`; `bits` in format 1).
    const long solver_bit = status_bit(ds, "solver_failure"), error_bit = status_bit(ds, "error");
    std::size_t solver = 0, errors = 0;
    for (double s : st) {
      const long b = std::isfinite(s) ? static_cast<long>(s) : 0;
      solver += (b & solver_bit) != 0;
      errors += (b & error_bit) != 0;
    }
    if (solver || errors) {
      os << "FAILURES: " << solver << " point" << (solver == 1 ? "" : "s") << " with solver failures, "
         << errors << " point" << (errors == 1 ? "" : "s") << " not evaluated (errors)\n";
      if (h5::exists(results, "message")) {
        const auto msg = h5::read_strings(results, "message");
        std::size_t shown = 0;
        for (std::size_t i = 0; i < st.size() && i < msg.size(); ++i) {
          const long b = std::isfinite(st[i]) ? static_cast<long>(st[i]) : 0;
          if (!(b & (solver_bit | error_bit))) continue;
          if (shown == 5) {
            os << "  ... (all messages: /results/message)\n";
            break;
          }
          os << "  point " << i << ((b & error_bit) ? " error: " : " solver failure: ") << msg[i] << "\n";
          ++shown;
        }
      }
    }
  }
}

}  // namespace roasweep

namespace roasweep {

// `roasweep info` of a region file (outputs/slice_file.h): provenance, then each group's
// datasets with shape, range and units, and the counts of every enumeration (legend).
void print_region_summary(const std::string& path, std::ostream& os) {
  h5::Handle file = h5::open_file_read(path);
  os << path << ": " << kRegionFormat << " version " << attr_text(file, "format_version") << "\n";
  os << "provenance:\n";
  for (const std::string& a : h5::attr_names(file)) {
    if (a == "format" || a == "format_version") continue;
    os << "  " << a << std::string(a.size() < 16 ? 16 - a.size() : 1, ' ') << attr_text(file, a) << "\n";
  }
  for (const std::string& g : h5::members(file)) {
    if (!h5::is_group(file, g)) continue;
    h5::Handle grp = h5::open_group(file, g);
    os << "/" << g << ":\n";
    for (const std::string& a : h5::attr_names(grp))
      os << "  @" << a << std::string(a.size() < 21 ? 21 - a.size() : 1, ' ') << attr_text(grp, a) << "\n";
    for (const std::string& name : h5::members(grp)) {
      if (h5::is_group(grp, name)) continue;
      const h5::DatasetInfo info = h5::dataset_info(grp, name);
      h5::Handle ds = h5::open_dataset(grp, name);
      os << "  " << name << std::string(name.size() < 22 ? 22 - name.size() : 1, ' ') << info.type_name << " "
         << shape_text(info.dims);
      if (!info.is_string) {
        const std::vector<double> v = h5::read_numbers(grp, name);
        double lo = INFINITY, hi = -INFINITY;
        for (double x : v)
          if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
        if (lo <= hi) os << "  [" << fmt_num(lo, "%g") << ", " << fmt_num(hi, "%g") << "]";
        if (h5::has_attr(ds, "units")) os << " " << attr_text(ds, "units");
        const bool per_outcome = name.size() > 7 && name.compare(name.size() - 7, 7, "_counts") == 0;
        if (per_outcome && h5::has_attr(ds, "legend")) {  // one count per legend entry
          std::string c;
          for (const auto& [code, label] : parse_legend(attr_text(ds, "legend")))
            if (code >= 0 && static_cast<std::size_t>(code) < v.size() && v[static_cast<std::size_t>(code)] != 0)
              c += (c.empty() ? "" : ", ") + label + " " + fmt_num(v[static_cast<std::size_t>(code)], "%g");
          if (!c.empty()) os << "  {" << c << "}";
        } else if (h5::has_attr(ds, "legend")) {  // an enumeration per element: how many of each
          std::map<long, long> counts;
          for (double x : v) ++counts[std::isfinite(x) ? static_cast<long>(x) : -1];
          std::string c;
          for (const auto& [code, label] : parse_legend(attr_text(ds, "legend")))
            if (counts.count(code)) c += (c.empty() ? "" : ", ") + label + " " + std::to_string(counts[code]);
          if (!c.empty()) os << "  {" << c << "}";
        }
      }
      os << "\n";
    }
  }
}

}  // namespace roasweep
