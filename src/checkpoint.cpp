#include "orthopd/checkpoint.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include <sys/stat.h>

#include <zlib.h>

#include "orthopd/atomic_file.hpp"
#include "orthopd/errors.hpp"
#include "orthopd/scene_loader.hpp"

namespace orthopd {

namespace {

constexpr char magic[] = "ORTHOPD-CHECKPOINT\n";
constexpr std::uint32_t format_version = 1;

// Sections are written and read through buffers of this size: a checkpoint takes no more
// memory than that beyond the run's own state, whatever the plate.
constexpr std::size_t chunk_bytes = std::size_t{1} << 20;

std::uint32_t crc_update(std::uint32_t crc, const void* data, std::size_t size) {
  return static_cast<std::uint32_t>(crc32_z(crc, static_cast<const Bytef*>(data), size));
}

// Writes the checkpoint to <path>.part as it is formed, with the running CRC-32 of every
// byte so far; finish() appends the CRC and renames the file into place (atomic_file.hpp).
class Writer {
 public:
  explicit Writer(const std::string& path) : file_(path) {}

  void bytes(const void* data, std::size_t size) {
    if (size == 0) return;  // crc32_z of a null buffer would restart the CRC
    crc_ = crc_update(crc_, data, size);
    file_.write(static_cast<const char*>(data), size);
  }
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  void put(bool v) { put(std::uint8_t{v}); }
  void put(const std::string& s) {
    put(std::uint64_t{s.size()});
    bytes(s.data(), s.size());
  }
  template <class T>
  void put(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(std::uint64_t{v.size()});
    bytes(v.data(), v.size() * sizeof(T));
  }
  void put(const std::optional<double>& v) {
    put(v.has_value());
    put(v.value_or(0.0));
  }
  void finish() {
    const std::uint32_t crc = crc_;
    put(crc);
    file_.commit();
  }

 private:
  StreamingFile file_;
  std::uint32_t crc_ = 0;  // crc32_z(0, Z_NULL, 0)
};

// An array section formed value by value (reordered, or expanded from bits): its length,
// then its values through a buffer of chunk_bytes.
template <class T>
class ArrayWriter {
 public:
  ArrayWriter(Writer& w, std::size_t n) : w_(w), left_(n) {
    w.put(std::uint64_t{n});
    buffer_.reserve(std::min(n, std::max<std::size_t>(chunk_bytes / sizeof(T), 1)));
  }
  void push(T v) {
    buffer_.push_back(v);
    if (buffer_.size() == buffer_.capacity()) flush();
  }
  void finish() {
    flush();
    if (left_ != 0) throw std::logic_error("checkpoint: an array section has fewer values than its length");
  }

 private:
  void flush() {
    if (buffer_.size() > left_) throw std::logic_error("checkpoint: an array section has more values than its length");
    w_.bytes(buffer_.data(), buffer_.size() * sizeof(T));
    left_ -= buffer_.size();
    buffer_.clear();
  }
  Writer& w_;
  std::size_t left_;
  std::vector<T> buffer_;
};

// Per-point values in canonical order (row-major lattice), whatever the storage order.
template <class V>
void put_canonical(Writer& w, const Lattice& lat, const V& v) {
  ArrayWriter<typename V::value_type> out(w, v.size());
  for (std::size_t k = 0; k < v.size(); ++k) out.push(v[lat.canonical[k]]);
  out.finish();
}

// The intact bit of every bond, one byte each, points in canonical order.
void put_bond_states(Writer& w, const Lattice& lat, const Bonds& bonds) {
  ArrayWriter<std::uint8_t> out(w, lat.size() * bonds.family);
  for (std::size_t k = 0; k < lat.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(lat.canonical[k]);
    for (std::size_t b = 0; b < bonds.family; ++b) out.push(bonds.is_intact(i, b));
  }
  out.finish();
}

// Reads the sections of a checkpoint file from after its magic to before its CRC, through
// a buffer of chunk_bytes; lengths are checked against what is left of the file.
class Reader {
 public:
  Reader(std::FILE* file, std::size_t size, std::string path) : file_(file), left_(size), path_(std::move(path)) {}

  void bytes(void* out, std::size_t size) {
    need(size);
    if (size && std::fread(out, 1, size, file_) != size) {
      if (std::feof(file_)) damaged("it ends early (truncated)");  // shortened while being read
      unreadable(path_);
    }
    left_ -= size;
  }
  template <class T>
  void get(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  void get(bool& v) {
    std::uint8_t b = 0;
    get(b);
    v = b != 0;
  }
  void get(std::string& s) {
    s.resize(length(1));
    bytes(s.data(), s.size());
  }
  template <class T>
  void get(std::vector<T>& v) {
    v.resize(length(sizeof(T)));
    bytes(v.data(), v.size() * sizeof(T));
  }
  void get(std::optional<double>& v) {
    bool has = false;
    double value = 0;
    get(has);
    get(value);
    v = has ? std::optional<double>(value) : std::nullopt;
  }
  template <class T>
  T get() {
    T v{};
    get(v);
    return v;
  }
  // The length of an array section of elements of this size.
  std::size_t length(std::size_t element) {
    std::uint64_t n = 0;
    get(n);
    if (n > left_ / element) damaged("an array is longer than the file");
    return static_cast<std::size_t>(n);
  }
  // The n values of an array section (its length read already): store(k, value) for each.
  template <class T, class F>
  void get_values(std::size_t n, F&& store) {
    std::vector<T> buffer(std::min(n, std::max<std::size_t>(chunk_bytes / sizeof(T), 1)));
    for (std::size_t k0 = 0; k0 < n; k0 += buffer.size()) {
      const std::size_t count = std::min(buffer.size(), n - k0);
      bytes(buffer.data(), count * sizeof(T));
      for (std::size_t k = 0; k < count; ++k) store(k0 + k, buffer[k]);
    }
  }
  bool at_end() const { return left_ == 0; }
  [[noreturn]] void damaged(const std::string& why) const { damaged_file(path_, why); }
  [[noreturn]] static void damaged_file(const std::string& path, const std::string& why) {
    throw IoError("checkpoint '" + path + "' is damaged: " + why + "; start the run again");
  }
  [[noreturn]] static void unreadable(const std::string& path) {
    throw IoError("cannot read checkpoint '" + path + "': " + std::strerror(errno ? errno : EIO));
  }

 private:
  void need(std::size_t bytes) const {
    if (left_ < bytes) damaged("it ends early (truncated)");
  }

  std::FILE* file_;
  std::size_t left_;  // bytes of sections not read yet
  std::string path_;
};

// Per-point values of a section in canonical order, into storage order.
template <class V>
void get_canonical(Reader& r, const Lattice& lat, std::size_t n, V& out) {
  out.resize(n);
  r.get_values<typename V::value_type>(n, [&](std::size_t k, auto v) { out[lat.canonical[k]] = v; });
}

void put_times(Writer& w, const CrackTimes& t) {
  w.put(t.t_break);
  w.put(t.break_where);
  w.put(t.t_init);
  w.put(t.t_init_flaw);
  w.put(t.t_edge);
  w.put(t.t_fail);
}
void get_times(Reader& r, CrackTimes& t) {
  r.get(t.t_break);
  r.get(t.break_where);
  r.get(t.t_init);
  r.get(t.t_init_flaw);
  r.get(t.t_edge);
  r.get(t.t_fail);
}

}  // namespace

void write_checkpoint(const std::string& path, const Model& m, const RunCheckpoint& c, const Fields& fields,
                      const std::vector<double>& phi) {
  const Lattice& lat = m.lattice;
  const Bonds& bonds = m.bonds;
  try {
    Writer w(path);
    w.bytes(magic, sizeof magic - 1);
    w.put(format_version);
    w.put(c.version);
    w.put(c.revision);
    w.put(c.scene_hash);
    w.put(c.scene_toml);
    w.put(std::uint64_t{lat.size()});
    w.put(std::uint64_t{bonds.family});

    w.put(c.step);
    for (const FieldArray* v : {&fields.ux, &fields.uy, &fields.vx, &fields.vy, &fields.fx, &fields.fy})
      put_canonical(w, lat, *v);
    put_canonical(w, lat, phi);
    put_bond_states(w, lat, bonds);
    w.put(c.verlet);

    const CrackObserver::State& o = c.observer;
    put_times(w, o.times);
    w.put(o.first_sample);
    put_canonical(w, lat, o.initially_damaged);
    w.put(o.initial_all);
    w.put(o.initial_flaw);
    w.put(o.last_cluster_count);
    w.put(o.last_damage_count);

    w.put(c.broken_bonds);
    w.put(c.next_damage_time);
    w.put(c.damage_points_initial);
    w.put(c.path_taken);
    w.put(c.path);
    w.put(c.damage_at);
    w.put(c.series);
    w.put(c.snapshots);
    w.put(c.phases);
    w.put(c.max_energy_ratio);
    w.put(c.loop_s);
    w.put(c.wall_s);
    w.finish();
  } catch (...) {
    std::remove((path + ".part").c_str());  // a failed write leaves the previous checkpoint alone
    throw;
  }
}

namespace {

// Reads exactly size bytes, or says why not (a file shortened while being read is truncated).
void read_exactly(std::FILE* f, void* out, std::size_t size, const std::string& path) {
  if (std::fread(out, 1, size, f) == size) return;
  if (std::ferror(f)) Reader::unreadable(path);
  Reader::damaged_file(path, "it ends early (truncated)");
}

// Checks a checkpoint's magic and its CRC-32 (one pass through a buffer of chunk_bytes) and
// leaves it positioned after the magic; returns the bytes between magic and CRC.
std::size_t check_file(std::FILE* f, const std::string& path) {
  struct stat st {};
  if (::fstat(::fileno(f), &st) != 0) Reader::unreadable(path);
  const std::size_t size = static_cast<std::size_t>(st.st_size), magic_size = sizeof magic - 1;
  char head[sizeof magic] = {};
  if (size < magic_size || std::fread(head, 1, magic_size, f) != magic_size || std::memcmp(head, magic, magic_size) != 0)
    throw InputError("'" + path + "' is not an OrthoPD checkpoint (it does not start with 'ORTHOPD-CHECKPOINT')");
  std::uint32_t stored_crc = 0;
  if (size < magic_size + sizeof(std::uint32_t) + sizeof stored_crc) Reader::damaged_file(path, "it ends early (truncated)");
  std::uint32_t crc = crc_update(0, head, magic_size);
  std::vector<char> buffer(chunk_bytes);
  for (std::size_t done = magic_size, body = size - sizeof stored_crc; done < body;) {
    const std::size_t count = std::min(buffer.size(), body - done);
    read_exactly(f, buffer.data(), count, path);
    crc = crc_update(crc, buffer.data(), count);
    done += count;
  }
  read_exactly(f, &stored_crc, sizeof stored_crc, path);
  if (crc != stored_crc) Reader::damaged_file(path, "its CRC-32 does not match its content");
  if (std::fseek(f, long(magic_size), SEEK_SET) != 0) Reader::unreadable(path);
  return size - magic_size - sizeof stored_crc;
}

RunCheckpoint read_sections(Reader& r, const std::string& path, const Model& m) {
  const auto version = r.get<std::uint32_t>();
  if (version != format_version)
    throw InputError("checkpoint '" + path + "' has format version " + std::to_string(version) +
                     ", this OrthoPD reads version " + std::to_string(format_version));
  RunCheckpoint c;
  r.get(c.version);
  r.get(c.revision);
  r.get(c.scene_hash);
  r.get(c.scene_toml);
  if (c.version != ORTHOPD_VERSION || c.revision != revision())
    throw InputError("checkpoint '" + path + "' was written by OrthoPD " + c.version + " (revision " + c.revision +
                     "), this is OrthoPD " + ORTHOPD_VERSION + " (revision " + revision() +
                     "): resume with the build that wrote it, or start the run again");
  const std::string hash = scene_hash(m.scene);
  if (c.scene_hash != hash)
    throw InputError("checkpoint '" + path + "' is of scene hash " + c.scene_hash + ", the scene to resume has hash " +
                     hash + ": the run folder's scene.toml was changed since the checkpoint");
  if (c.scene_toml != to_toml(m.scene))
    throw InputError("checkpoint '" + path + "' was written with another [output] table than the scene to resume: "
                     "the run folder's scene.toml was changed since the checkpoint");
  const Lattice& lat = m.lattice;
  const std::size_t family = m.bonds.family;
  const auto points = r.get<std::uint64_t>();
  const auto stored_family = r.get<std::uint64_t>();
  if (points != lat.size() || stored_family != family)
    throw InputError("checkpoint '" + path + "' has " + std::to_string(points) + " points and " +
                     std::to_string(stored_family) + " bonds per point, the scene builds " +
                     std::to_string(lat.size()) + " and " + std::to_string(family));

  auto per_point = [&](auto& out, bool may_be_empty) {
    const std::size_t n = r.length(sizeof(double));
    if (n != lat.size() && !(may_be_empty && n == 0)) r.damaged("a field has the wrong length");
    get_canonical(r, lat, n, out);
  };
  r.get(c.step);
  if (c.step < 0 || c.step > m.steps) r.damaged("its step is outside the run");
  c.fields = Fields(lat.size());
  for (FieldArray* v : {&c.fields.ux, &c.fields.uy, &c.fields.vx, &c.fields.vy, &c.fields.fx, &c.fields.fy})
    per_point(*v, false);
  per_point(c.phi, true);
  const std::size_t states = r.length(1);
  if (states != lat.size() * family) r.damaged("the bond states have the wrong length");
  c.intact = m.bonds.intact;  // the layout to restore into
  r.get_values<std::uint8_t>(states, [&](std::size_t k, std::uint8_t intact) {
    const std::size_t i = static_cast<std::size_t>(lat.canonical[k / family]), b = k % family;
    std::uint8_t& byte = c.intact[m.bonds.flag_byte(i, b)];
    byte = intact ? std::uint8_t(byte | m.bonds.flag_bit(i)) : std::uint8_t(byte & ~m.bonds.flag_bit(i));
  });
  r.get(c.verlet);

  CrackObserver::State& o = c.observer;
  get_times(r, o.times);
  r.get(o.first_sample);
  const std::size_t damaged = r.length(1);
  if (damaged != 0 && damaged != lat.size()) r.damaged("the initial damage has the wrong length");
  get_canonical(r, lat, damaged, o.initially_damaged);
  r.get(o.initial_all);
  r.get(o.initial_flaw);
  r.get(o.last_cluster_count);
  r.get(o.last_damage_count);

  r.get(c.broken_bonds);
  r.get(c.next_damage_time);
  r.get(c.damage_points_initial);
  r.get(c.path_taken);
  r.get(c.path);
  r.get(c.damage_at);
  r.get(c.series);
  r.get(c.snapshots);
  r.get(c.phases);
  r.get(c.max_energy_ratio);
  r.get(c.loop_s);
  r.get(c.wall_s);
  if (!r.at_end()) r.damaged("it has bytes after its last section");
  return c;
}

}  // namespace

RunCheckpoint read_checkpoint(const std::string& path, const Model& m) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) Reader::unreadable(path);
  try {
    Reader r(f, check_file(f, path), path);
    RunCheckpoint c = read_sections(r, path, m);
    std::fclose(f);
    return c;
  } catch (...) {
    std::fclose(f);
    throw;
  }
}

}  // namespace orthopd
