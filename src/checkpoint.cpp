#include "orthopd/checkpoint.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <type_traits>

#include <zlib.h>

#include "orthopd/atomic_file.hpp"
#include "orthopd/errors.hpp"
#include "orthopd/scene_loader.hpp"

namespace orthopd {

namespace {

constexpr char magic[] = "ORTHOPD-CHECKPOINT\n";
constexpr std::uint32_t format_version = 1;

std::uint32_t crc_of(const char* data, std::size_t size) {
  return static_cast<std::uint32_t>(crc32_z(crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(data), size));
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put(bool v) { put(std::uint8_t{v}); }
  void put(const std::string& s) {
    put(std::uint64_t{s.size()});
    out_.append(s);
  }
  template <class T>
  void put(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(std::uint64_t{v.size()});
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put(const std::optional<double>& v) {
    put(v.has_value());
    put(v.value_or(0.0));
  }
  std::string finish() {
    put(crc_of(out_.data(), out_.size()));
    return std::move(out_);
  }
  std::string& text() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string data, std::string path) : data_(std::move(data)), path_(std::move(path)) {}

  template <class T>
  void get(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof v);
    std::memcpy(&v, data_.data() + pos_, sizeof v);
    pos_ += sizeof v;
  }
  void get(bool& v) {
    std::uint8_t b = 0;
    get(b);
    v = b != 0;
  }
  void get(std::string& s) {
    const std::size_t n = length(1);
    s.assign(data_.data() + pos_, n);
    pos_ += n;
  }
  template <class T>
  void get(std::vector<T>& v) {
    const std::size_t n = length(sizeof(T));
    v.resize(n);
    if (n) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));  // an empty vector's data() may be null
    pos_ += n * sizeof(T);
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
  bool at_end() const { return pos_ == data_.size(); }
  [[noreturn]] void damaged(const std::string& why) const {
    throw IoError("checkpoint '" + path_ + "' is damaged: " + why + "; start the run again");
  }

 private:
  void need(std::size_t bytes) const {
    if (data_.size() - pos_ < bytes) damaged("it ends early (truncated)");
  }
  std::size_t length(std::size_t element) {
    std::uint64_t n = 0;
    get(n);
    if (n > (data_.size() - pos_) / element) damaged("an array is longer than the file");
    return static_cast<std::size_t>(n);
  }

  std::string data_;
  std::string path_;
  std::size_t pos_ = 0;
};

// Per-point values, storage order <-> canonical order.
template <class V>
std::vector<typename V::value_type> canonical(const Lattice& lat, const V& v) {
  std::vector<typename V::value_type> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) out[k] = v[lat.canonical[k]];
  return out;
}
template <class T>
std::vector<T> stored(const Lattice& lat, const std::vector<T>& v) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) out[lat.canonical[k]] = v[k];
  return out;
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

void write_checkpoint(const std::string& path, const Model& m, const RunCheckpoint& c) {
  const Lattice& lat = m.lattice;
  const Bonds& bonds = m.bonds;
  Writer w;
  w.text().append(magic);
  w.put(format_version);
  w.put(c.version);
  w.put(c.revision);
  w.put(c.scene_hash);
  w.put(c.scene_toml);
  w.put(std::uint64_t{lat.size()});
  w.put(std::uint64_t{bonds.family});

  w.put(c.step);
  for (const FieldArray* v : {&c.fields.ux, &c.fields.uy, &c.fields.vx, &c.fields.vy, &c.fields.fx, &c.fields.fy})
    w.put(canonical(lat, *v));
  w.put(canonical(lat, c.phi));
  std::vector<std::uint8_t> intact(lat.size() * bonds.family);
  for (std::size_t k = 0; k < lat.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(lat.canonical[k]);
    for (std::size_t b = 0; b < bonds.family; ++b) intact[k * bonds.family + b] = bonds.is_intact(i, b);
  }
  w.put(intact);
  w.put(c.verlet);

  const CrackObserver::State& o = c.observer;
  put_times(w, o.times);
  w.put(o.first_sample);
  w.put(canonical(lat, o.initially_damaged));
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
  write_file_atomic(path, w.finish());
}

RunCheckpoint read_checkpoint(const std::string& path, const Model& m) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read checkpoint '" + path + "': " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw IoError("cannot read checkpoint '" + path + "'");
  std::string data = text.str();

  const std::size_t magic_size = sizeof magic - 1;
  if (data.size() < magic_size || data.compare(0, magic_size, magic) != 0)
    throw InputError("'" + path + "' is not an OrthoPD checkpoint (it does not start with 'ORTHOPD-CHECKPOINT')");
  Reader crc_check(data, path);
  if (data.size() < magic_size + sizeof(std::uint32_t) * 2) crc_check.damaged("it ends early (truncated)");
  std::uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, data.data() + data.size() - sizeof stored_crc, sizeof stored_crc);
  if (crc_of(data.data(), data.size() - sizeof stored_crc) != stored_crc)
    crc_check.damaged("its CRC-32 does not match its content");
  data.resize(data.size() - sizeof stored_crc);

  Reader r(data.substr(magic_size), path);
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
    std::vector<double> v;
    r.get(v);
    if (v.size() != lat.size() && !(may_be_empty && v.empty())) r.damaged("a field has the wrong length");
    const std::vector<double> in_storage_order = stored(lat, v);
    out.assign(in_storage_order.begin(), in_storage_order.end());
  };
  r.get(c.step);
  if (c.step < 0 || c.step > m.steps) r.damaged("its step is outside the run");
  c.fields = Fields(lat.size());
  for (FieldArray* v : {&c.fields.ux, &c.fields.uy, &c.fields.vx, &c.fields.vy, &c.fields.fx, &c.fields.fy})
    per_point(*v, false);
  per_point(c.phi, true);
  std::vector<std::uint8_t> intact;
  r.get(intact);
  if (intact.size() != lat.size() * family) r.damaged("the bond states have the wrong length");
  Bonds bonds = m.bonds;  // the layout to restore into
  for (std::size_t k = 0; k < lat.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(lat.canonical[k]);
    for (std::size_t b = 0; b < family; ++b) bonds.set_intact(i, b, intact[k * family + b] != 0);
  }
  c.intact = std::move(bonds.intact);
  r.get(c.verlet);

  CrackObserver::State& o = c.observer;
  get_times(r, o.times);
  r.get(o.first_sample);
  std::vector<std::uint8_t> damaged;
  r.get(damaged);
  if (!damaged.empty() && damaged.size() != lat.size()) r.damaged("the initial damage has the wrong length");
  o.initially_damaged = stored(lat, damaged);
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

}  // namespace orthopd
