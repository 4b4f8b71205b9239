// The text reports of `roasweep info` (outputs/results_report.h): read back from a file's
// own attributes (units, legends, status bits), never from the program's tables.
#include "outputs/results_report.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <stdexcept>

#include "engine/text.h"
#include "outputs/h5.h"
#include "outputs/results_file.h"
#include "outputs/slice_file.h"

namespace roasweep {

namespace {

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

// Provenance: every root attribute but the format (the config by its size only).
void print_provenance(hid_t file, std::ostream& os) {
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
}

// The sweep axes with their values or range.
void print_axes(hid_t file, std::ostream& os) {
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
}

// Format version 2: the dimension scales attached to the per-point datasets (results_file.h).
void print_dimensions(hid_t file, std::ostream& os) {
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

// The per-point datasets of /results and /derived: type, shape, range, NaNs and units.
void print_groups(hid_t file, std::ostream& os) {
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
}

// The status: points ok, and the failures spelled out, with the first messages.
void print_status(hid_t file, std::ostream& os) {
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

// The parameter cells of a sweep with certify_cells (columns cell_status, cell_reason): the
// first cells without an interval and why, by the file's own legend.
void print_cell_refusals(hid_t file, std::ostream& os) {
  h5::Handle results = h5::open_group(file, "results");
  if (!h5::exists(results, "cell_status") || !h5::exists(results, "cell_reason")) return;
  h5::Handle ds = h5::open_dataset(results, "cell_status");
  if (!h5::has_attr(ds, "legend")) return;
  long refused = -1;
  for (const auto& [k, label] : parse_legend(h5::read_attr_string(ds, "legend")))
    if (label == "refused") refused = k;
  const auto st = h5::read_numbers(results, "cell_status");
  const auto why = h5::read_strings(results, "cell_reason");
  std::size_t n = 0, shown = 0;
  for (double s : st) n += std::isfinite(s) && static_cast<long>(s) == refused;
  if (!n) return;
  os << "cells refused: " << n << " (cell_reason):\n";
  for (std::size_t i = 0; i < st.size() && i < why.size(); ++i) {
    if (!(std::isfinite(st[i]) && static_cast<long>(st[i]) == refused)) continue;
    if (shown++ == 5) {
      os << "  ... (all reasons: /results/cell_reason)\n";
      break;
    }
    os << "  point " << i << ": " << why[i] << "\n";
  }
}

}  // namespace

void print_results_summary(const std::string& path, std::ostream& os) {
  h5::Handle file = h5::open_file_read(path);
  if (!h5::has_attr(file, "format") || h5::read_attr_string(file, "format") != kResultsFormat)
    throw std::runtime_error(path + ": not a roasweep results file (no format = '" +
                             std::string(kResultsFormat) + "' root attribute)");
  os << path << ": " << kResultsFormat << " version " << attr_text(file, "format_version") << "\n";
  print_provenance(file, os);
  print_axes(file, os);
  print_dimensions(file, os);
  print_groups(file, os);
  print_legend_counts(file, os);
  print_status(file, os);
  print_cell_refusals(file, os);
}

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
