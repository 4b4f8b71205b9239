#include "outputs/results_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <stdexcept>

#include "outputs/fault.h"
#include "outputs/journal.h"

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

void put_dataset(hid_t loc, const ResultDataset& d, const std::vector<hsize_t>& dims) {
  h5::Handle ds = d.type == h5::DType::str ? h5::write_dataset(loc, d.name, dims, d.texts)
                                            : h5::write_dataset(loc, d.name, dims, d.values, d.type);
  h5::write_attr(ds, "units", d.units);
  h5::write_attr(ds, "description", d.description);
  for (const ResultAttr& a : d.attrs) put_attr(ds, a);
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
  for (const ResultAttr& a : f.root) put_attr(file, a);
  {
    h5::Handle g = h5::create_group(file, "axes");
    for (const ResultDataset& d : f.axes)
      put_dataset(g, d, {static_cast<hsize_t>(d.type == h5::DType::str ? d.texts.size() : d.values.size())});
  }
  {
    h5::Handle g = h5::create_group(file, "results");
    for (const ResultDataset& d : f.results) put_dataset(g, d, f.shape);
  }
  {
    h5::Handle g = h5::create_group(file, "derived");
    for (const ResultDataset& d : f.derived) put_dataset(g, d, f.shape);
  }
  {
    h5::Handle g = h5::create_group(file, "model");
    for (const ResultAttr& a : f.model) put_attr(g, a);
  }
  if (!f.shard.empty()) {
    h5::Handle g = h5::create_group(file, "shard");
    for (const ResultDataset& d : f.shard)
      put_dataset(g, d, {static_cast<hsize_t>(d.type == h5::DType::str ? d.texts.size() : d.values.size())});
  }
  return h5::file_image(file);
}

void write_all_or_throw(int fd, const std::string& data, const std::string& path) {
  std::size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::write(fd, data.data() + off, data.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
    }
    off += static_cast<std::size_t>(n);
  }
}

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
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
      return fmt(h5::read_attr_number(obj, name));
    } catch (const std::exception&) {
      return "?";
    }
  }
}

}  // namespace

void write_results_atomically(const std::string& path, const ResultsFile& f) {
  // Built in memory first (an HDF5 error there touches no file), then written atomically.
  write_image_atomically(path, build_image(path, f));
}

void write_image_atomically(const std::string& path, const std::string& image) {
  // Plain write(2) + fsync to "<path>.tmp-<pid>", renamed over `path`: every disk error
  // (ENOSPC, EACCES, EROFS, EIO) is a checked system call with its errno, the temporary file
  // is removed, and `path` is either the complete new file or untouched.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  ::unlink(tmp.c_str());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(tmp + ": cannot create: " + std::strerror(errno));
  try {
    if (const int err = fault::results_write_errno()) {  // injected (outputs/fault.h)
      write_all_or_throw(fd, image.substr(0, image.size() / 2), tmp);
      throw std::runtime_error(tmp + ": write failed: " + std::strerror(err) + " (injected)");
    }
    write_all_or_throw(fd, image, tmp);
    while (::fsync(fd) != 0)
      if (errno != EINTR) throw std::runtime_error(tmp + ": fsync failed: " + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(tmp + ": close failed: " + err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename " + tmp + " to it: " + err);
  }
  sync_parent_dir(path);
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
      if (!v.empty()) os << " from " << fmt(v.front()) << " to " << fmt(v.back());
      os << " " << units << "\n";
    }
  }
  for (const char* group : {"results", "derived"}) {
    h5::Handle g = h5::open_group(file, group);
    os << group << ":\n";
    for (const std::string& name : h5::members(g)) {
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
        if (lo <= hi) os << "  [" << fmt(lo) << ", " << fmt(hi) << "]";
        if (nan) os << "  " << nan << " NaN";
        const std::string u = attr_text(ds, "units");
        if (!u.empty() && u != "1") os << " " << u;
      }
      os << "\n";
    }
  }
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
    // Bits 8 (solver failure) and 16 (error) as written by sweeps/runner.cpp.
    std::size_t solver = 0, errors = 0;
    for (double s : st) {
      const long b = std::isfinite(s) ? static_cast<long>(s) : 0;
      solver += (b & 8) != 0;
      errors += (b & 16) != 0;
    }
    if (solver || errors) {
      os << "FAILURES: " << solver << " point" << (solver == 1 ? "" : "s") << " with solver failures, "
         << errors << " point" << (errors == 1 ? "" : "s") << " not evaluated (errors)\n";
      if (h5::exists(results, "message")) {
        const auto msg = h5::read_strings(results, "message");
        std::size_t shown = 0;
        for (std::size_t i = 0; i < st.size() && i < msg.size(); ++i) {
          const long b = std::isfinite(st[i]) ? static_cast<long>(st[i]) : 0;
          if (!(b & (8 | 16))) continue;
          if (shown == 5) {
            os << "  ... (all messages: /results/message)\n";
            break;
          }
          os << "  point " << i << ((b & 16) ? " error: " : " solver failure: ") << msg[i] << "\n";
          ++shown;
        }
      }
    }
  }
}

}  // namespace roasweep
