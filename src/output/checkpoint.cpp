#include "orthopd/output/checkpoint.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include <sys/stat.h>

#include <zlib.h>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/output/provenance.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"

namespace orthopd {

namespace {

constexpr char magic[] = "ORTHOPD-CHECKPOINT\n";
constexpr std::uint32_t format_version = 2;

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


// The tags of archive.hpp's fields.
enum class Tag : std::uint8_t {
  integer = 1,
  real,
  flag,
  optional_real,
  text,
  reals,
  bytes,
  bond_states,
  group,
  end,
  list
};

const char* tag_name(Tag t) {
  static const char* const names[] = {"?",     "integer", "real",        "flag",  "optional real", "text",
                                      "reals", "bytes",   "bond states", "group", "end of group",  "list"};
  const auto k = static_cast<std::size_t>(t);
  return k < std::size(names) ? names[k] : "unknown";
}

// The writer and the reader are the two directions of one format: each field kind has its
// overload in both, writing the tag and value that the other reads and checks.
class ArchiveWriter final : public Archive {
 public:
  ArchiveWriter(Writer& w, const Lattice& lat) : w_(w), lat_(lat) {}
  bool reading() const override { return false; }

  void field(std::string_view name, std::int64_t& v) override { value(name, Tag::integer, v); }
  void field(std::string_view name, double& v) override { value(name, Tag::real, v); }
  void field(std::string_view name, bool& v) override { value(name, Tag::flag, std::uint8_t{v}); }
  void field(std::string_view name, std::optional<double>& v) override {
    head(name, Tag::optional_real);
    w_.put(std::uint8_t{v.has_value()});
    w_.put(v.value_or(0.0));
  }
  void field(std::string_view name, std::string& v) override { value(name, Tag::text, v); }
  void per_point(std::string_view name, AlignedVector<double>& v) override { canonical(name, Tag::reals, v); }
  void per_point(std::string_view name, std::vector<double>& v, bool) override { canonical(name, Tag::reals, v); }
  void per_point(std::string_view name, std::vector<std::uint8_t>& v, bool) override { canonical(name, Tag::bytes, v); }
  void bond_states(std::string_view name, Bonds& bonds) override {
    head(name, Tag::bond_states);
    put_bond_states(w_, lat_, bonds);
  }

 protected:
  void begin_group(std::string_view name) override { head(name, Tag::group); }
  void end_group() override { w_.put(static_cast<std::uint8_t>(Tag::end)); }
  void begin_list(std::string_view name, std::size_t& n) override { value(name, Tag::list, std::uint64_t{n}); }

 private:
  void head(std::string_view name, Tag tag) {
    w_.put(static_cast<std::uint8_t>(name.size()));
    w_.bytes(name.data(), name.size());
    w_.put(static_cast<std::uint8_t>(tag));
  }
  template <class T>
  void value(std::string_view name, Tag tag, const T& v) {
    head(name, tag);
    w_.put(v);
  }
  template <class V>
  void canonical(std::string_view name, Tag tag, const V& v) {
    head(name, tag);
    put_canonical(w_, lat_, v);
  }

  Writer& w_;
  const Lattice& lat_;
};

class ArchiveReader final : public Archive {
 public:
  ArchiveReader(Reader& r, const Lattice& lat) : r_(r), lat_(lat) {}
  bool reading() const override { return true; }

  void field(std::string_view name, std::int64_t& v) override { value(name, Tag::integer, v); }
  void field(std::string_view name, double& v) override { value(name, Tag::real, v); }
  void field(std::string_view name, bool& v) override {
    head(name, Tag::flag);
    v = r_.get<std::uint8_t>() != 0;
  }
  void field(std::string_view name, std::optional<double>& v) override {
    head(name, Tag::optional_real);
    const bool has = r_.get<std::uint8_t>() != 0;
    const double value = r_.get<double>();
    v = has ? std::optional<double>(value) : std::nullopt;
  }
  void field(std::string_view name, std::string& v) override { value(name, Tag::text, v); }
  void per_point(std::string_view name, AlignedVector<double>& v) override { canonical(name, Tag::reals, v, false); }
  void per_point(std::string_view name, std::vector<double>& v, bool may_be_empty) override {
    canonical(name, Tag::reals, v, may_be_empty);
  }
  void per_point(std::string_view name, std::vector<std::uint8_t>& v, bool may_be_empty) override {
    canonical(name, Tag::bytes, v, may_be_empty);
  }
  void bond_states(std::string_view name, Bonds& bonds) override {
    head(name, Tag::bond_states);
    const std::size_t family = bonds.family, n = r_.length(1);
    if (n != lat_.size() * family) r_.damaged("'" + std::string(name) + "' has the wrong length");
    r_.get_values<std::uint8_t>(n, [&](std::size_t k, std::uint8_t intact) {
      bonds.set_intact(static_cast<std::size_t>(lat_.canonical[k / family]), k % family, intact != 0);
    });
  }

 protected:
  void begin_group(std::string_view name) override { head(name, Tag::group); }
  void end_group() override {
    if (static_cast<Tag>(r_.get<std::uint8_t>()) != Tag::end) r_.damaged("a group has fields after its last one");
  }
  void begin_list(std::string_view name, std::size_t& n) override {
    head(name, Tag::list);
    n = r_.length(1);  // each item takes at least a byte
  }

 private:
  // The next field must be `name` of this type: anything else is a damaged file.
  void head(std::string_view name, Tag tag) {
    std::string found(r_.get<std::uint8_t>(), '\0');
    r_.bytes(found.data(), found.size());
    const auto found_tag = static_cast<Tag>(r_.get<std::uint8_t>());
    if (found != name || found_tag != tag)
      r_.damaged("it has the field '" + found + "' (" + tag_name(found_tag) + ") where '" + std::string(name) + "' (" +
                 tag_name(tag) + ") belongs");
  }
  template <class T>
  void value(std::string_view name, Tag tag, T& v) {
    head(name, tag);
    r_.get(v);
  }
  template <class V>
  void canonical(std::string_view name, Tag tag, V& v, bool may_be_empty) {
    head(name, tag);
    const std::size_t n = r_.length(sizeof(typename V::value_type));
    if (n != lat_.size() && !(may_be_empty && n == 0))
      r_.damaged("'" + std::string(name) + "' has " + std::to_string(n) + " values for " + std::to_string(lat_.size()) +
                 " points");
    get_canonical(r_, lat_, n, v);
  }

  Reader& r_;
  const Lattice& lat_;
};

// Who wrote a checkpoint, for what, and after which step.
struct Header {
  std::string version, revision, scene_hash, scene_toml;
  std::int64_t points = 0, family = 0, step = 0;

  void visit(Archive& a) {
    a.field("version", version);
    a.field("revision", revision);
    a.field("scene_hash", scene_hash);
    a.field("scene_toml", scene_toml);
    a.field("points", points);
    a.field("bond_slots_per_point", family);
    a.field("step", step);
  }
};

// The run's state as one group: CheckpointState through the archive's group().
struct StateGroup {
  const CheckpointState& visit_state;
  void visit(Archive& a) { visit_state(a); }
};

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
  if (size < magic_size || std::fread(head, 1, magic_size, f) != magic_size ||
      std::memcmp(head, magic, magic_size) != 0)
    throw InputError("'" + path + "' is not an OrthoPD checkpoint (it does not start with 'ORTHOPD-CHECKPOINT')");
  std::uint32_t stored_crc = 0;
  if (size < magic_size + sizeof(std::uint32_t) + sizeof stored_crc)
    Reader::damaged_file(path, "it ends early (truncated)");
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


// A checkpoint that does not belong to this run: another build, scene or lattice.
void check_header(const Header& h, const Model& m, const std::string& path) {
  if (h.version != version() || h.revision != revision())
    throw InputError("checkpoint '" + path + "' was written by OrthoPD " + h.version + " (revision " + h.revision +
                     "), this is OrthoPD " + version() + " (revision " + revision() +
                     "): resume with the build that wrote it, or start the run again");
  const std::string hash = scene_hash(m.scene);
  if (h.scene_hash != hash)
    throw InputError("checkpoint '" + path + "' is of scene hash " + h.scene_hash + ", the scene to resume has hash " +
                     hash + ": the run folder's scene.toml was changed since the checkpoint");
  if (h.scene_toml != to_toml(m.scene))
    throw InputError("checkpoint '" + path +
                     "' was written with another [output] table than the scene to resume: "
                     "the run folder's scene.toml was changed since the checkpoint");
  const auto points = static_cast<std::int64_t>(m.lattice.size()), family = static_cast<std::int64_t>(m.bonds.family);
  if (h.points != points || h.family != family)
    throw InputError("checkpoint '" + path + "' has " + std::to_string(h.points) + " points and " +
                     std::to_string(h.family) + " bonds per point, the scene builds " + std::to_string(points) +
                     " and " + std::to_string(family));
  if (h.step < 0 || h.step > m.steps) Reader::damaged_file(path, "its step is outside the run");
}

}  // namespace

void Archive::field(std::string_view name, std::size_t& v) {
  auto wide = static_cast<std::int64_t>(v);
  field(name, wide);
  if (wide < 0) throw IoError("checkpoint: the count '" + std::string(name) + "' is negative");
  v = static_cast<std::size_t>(wide);
}

void Archive::field(std::string_view name, Vec2& v) {
  begin_group(name);
  field("x", v[0]);
  field("y", v[1]);
  end_group();
}

void write_checkpoint(const std::string& path, const Model& m, std::int64_t step, const CheckpointState& state) {
  try {
    Writer w(path);
    w.bytes(magic, sizeof magic - 1);
    w.put(format_version);
    ArchiveWriter a(w, m.lattice);
    Header h{version(),
             revision(),
             scene_hash(m.scene),
             to_toml(m.scene),
             static_cast<std::int64_t>(m.lattice.size()),
             static_cast<std::int64_t>(m.bonds.family),
             step};
    a.group("header", h);
    StateGroup s{state};
    a.group("state", s);
    w.finish();
  } catch (...) {
    std::remove((path + ".part").c_str());  // a failed write leaves the previous checkpoint alone
    throw;
  }
}

std::int64_t read_checkpoint(const std::string& path, Model& m, const CheckpointState& state) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) Reader::unreadable(path);
  try {
    Reader r(f, check_file(f, path), path);
    const auto stored_version = r.get<std::uint32_t>();
    if (stored_version != format_version)
      throw InputError("checkpoint '" + path + "' has format version " + std::to_string(stored_version) +
                       ", this OrthoPD reads version " + std::to_string(format_version) + ": start the run again");
    ArchiveReader a(r, m.lattice);
    Header h;
    a.group("header", h);
    check_header(h, m, path);
    StateGroup s{state};
    a.group("state", s);
    if (!r.at_end()) r.damaged("it has bytes after its last section");
    std::fclose(f);
    return h.step;
  } catch (...) {
    std::fclose(f);
    throw;
  }
}

}  // namespace orthopd
