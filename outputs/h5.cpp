#include "outputs/h5.h"

#include <hdf5_hl.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include <cstdlib>
#include <stdexcept>

namespace roasweep::h5 {

namespace {

// Switches off HDF5's automatic error-stack printing once per process.
void quiet() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error("HDF5: " + what); }

void check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

hid_t file_type(DType t) {
  switch (t) {
    case DType::f64: return H5T_IEEE_F64LE;
    case DType::i64: return H5T_STD_I64LE;
    case DType::i32: return H5T_STD_I32LE;
    case DType::i8: return H5T_STD_I8LE;
    case DType::str: break;
  }
  fail("no file type for strings");
}

Handle vlen_string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type");
  check(H5Tset_size(t, H5T_VARIABLE), "set variable string size");
  check(H5Tset_cset(t, H5T_CSET_UTF8), "set string character set");
  return t;
}

Handle scalar_space() { return Handle(H5Screate(H5S_SCALAR), H5Sclose, "create scalar dataspace"); }

Handle simple_space(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return scalar_space();
  return Handle(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
                "create dataspace");
}

std::size_t product(const std::vector<hsize_t>& dims) {
  std::size_t n = 1;
  for (hsize_t d : dims) n *= static_cast<std::size_t>(d);
  return n;
}

Handle open_attr(hid_t obj, const std::string& name) {
  return Handle(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute '" + name + "'");
}

// The names of the `count` links or attributes of `obj` in name order, read by
// H5Lget_name_by_idx or H5Aget_name_by_idx (same signature): size first, then the name.
using NameByIndex = ssize_t (*)(hid_t, const char*, H5_index_t, H5_iter_order_t, hsize_t, char*,
                                size_t, hid_t);
std::vector<std::string> names_by_index(hid_t obj, hsize_t count, NameByIndex get, const char* what) {
  std::vector<std::string> names;
  for (hsize_t i = 0; i < count; ++i) {
    const ssize_t n = get(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n < 0) fail(what);
    std::string s(static_cast<std::size_t>(n) + 1, '\0');
    get(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(), H5P_DEFAULT);
    s.resize(static_cast<std::size_t>(n));
    names.push_back(s);
  }
  return names;
}

}  // namespace

Handle::Handle(hid_t id, Closer close, const std::string& what) : id_(id), close_(close) {
  quiet();
  if (id < 0) fail(what);
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && close_) close_(id_);
  id_ = -1;
}

Handle create_memory_file(const std::string& name, std::size_t increment_bytes) {
  quiet();
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access property list");
  check(H5Pset_fapl_core(fapl, increment_bytes, 0), "core driver for '" + name + "'");
  return Handle(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose,
                "cannot create in-memory file '" + name + "'");
}

std::string file_image(hid_t file) {
  flush(file);
  const ssize_t n = H5Fget_file_image(file, nullptr, 0);
  if (n < 0) fail("size of the file image");
  std::string bytes(static_cast<std::size_t>(n), '\0');
  if (H5Fget_file_image(file, bytes.data(), bytes.size()) != n) fail("file image");
  return bytes;
}

Handle open_file_read(const std::string& path) {
  quiet();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw std::runtime_error(path + ": " + std::strerror(errno) + " (no results file there)");
  // A FIFO, device or directory is refused before HDF5 opens it (a FIFO would block).
  if (!S_ISREG(st.st_mode)) throw std::runtime_error(path + ": not a regular file (not an HDF5 file)");
  return Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                "cannot open '" + path + "' as an HDF5 file");
}

void flush(hid_t file) { check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush file"); }

Handle create_group(hid_t loc, const std::string& name) {
  return Handle(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                "create group '" + name + "'");
}

Handle open_group(hid_t loc, const std::string& name) {
  return Handle(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), H5Gclose,
                "open group '" + name + "'");
}

bool exists(hid_t loc, const std::string& path) {
  quiet();
  // Check each component: H5Lexists on "a/b" fails if "a" is missing.
  std::string prefix;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = path.find('/', start);
    prefix = path.substr(0, slash);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return true;
}

std::vector<std::string> members(hid_t group) {
  H5G_info_t info;
  check(H5Gget_info(group, &info), "group info");
  return names_by_index(group, info.nlinks, &H5Lget_name_by_idx, "group member name");
}

void write_attr(hid_t obj, const std::string& name, const std::string& value) {
  Handle type = vlen_string_type();
  Handle space = scalar_space();
  Handle a(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
           "create attribute '" + name + "'");
  const char* p = value.c_str();
  check(H5Awrite(a, type, &p), "write attribute '" + name + "'");
}

void write_attr(hid_t obj, const std::string& name, std::int64_t value) {
  Handle space = scalar_space();
  Handle a(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose, "create attribute '" + name + "'");
  check(H5Awrite(a, H5T_NATIVE_INT64, &value), "write attribute '" + name + "'");
}

void write_attr(hid_t obj, const std::string& name, double value) {
  Handle space = scalar_space();
  Handle a(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose, "create attribute '" + name + "'");
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "write attribute '" + name + "'");
}

bool has_attr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

std::string read_attr_string(hid_t obj, const std::string& name) {
  Handle a = open_attr(obj, name);
  Handle ftype(H5Aget_type(a), H5Tclose, "attribute type");
  if (H5Tget_class(ftype) != H5T_STRING) fail("attribute '" + name + "' is not a string");
  if (H5Tis_variable_str(ftype) > 0) {
    Handle type = vlen_string_type();
    char* p = nullptr;
    check(H5Aread(a, type, &p), "read attribute '" + name + "'");
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t n = H5Tget_size(ftype);
  std::string s(n, '\0');
  check(H5Aread(a, ftype, s.data()), "read attribute '" + name + "'");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

double read_attr_number(hid_t obj, const std::string& name) {
  Handle a = open_attr(obj, name);
  double v = 0;
  check(H5Aread(a, H5T_NATIVE_DOUBLE, &v), "read attribute '" + name + "' as a number");
  return v;
}

AttrKind attr_kind(hid_t obj, const std::string& name) {
  Handle a = open_attr(obj, name);
  Handle t(H5Aget_type(a), H5Tclose, "type of attribute '" + name + "'");
  switch (H5Tget_class(t)) {
    case H5T_STRING: return AttrKind::text;
    case H5T_INTEGER: return AttrKind::integer;
    case H5T_FLOAT: return AttrKind::real;
    default: fail("attribute '" + name + "' is neither a string nor a number");
  }
}

std::vector<std::string> attr_names(hid_t obj) {
  H5O_info_t info;
  check(H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS), "object info");
  return names_by_index(obj, info.num_attrs, &H5Aget_name_by_idx, "attribute name");
}

Handle write_dataset(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                     const std::vector<double>& data, DType type) {
  if (data.size() != product(dims)) fail("dataset '" + name + "': data size does not match shape");
  Handle space = simple_space(dims);
  Handle d(H5Dcreate2(loc, name.c_str(), file_type(type), space, H5P_DEFAULT, H5P_DEFAULT,
                      H5P_DEFAULT),
           H5Dclose, "create dataset '" + name + "'");
  if (type == DType::f64) {
    check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
          "write dataset '" + name + "'");
  } else {
    std::vector<std::int64_t> ints(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) ints[i] = static_cast<std::int64_t>(data[i]);
    check(H5Dwrite(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, ints.data()),
          "write dataset '" + name + "'");
  }
  return d;
}

Handle write_dataset(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                     const std::vector<std::string>& data) {
  if (data.size() != product(dims)) fail("dataset '" + name + "': data size does not match shape");
  Handle type = vlen_string_type();
  Handle space = simple_space(dims);
  Handle d(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Dclose, "create dataset '" + name + "'");
  std::vector<const char*> ptrs(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) ptrs[i] = data[i].c_str();
  check(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()),
        "write dataset '" + name + "'");
  return d;
}

Handle open_dataset(hid_t loc, const std::string& name) {
  return Handle(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose,
                "open dataset '" + name + "'");
}

DatasetInfo dataset_info(hid_t loc, const std::string& name) {
  Handle d = open_dataset(loc, name);
  Handle space(H5Dget_space(d), H5Sclose, "dataspace of '" + name + "'");
  DatasetInfo info;
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) fail("rank of '" + name + "'");
  info.dims.resize(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space, info.dims.data(), nullptr);
  Handle type(H5Dget_type(d), H5Tclose, "type of '" + name + "'");
  const H5T_class_t cls = H5Tget_class(type);
  if (cls == H5T_STRING) {
    info.is_string = true;
    info.type_name = "string";
  } else if (cls == H5T_FLOAT) {
    info.type_name = "float" + std::to_string(8 * H5Tget_size(type));
  } else if (cls == H5T_INTEGER) {
    info.type_name = "int" + std::to_string(8 * H5Tget_size(type));
  } else {
    info.type_name = "other";
  }
  return info;
}

std::vector<double> read_numbers(hid_t loc, const std::string& name) {
  const DatasetInfo info = dataset_info(loc, name);
  if (info.is_string) fail("dataset '" + name + "' holds strings, not numbers");
  Handle d = open_dataset(loc, name);
  std::vector<double> v(product(info.dims));
  check(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
        "read dataset '" + name + "'");
  return v;
}

std::vector<std::string> read_strings(hid_t loc, const std::string& name) {
  const DatasetInfo info = dataset_info(loc, name);
  if (!info.is_string) fail("dataset '" + name + "' does not hold strings");
  Handle d = open_dataset(loc, name);
  Handle type = vlen_string_type();
  std::vector<char*> ptrs(product(info.dims), nullptr);
  check(H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()),
        "read dataset '" + name + "'");
  std::vector<std::string> out;
  out.reserve(ptrs.size());
  for (char* p : ptrs) {
    out.emplace_back(p ? p : "");
    H5free_memory(p);
  }
  return out;
}

void hard_link(hid_t src_loc, const std::string& src_name, hid_t dst_loc, const std::string& dst_name) {
  check(H5Lcreate_hard(src_loc, src_name.c_str(), dst_loc, dst_name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
        "link '" + dst_name + "' to '" + src_name + "'");
}

bool is_group(hid_t loc, const std::string& name) {
#if H5_VERSION_GE(1, 12, 0)
  H5O_info2_t info;
  check(H5Oget_info_by_name3(loc, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT), "object info of '" + name + "'");
#else
  H5O_info_t info;
  check(H5Oget_info_by_name2(loc, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT), "object info of '" + name + "'");
#endif
  return info.type == H5O_TYPE_GROUP;
}

std::string object_id(hid_t loc, const std::string& name) {
#if H5_VERSION_GE(1, 12, 0)
  H5O_info2_t info;
  check(H5Oget_info_by_name3(loc, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT),
        "object info of '" + name + "'");
  std::string id(reinterpret_cast<const char*>(&info.fileno), sizeof info.fileno);
  id.append(reinterpret_cast<const char*>(&info.token), sizeof info.token);
#else
  H5O_info_t info;
  check(H5Oget_info_by_name2(loc, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT),
        "object info of '" + name + "'");
  std::string id(reinterpret_cast<const char*>(&info.fileno), sizeof info.fileno);
  id.append(reinterpret_cast<const char*>(&info.addr), sizeof info.addr);
#endif
  return id;
}

namespace {

std::vector<hsize_t> extent(hid_t ds) {
  Handle space(H5Dget_space(ds), H5Sclose, "dataspace");
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) fail("rank of a dataset");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

}  // namespace

void make_scale(hid_t scale, const std::string& name) {
  if (extent(scale).size() != 1) fail("dimension scale '" + name + "' is not 1-D");
  check(H5DSset_scale(scale, name.c_str()), "make '" + name + "' a dimension scale");
}

void attach_scale(hid_t ds, hid_t scale, unsigned dim, const std::string& name) {
  const std::vector<hsize_t> d = extent(ds), s = extent(scale);
  if (dim >= d.size() || s.size() != 1 || s[0] != d[dim])
    fail("dimension scale '" + name + "' (" + (s.empty() ? std::string("scalar") : std::to_string(s[0]) + " values") +
         ") does not fit dimension " + std::to_string(dim) + " of a dataset of rank " + std::to_string(d.size()));
  check(H5DSattach_scale(ds, scale, dim), "attach dimension scale '" + name + "'");
  check(H5DSset_label(ds, dim, name.c_str()), "label dimension " + std::to_string(dim) + " '" + name + "'");
}

std::vector<std::vector<std::string>> attached_scales(hid_t ds) {
  std::vector<std::vector<std::string>> out(extent(ds).size());
  if (!has_attr(ds, "DIMENSION_LIST")) return out;
  for (unsigned dim = 0; dim < out.size(); ++dim) {
    const int n = H5DSget_num_scales(ds, dim);
    if (n <= 0) continue;
    auto visit = [](hid_t, unsigned, hid_t scale, void* data) -> herr_t {
      const ssize_t len = H5DSget_scale_name(scale, nullptr, 0);
      std::string name;
      if (len > 0) {
        name.assign(static_cast<std::size_t>(len) + 1, '\0');
        H5DSget_scale_name(scale, name.data(), name.size());
        name.resize(static_cast<std::size_t>(len));
      }
      static_cast<std::vector<std::string>*>(data)->push_back(name);
      return 0;
    };
    int idx = 0;
    check(H5DSiterate_scales(ds, dim, &idx, visit, &out[dim]), "dimension scales of a dataset");
  }
  return out;
}

}  // namespace roasweep::h5
