#pragma once
// A small RAII wrapper over the HDF5 C API (Debian's libhdf5 1.10): handles that close
// themselves, one checked call per HDF5 function, and errors thrown as IoError in one line
// naming the file, the object and the reason (the system's, such as "No space left on
// device", where the failure came from it; else HDF5's own message). HDF5 prints nothing. Only what OrthoPD writes and its tests read:
// datasets of doubles and integers (fixed, or 1-D and growing), scalar and string
// attributes. Paths are absolute inside the file ("/snapshots/000001/damage").

#include <cstdint>
#include <string>
#include <vector>

#include <hdf5.h>

namespace orthopd {

// An HDF5 identifier and the function that closes it; move-only.
class H5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Handle() = default;
  H5Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  H5Handle(H5Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  H5Handle& operator=(H5Handle&& o) noexcept;
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  ~H5Handle() { reset(); }

  hid_t get() const { return id_; }
  void reset() noexcept;  // closes; never throws (destructors must not)

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

class Hdf5File {
 public:
  enum class Mode { create, read };  // create truncates an existing file
  Hdf5File(const std::string& path, Mode mode);

  const std::string& path() const { return path_; }

  void create_group(const std::string& group);
  bool exists(const std::string& object) const;

  // Fixed-size datasets, row-major; dims {n} or {n, k}. With compress, the data is stored
  // in chunks with shuffle + deflate (when the library has zlib).
  void write(const std::string& dataset, const std::vector<double>& data, const std::vector<hsize_t>& dims,
             bool compress = false);
  void write(const std::string& dataset, const std::vector<std::int32_t>& data, const std::vector<hsize_t>& dims,
             bool compress = false);
  void write(const std::string& dataset, const std::vector<std::uint32_t>& data, const std::vector<hsize_t>& dims,
             bool compress = false);

  // 1-D datasets that grow: created empty, appended to.
  void create_growing(const std::string& dataset, bool integer);
  void append(const std::string& dataset, const std::vector<double>& values);
  void append(const std::string& dataset, const std::vector<std::int64_t>& values);

  // Attributes on a group or dataset ("/" is the file), created or overwritten.
  void set_attribute(const std::string& object, const std::string& name, double value);
  void set_attribute(const std::string& object, const std::string& name, std::int64_t value);
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);
  void set_attribute(const std::string& object, const std::string& name, const char* value) {
    set_attribute(object, name, std::string(value));
  }
  void set_attribute(const std::string& object, const std::string& name, const std::vector<double>& value);

  // Writes everything buffered to the disk, so a process that dies later leaves the file
  // readable as it is now.
  void flush();

  // Reading (tests, tools).
  std::vector<hsize_t> dims(const std::string& dataset) const;
  std::vector<double> read_doubles(const std::string& dataset) const;
  std::vector<std::int64_t> read_integers(const std::string& dataset) const;
  bool has_attribute(const std::string& object, const std::string& name) const;
  double attribute_double(const std::string& object, const std::string& name) const;
  std::int64_t attribute_integer(const std::string& object, const std::string& name) const;
  std::string attribute_string(const std::string& object, const std::string& name) const;
  std::vector<std::string> children(const std::string& group) const;  // names, in name order

 private:
  // Throw IoError "cannot <what> in '<file>': <reason>" (fail: an operation on an object
  // in the file) or "cannot <what> '<file>': <reason>" (fail_file: on the file itself); the
  // reason is the system's where the failure came from it ("No space left on device").
  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail_file(const std::string& what) const;
  hid_t check(hid_t id, const std::string& what) const;
  void check(herr_t status, const std::string& what) const;
  H5Handle open_object(const std::string& object) const;
  H5Handle open_dataset(const std::string& dataset) const;
  H5Handle open_attribute_for_write(const std::string& object, const std::string& name, hid_t type, hid_t space);
  H5Handle open_attribute(const std::string& object, const std::string& name) const;
  void write_data(const std::string& dataset, hid_t mem_type, hid_t file_type, const void* data, std::size_t count,
                  const std::vector<hsize_t>& dims, bool compress);
  void append_data(const std::string& dataset, hid_t mem_type, const void* data, std::size_t count);
  void read_data(const std::string& dataset, hid_t mem_type, void* out, std::size_t count) const;
  std::size_t element_count(const std::string& dataset) const;

  std::string path_;
  H5Handle file_;
};

}  // namespace orthopd
