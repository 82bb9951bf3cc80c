#include "orthopd/output/hdf5_file.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "orthopd/support/errors.hpp"

namespace orthopd {

namespace {

// HDF5 prints its error stack to stderr by default; the wrapper reports it in the
// exception instead, so the automatic printing is switched off once.
void silence_hdf5() {
  static const bool done = [] {
    // No HDF5 clean-up at exit: every file is closed by its Hdf5File, and after a write
    // failed (a full disk) libhdf5 1.10's exit handler crashes on the file whose close
    // failed, turning exit code 4 into a segmentation fault. Must come before any other call.
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

// Why the last HDF5 call failed, in one line; clears HDF5's error stack. Where the
// failure came from the system, its reason ("No space left on device"): strerror of the
// errno that HDF5's file driver recorded right after the failing open, read, write or
// truncate ("errno = 28, error message = ..." in its message). errno itself is no longer
// that value when the HDF5 call returns: the driver formats a time and seeks after the
// failed write. Otherwise HDF5's innermost message, up to its first line break.
std::string failure_reason() {
  struct Found {
    int os_errno = 0;
    std::string innermost;
  } found;
  auto walk = [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
    auto* f = static_cast<Found*>(data);
    const std::string desc = e->desc ? e->desc : "";
    if (f->innermost.empty()) f->innermost = desc.substr(0, desc.find('\n'));
    const std::string tag = "errno = ";
    if (const std::size_t at = desc.find(tag); f->os_errno == 0 && at != std::string::npos)
      f->os_errno = std::atoi(desc.c_str() + at + tag.size());
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &found);  // upward: the innermost error first
  H5Eclear2(H5E_DEFAULT);
  return found.os_errno > 0 ? std::strerror(found.os_errno) : found.innermost;
}

H5Handle string_type() {
  H5Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

// Chunk of a growing series: a few kB per append at the sampling rate of a run.
constexpr hsize_t growing_chunk = 512;

}  // namespace

H5Handle& H5Handle::operator=(H5Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void H5Handle::reset() noexcept {
  if (id_ >= 0 && close_) close_(id_);
  id_ = H5I_INVALID_HID;
}

Hdf5File::Hdf5File(const std::string& path, Mode mode) : path_(path) {
  silence_hdf5();
  const hid_t id = mode == Mode::create ? H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)
                                        : H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) fail_file(mode == Mode::create ? "create" : "open");
  file_ = H5Handle(id, H5Fclose);
}

void Hdf5File::fail(const std::string& what) const { fail_file(what + " in"); }

void Hdf5File::fail_file(const std::string& what) const {
  const std::string reason = failure_reason();
  throw IoError("cannot " + what + " '" + path_ + "'" + (reason.empty() ? "" : ": " + reason));
}

hid_t Hdf5File::check(hid_t id, const std::string& what) const {
  if (id < 0) fail(what);
  return id;
}

void Hdf5File::check(herr_t status, const std::string& what) const {
  if (status < 0) fail(what);
}

void Hdf5File::create_group(const std::string& group) {
  H5Handle g(
      check(H5Gcreate2(file_.get(), group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create group " + group),
      H5Gclose);
}

bool Hdf5File::exists(const std::string& object) const {
  if (object == "/") return true;
  // Every parent must exist before H5Lexists may be asked about the child.
  for (std::size_t pos = object.find('/', 1);; pos = object.find('/', pos + 1)) {
    const std::string prefix = object.substr(0, pos);
    const htri_t e = H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT);
    if (e < 0) fail("look up " + prefix);
    if (e == 0) return false;
    if (pos == std::string::npos) return true;
  }
}

H5Handle Hdf5File::open_object(const std::string& object) const {
  return H5Handle(check(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT), "open " + object), H5Oclose);
}

H5Handle Hdf5File::open_dataset(const std::string& dataset) const {
  return H5Handle(check(H5Dopen2(file_.get(), dataset.c_str(), H5P_DEFAULT), "open dataset " + dataset), H5Dclose);
}

void Hdf5File::write_data(const std::string& dataset, hid_t mem_type, hid_t file_type, const void* data,
                          std::size_t count, const std::vector<hsize_t>& dims, bool compress) {
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total != count) throw IoError("internal: dataset " + dataset + " dims do not match its data");
  H5Handle space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "make a dataspace"),
                 H5Sclose);
  H5Handle plist(check(H5Pcreate(H5P_DATASET_CREATE), "make a property list"), H5Pclose);
  if (compress && total > 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    // Whole rows per chunk, about 64k elements: one snapshot of a paper plate is one chunk.
    std::vector<hsize_t> chunk = dims;
    const hsize_t row = dims.size() > 1 ? total / dims[0] : 1;
    chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 65536 / std::max<hsize_t>(row, 1)));
    check(H5Pset_chunk(plist.get(), static_cast<int>(chunk.size()), chunk.data()), "set the chunks of " + dataset);
    check(H5Pset_shuffle(plist.get()), "set the shuffle filter of " + dataset);
    check(H5Pset_deflate(plist.get(), 1), "set the deflate filter of " + dataset);
  }
  H5Handle d(
      check(H5Dcreate2(file_.get(), dataset.c_str(), file_type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
            "create dataset " + dataset),
      H5Dclose);
  if (total > 0) check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + dataset);
}

void Hdf5File::write(const std::string& dataset, const std::vector<double>& data, const std::vector<hsize_t>& dims,
                     bool compress) {
  write_data(dataset, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, data.data(), data.size(), dims, compress);
}

void Hdf5File::write(const std::string& dataset, const std::vector<std::int32_t>& data,
                     const std::vector<hsize_t>& dims, bool compress) {
  write_data(dataset, H5T_NATIVE_INT32, H5T_STD_I32LE, data.data(), data.size(), dims, compress);
}

void Hdf5File::write(const std::string& dataset, const std::vector<std::uint32_t>& data,
                     const std::vector<hsize_t>& dims, bool compress) {
  write_data(dataset, H5T_NATIVE_UINT32, H5T_STD_U32LE, data.data(), data.size(), dims, compress);
}

void Hdf5File::create_growing(const std::string& dataset, bool integer) {
  const hsize_t zero = 0, unlimited = H5S_UNLIMITED;
  H5Handle space(check(H5Screate_simple(1, &zero, &unlimited), "make a dataspace"), H5Sclose);
  H5Handle plist(check(H5Pcreate(H5P_DATASET_CREATE), "make a property list"), H5Pclose);
  check(H5Pset_chunk(plist.get(), 1, &growing_chunk), "set the chunks of " + dataset);
  H5Handle d(check(H5Dcreate2(file_.get(), dataset.c_str(), integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, space.get(),
                              H5P_DEFAULT, plist.get(), H5P_DEFAULT),
                   "create dataset " + dataset),
             H5Dclose);
}

void Hdf5File::append_data(const std::string& dataset, hid_t mem_type, const void* data, std::size_t count) {
  if (count == 0) return;
  H5Handle d = open_dataset(dataset);
  H5Handle old_space(check(H5Dget_space(d.get()), "get the size of " + dataset), H5Sclose);
  hsize_t old_size = 0;
  check(H5Sget_simple_extent_dims(old_space.get(), &old_size, nullptr), "get the size of " + dataset);
  const hsize_t new_size = old_size + count, n = count;
  check(H5Dset_extent(d.get(), &new_size), "extend " + dataset);
  H5Handle space(check(H5Dget_space(d.get()), "get the size of " + dataset), H5Sclose);
  check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, &old_size, nullptr, &n, nullptr), "select in " + dataset);
  H5Handle mem(check(H5Screate_simple(1, &n, nullptr), "make a dataspace"), H5Sclose);
  check(H5Dwrite(d.get(), mem_type, mem.get(), space.get(), H5P_DEFAULT, data), "append to " + dataset);
}

void Hdf5File::append(const std::string& dataset, const std::vector<double>& values) {
  append_data(dataset, H5T_NATIVE_DOUBLE, values.data(), values.size());
}

void Hdf5File::append(const std::string& dataset, const std::vector<std::int64_t>& values) {
  append_data(dataset, H5T_NATIVE_INT64, values.data(), values.size());
}

H5Handle Hdf5File::open_attribute_for_write(const std::string& object, const std::string& name, hid_t type,
                                            hid_t space) {
  H5Handle obj = open_object(object);
  // An attribute cannot change its type or shape in place: replace it.
  const htri_t e = H5Aexists(obj.get(), name.c_str());
  if (e < 0) fail("look up attribute " + name + " of " + object);
  if (e > 0) check(H5Adelete(obj.get(), name.c_str()), "replace attribute " + name + " of " + object);
  return H5Handle(check(H5Acreate2(obj.get(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                        "create attribute " + name + " of " + object),
                  H5Aclose);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name, double value) {
  H5Handle space(check(H5Screate(H5S_SCALAR), "make a dataspace"), H5Sclose);
  H5Handle a = open_attribute_for_write(object, name, H5T_IEEE_F64LE, space.get());
  check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value), "write attribute " + name + " of " + object);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name, std::int64_t value) {
  H5Handle space(check(H5Screate(H5S_SCALAR), "make a dataspace"), H5Sclose);
  H5Handle a = open_attribute_for_write(object, name, H5T_STD_I64LE, space.get());
  check(H5Awrite(a.get(), H5T_NATIVE_INT64, &value), "write attribute " + name + " of " + object);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name, const std::string& value) {
  H5Handle space(check(H5Screate(H5S_SCALAR), "make a dataspace"), H5Sclose);
  H5Handle type = string_type();
  H5Handle a = open_attribute_for_write(object, name, type.get(), space.get());
  const char* text = value.c_str();
  check(H5Awrite(a.get(), type.get(), &text), "write attribute " + name + " of " + object);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name, const std::vector<double>& value) {
  const hsize_t n = value.size();
  H5Handle space(check(n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL), "make a dataspace"), H5Sclose);
  H5Handle a = open_attribute_for_write(object, name, H5T_IEEE_F64LE, space.get());
  if (n) check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, value.data()), "write attribute " + name + " of " + object);
}

void Hdf5File::flush() {
  if (H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) < 0) fail_file("write the buffered data to");
}

std::vector<hsize_t> Hdf5File::dims(const std::string& dataset) const {
  H5Handle d = open_dataset(dataset);
  H5Handle space(check(H5Dget_space(d.get()), "get the size of " + dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("get the rank of " + dataset);
  std::vector<hsize_t> out(static_cast<std::size_t>(rank));
  if (rank > 0) check(H5Sget_simple_extent_dims(space.get(), out.data(), nullptr), "get the size of " + dataset);
  return out;
}

std::size_t Hdf5File::element_count(const std::string& dataset) const {
  std::size_t n = 1;
  for (hsize_t d : dims(dataset)) n *= static_cast<std::size_t>(d);
  return n;
}

void Hdf5File::read_data(const std::string& dataset, hid_t mem_type, void* out, std::size_t count) const {
  if (count == 0) return;
  H5Handle d = open_dataset(dataset);
  check(H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), "read dataset " + dataset);
}

std::vector<double> Hdf5File::read_doubles(const std::string& dataset) const {
  std::vector<double> out(element_count(dataset));
  read_data(dataset, H5T_NATIVE_DOUBLE, out.data(), out.size());
  return out;
}

std::vector<std::int64_t> Hdf5File::read_integers(const std::string& dataset) const {
  std::vector<std::int64_t> out(element_count(dataset));
  read_data(dataset, H5T_NATIVE_INT64, out.data(), out.size());
  return out;
}

bool Hdf5File::has_attribute(const std::string& object, const std::string& name) const {
  H5Handle obj = open_object(object);
  const htri_t e = H5Aexists(obj.get(), name.c_str());
  if (e < 0) fail("look up attribute " + name + " of " + object);
  return e > 0;
}

H5Handle Hdf5File::open_attribute(const std::string& object, const std::string& name) const {
  H5Handle obj = open_object(object);
  return H5Handle(check(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), "open attribute " + name + " of " + object),
                  H5Aclose);
}

double Hdf5File::attribute_double(const std::string& object, const std::string& name) const {
  H5Handle a = open_attribute(object, name);
  double v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v), "read attribute " + name + " of " + object);
  return v;
}

std::int64_t Hdf5File::attribute_integer(const std::string& object, const std::string& name) const {
  H5Handle a = open_attribute(object, name);
  std::int64_t v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_INT64, &v), "read attribute " + name + " of " + object);
  return v;
}

std::string Hdf5File::attribute_string(const std::string& object, const std::string& name) const {
  H5Handle a = open_attribute(object, name);
  H5Handle type = string_type();
  char* text = nullptr;
  check(H5Aread(a.get(), type.get(), &text), "read attribute " + name + " of " + object);
  std::string out = text ? text : "";
  if (text) H5free_memory(text);
  return out;
}

std::vector<std::string> Hdf5File::children(const std::string& group) const {
  std::vector<std::string> names;
  auto visit = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  H5Handle g(check(H5Gopen2(file_.get(), group.c_str(), H5P_DEFAULT), "open group " + group), H5Gclose);
  check(H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, visit, &names), "list group " + group);
  return names;
}

}  // namespace orthopd
