// A thin RAII layer over the HDF5 C API (after OpenMC hdf5_interface.cpp): owned
// handles that close themselves, and free functions that write or read one dataset or
// attribute and throw std::runtime_error naming the object on any HDF5 failure. HDF5's own
// error stack printing is switched off; its messages are not needed to say what failed.
//
// Only what roasweep's results files use: scalar attributes (string, integer, double),
// N-dimensional datasets of double / int64 / int32 / int8 and 1-D or N-D datasets of
// variable-length UTF-8 strings, hard links, and dimension scales (HDF5's high-level H5DS
// API, library hdf5_hl).
#pragma once
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace roasweep::h5 {

// An owned hid_t with its close function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close, const std::string& what);  // throws if id < 0
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t id() const { return id_; }
  operator hid_t() const { return id_; }
  void reset();

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

enum class DType { f64, i64, i32, i8, str };

// Files.
// A file that lives in memory only (HDF5 core driver, no backing store); file_image() then
// gives its bytes, which the caller writes with ordinary, fully checked system calls. A
// failed write to disk then never leaves the HDF5 library holding a half-closed file.
Handle create_memory_file(const std::string& name, std::size_t increment_bytes = 1 << 20);
std::string file_image(hid_t file);  // flushes, then the complete file as bytes
Handle open_file_read(const std::string& path);
void flush(hid_t file);

// Groups.
Handle create_group(hid_t loc, const std::string& name);
Handle open_group(hid_t loc, const std::string& name);
bool exists(hid_t loc, const std::string& path);
std::vector<std::string> members(hid_t group);  // in name order
bool is_group(hid_t loc, const std::string& name);  // a group (else a dataset or other object)

// Attributes (scalar) on any object.
void write_attr(hid_t obj, const std::string& name, const std::string& value);
void write_attr(hid_t obj, const std::string& name, std::int64_t value);
void write_attr(hid_t obj, const std::string& name, double value);
bool has_attr(hid_t obj, const std::string& name);
std::string read_attr_string(hid_t obj, const std::string& name);
double read_attr_number(hid_t obj, const std::string& name);
std::vector<std::string> attr_names(hid_t obj);
// The stored type of an attribute: string, integer or floating point (anything else throws).
enum class AttrKind { text, integer, real };
AttrKind attr_kind(hid_t obj, const std::string& name);

// Datasets. `dims` is the shape (row-major, the last index fastest); data.size() must be
// the product of dims. Numeric data is given as double and converted exactly to the file
// type (integer types only hold integral values).
Handle write_dataset(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                     const std::vector<double>& data, DType type);
Handle write_dataset(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                     const std::vector<std::string>& data);

struct DatasetInfo {
  std::vector<hsize_t> dims;
  bool is_string = false;
  std::string type_name;  // "float64", "int64", "int32", "int8", "string"
};
DatasetInfo dataset_info(hid_t loc, const std::string& name);
std::vector<double> read_numbers(hid_t loc, const std::string& name);
std::vector<std::string> read_strings(hid_t loc, const std::string& name);
Handle open_dataset(hid_t loc, const std::string& name);

// Links and object identity. hard_link: `dst_name` in `dst_loc` becomes another name of the
// object `src_name` in `src_loc` (no copy). object_id: a key equal for two names exactly
// when they name the same object of the same file.
void hard_link(hid_t src_loc, const std::string& src_name, hid_t dst_loc, const std::string& dst_name);
std::string object_id(hid_t loc, const std::string& name);

// Dimension scales (H5DS). make_scale turns a 1-D dataset into a scale whose NAME is
// `name`; attach_scale attaches it to dimension `dim` of `ds` and labels that dimension
// `name` (DIMENSION_LABELS, h5py's dims[dim].label). The scale's length must equal the
// dimension's size (checked).
void make_scale(hid_t scale, const std::string& name);
void attach_scale(hid_t ds, hid_t scale, unsigned dim, const std::string& name);
// The NAME of every scale attached to each dimension of `ds` (empty lists when none).
std::vector<std::vector<std::string>> attached_scales(hid_t ds);

}  // namespace roasweep::h5
