#include "orthopd/output/field_output.hpp"

#include <cstdio>

#include <nlohmann/json.hpp>

#include "orthopd/output/provenance.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"

namespace orthopd {

namespace {

constexpr std::int64_t format_version = 1;

// The resolved scene as one attribute per key: numbers, strings, booleans (0/1), number
// arrays; tables and arrays of tables flatten into dotted keys.
void scene_attributes(Hdf5File& h5, const std::string& object, const nlohmann::json& j, const std::string& key) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) scene_attributes(h5, object, v, key.empty() ? k : key + "." + k);
  } else if (j.is_array() && !j.empty() && j.front().is_object()) {
    for (std::size_t i = 0; i < j.size(); ++i) scene_attributes(h5, object, j[i], key + "[" + std::to_string(i) + "]");
  } else if (j.is_array() && !j.empty() && j.front().is_string()) {
    std::string joined;
    for (const auto& e : j) joined += (joined.empty() ? "" : ", ") + e.get<std::string>();
    h5.set_attribute(object, key, joined);
  } else if (j.is_array()) {
    h5.set_attribute(object, key, j.get<std::vector<double>>());
  } else if (j.is_boolean()) {
    h5.set_attribute(object, key, std::int64_t{j.get<bool>()});
  } else if (j.is_number_integer()) {
    h5.set_attribute(object, key, j.get<std::int64_t>());
  } else if (j.is_number()) {
    h5.set_attribute(object, key, j.get<double>());
  } else if (j.is_string()) {
    h5.set_attribute(object, key, j.get<std::string>());
  }
}

struct SeriesColumn {
  const char* name;
  const char* units;
  bool integer;
};
constexpr SeriesColumn series_columns[] = {
    {"t", "s", false},          {"broken_bonds", "", true},     {"damage_points", "", true},
    {"grip_force", "N", false}, {"kinetic_energy", "J", false}, {"strain_energy", "J", false},
    {"grip_work", "J", false},
};

// /points/family_offsets: the lattice offset (a, b) of each family slot k, so that a reader
// rebuilds the bond behind bit k of intact_bonds (the point at (ix + a, iy + b)).
void write_family_offsets(Hdf5File& h5, const Stencil& stencil) {
  std::vector<std::int32_t> ab;
  for (std::size_t k = 0; k < stencil.size(); ++k) ab.insert(ab.end(), {stencil.a[k], stencil.b[k]});
  h5.write("/points/family_offsets", ab, {stencil.size(), 2});
  h5.set_attribute("/points/family_offsets", "units", "lattice spacings");
  h5.set_attribute("/points/family_offsets", "meaning",
                   "row k: the offset (a, b) of the bond in bit k of a snapshot's intact_bonds");
}

}  // namespace

FieldFile::FieldFile(const Model& m, const std::string& dir)
    : model_(m), dir_(dir), h5_(dir + "/" + file_name, Hdf5File::Mode::create) {
  const Scene& s = m.scene;
  const std::vector<std::int32_t>& order = m.lattice.canonical;
  const std::size_t n = order.size();

  h5_.set_attribute("/", "format", "orthopd-fields");
  h5_.set_attribute("/", "format_version", format_version);
  h5_.set_attribute("/", "complete", std::int64_t{0});
  h5_.set_attribute("/", "status", "running");
  h5_.set_attribute("/", "scene", s.name);
  h5_.set_attribute("/", "scene_hash", scene_hash(s));
  h5_.set_attribute("/", "revision", revision());
  h5_.set_attribute("/", "scene_toml", to_toml(s));
  h5_.set_attribute("/", "points", static_cast<std::int64_t>(n));
  h5_.set_attribute("/", "dt", m.dt);
  h5_.set_attribute("/", "snapshots", std::int64_t{0});
  h5_.create_group("/scene");
  scene_attributes(h5_, "/scene", nlohmann::json::parse(to_json(s)), "");

  h5_.create_group("/points");
  std::vector<double> xy(2 * n);
  std::vector<std::int32_t> ix(n), iy(n), vertex(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t i = order[k];
    xy[2 * k] = m.lattice.x[i];
    xy[2 * k + 1] = m.lattice.y[i];
    ix[k] = m.lattice.ix[i];
    iy[k] = m.lattice.iy[i];
    vertex[k] = static_cast<std::int32_t>(k);
  }
  h5_.write("/points/xy", xy, {n, 2});
  h5_.set_attribute("/points/xy", "units", "m");
  h5_.write("/points/ix", ix, {n});
  h5_.write("/points/iy", iy, {n});
  h5_.write("/points/vertex", vertex, {n});
  h5_.set_attribute("/points", "dx", s.lattice.dx);
  h5_.set_attribute("/points", "nx", std::int64_t{m.lattice.nx});
  h5_.set_attribute("/points", "ny", std::int64_t{m.lattice.ny});
  h5_.set_attribute("/points", "order", "row-major lattice order: iy, then ix");
  // ix, iy count along the lattice's own axes, turned by this angle from x (docs/model.md section 18).
  if (m.lattice.turned()) h5_.set_attribute("/points", "lattice_rotation_deg", m.lattice.rotation_deg);
  if (s.output.intact_bonds) write_family_offsets(h5_, m.stencil);

  h5_.create_growing("/snapshot_times", false);
  h5_.create_growing("/snapshot_steps", true);
  h5_.create_group("/snapshots");
  h5_.create_group("/series");
  for (const SeriesColumn& c : series_columns) {
    const std::string path = std::string("/series/") + c.name;
    h5_.create_growing(path, c.integer);
    h5_.set_attribute(path, "units", c.units);
  }
  h5_.flush();

  layout_.h5_file = file_name;
  layout_.grid_name = s.name;
  layout_.points = n;
  layout_.positions = "/points/xy";
  layout_.vertices = "/points/vertex";
  if (s.output.displacement) layout_.fields.push_back({"displacement", 2});
  if (s.output.damage) layout_.fields.push_back({"damage", 1});
  if (s.output.velocity) layout_.fields.push_back({"velocity", 2});
  pair_.resize(s.output.displacement || s.output.velocity ? 2 * n : 0);
  single_.resize(s.output.damage ? n : 0);
  write_xdmf();
}

void FieldFile::add_series(const SeriesRow& row) { pending_.push_back(row); }

void FieldFile::write_series() {
  if (pending_.empty()) return;
  auto column = [&](auto get) {
    std::vector<decltype(get(pending_[0]))> v;
    for (const SeriesRow& r : pending_) v.push_back(get(r));
    return v;
  };
  h5_.append("/series/t", column([](const SeriesRow& r) { return r.t; }));
  h5_.append("/series/broken_bonds", column([](const SeriesRow& r) { return r.broken_bonds; }));
  h5_.append("/series/damage_points", column([](const SeriesRow& r) { return r.damage_points; }));
  h5_.append("/series/grip_force", column([](const SeriesRow& r) { return r.grip_force; }));
  h5_.append("/series/kinetic_energy", column([](const SeriesRow& r) { return r.kinetic_energy; }));
  h5_.append("/series/strain_energy", column([](const SeriesRow& r) { return r.strain_energy; }));
  h5_.append("/series/grip_work", column([](const SeriesRow& r) { return r.grip_work; }));
  pending_.clear();
}

void FieldFile::gather(std::span<const double> x, std::span<const double> y) {
  const std::vector<std::int32_t>& order = model_.lattice.canonical;
  for (std::size_t k = 0; k < order.size(); ++k) {
    pair_[2 * k] = x[order[k]];
    pair_[2 * k + 1] = y[order[k]];
  }
}

void FieldFile::gather(std::span<const double> v) {
  const std::vector<std::int32_t>& order = model_.lattice.canonical;
  for (std::size_t k = 0; k < order.size(); ++k) single_[k] = v[order[k]];
}

// Bit k of a point's mask: its bond along family offset k exists and is intact. The bits
// are per offset, not per storage slot, so they do not depend on the storage order.
void FieldFile::gather_intact_bonds() {
  const std::vector<std::int32_t>& order = model_.lattice.canonical;
  const Bonds& bonds = model_.bonds;
  masks_.assign(order.size(), 0);
  for (std::size_t c = 0; c < order.size(); ++c) {
    const auto i = static_cast<std::size_t>(order[c]);
    std::uint32_t mask = 0;
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t) {
      if (bonds.is_intact(i, k)) mask |= std::uint32_t{1} << k;
    });
    masks_[c] = mask;
  }
}

void FieldFile::snapshot(std::int64_t step, double t, const Fields& f, const std::vector<double>& phi) {
  const OutputSpec& out = model_.scene.output;
  const std::size_t n = model_.lattice.canonical.size();
  char name[32];
  std::snprintf(name, sizeof name, "/snapshots/%06zu", snapshots_.size());
  const std::string group = name;
  h5_.create_group(group);
  if (out.displacement) {
    gather(f.ux, f.uy);
    h5_.write(group + "/displacement", pair_, {n, 2});
    h5_.set_attribute(group + "/displacement", "units", "m");
  }
  if (out.damage) {
    gather(phi);
    h5_.write(group + "/damage", single_, {n}, true);  // mostly zeros: deflate pays
  }
  if (out.velocity) {
    gather(f.vx, f.vy);
    h5_.write(group + "/velocity", pair_, {n, 2});
    h5_.set_attribute(group + "/velocity", "units", "m/s");
  }
  if (out.intact_bonds) {
    gather_intact_bonds();
    h5_.write(group + "/intact_bonds", masks_, {n}, true);  // interior points repeat one mask
  }
  h5_.set_attribute(group, "time", t);
  h5_.set_attribute(group, "step", step);
  h5_.append("/snapshot_times", std::vector<double>{t});
  h5_.append("/snapshot_steps", std::vector<std::int64_t>{step});
  write_series();
  snapshots_.push_back({t, group});
  h5_.set_attribute("/", "snapshots", static_cast<std::int64_t>(snapshots_.size()));
  h5_.flush();
  write_xdmf();  // after the flush: the sidecar never points at data not yet on the disk
}

void FieldFile::copy_snapshots(const std::string& previous, std::size_t count) {
  const Hdf5File from(previous, Hdf5File::Mode::read);
  const std::size_t n = model_.lattice.canonical.size();
  const std::vector<double> times = count ? from.read_doubles("/snapshot_times") : std::vector<double>{};
  const std::vector<std::int64_t> steps = count ? from.read_integers("/snapshot_steps") : std::vector<std::int64_t>{};
  if (times.size() < count || steps.size() < count)
    throw IoError("cannot resume the field file '" + previous + "': it holds " + std::to_string(times.size()) +
                  " snapshots, the checkpoint counts " + std::to_string(count));
  for (std::size_t k = 0; k < count; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/snapshots/%06zu", k);
    const std::string group = name;
    h5_.create_group(group);
    for (const char* field : {"displacement", "damage", "velocity"}) {
      const std::string path = group + "/" + field;
      if (!from.exists(path)) continue;
      const bool single = std::string(field) == "damage";
      h5_.write(path, from.read_doubles(path), single ? std::vector<hsize_t>{n} : std::vector<hsize_t>{n, 2}, single);
      if (!single) h5_.set_attribute(path, "units", from.attribute_string(path, "units"));
    }
    if (const std::string masks = group + "/intact_bonds"; from.exists(masks)) {
      const std::vector<std::int64_t> wide = from.read_integers(masks);
      h5_.write(masks, std::vector<std::uint32_t>(wide.begin(), wide.end()), {n}, true);
    }
    h5_.set_attribute(group, "time", from.attribute_double(group, "time"));
    h5_.set_attribute(group, "step", from.attribute_integer(group, "step"));
    snapshots_.push_back({times[k], group});
  }
  if (count) {
    h5_.append("/snapshot_times", std::vector<double>(times.begin(), times.begin() + count));
    h5_.append("/snapshot_steps", std::vector<std::int64_t>(steps.begin(), steps.begin() + count));
  }
  write_series();
  h5_.set_attribute("/", "snapshots", static_cast<std::int64_t>(snapshots_.size()));
  h5_.flush();
  write_xdmf();
}

void FieldFile::finish(bool complete, const std::string& error, const std::string& metrics_json) {
  write_series();
  h5_.set_attribute("/", "status", complete ? "complete" : "partial");
  h5_.set_attribute("/", "error", error);
  h5_.set_attribute("/", "metrics_json", metrics_json);
  h5_.set_attribute("/", "complete", std::int64_t{complete});
  h5_.flush();
}

void FieldFile::write_xdmf() const { write_file_atomic(dir_ + "/" + xdmf_name, xdmf_text(layout_, snapshots_)); }

void SeriesRow::visit(Archive& a) {
  a.field("t", t);
  a.field("broken_bonds", broken_bonds);
  a.field("damage_points", damage_points);
  a.field("grip_force", grip_force);
  a.field("kinetic_energy", kinetic_energy);
  a.field("strain_energy", strain_energy);
  a.field("grip_work", grip_work);
}

}  // namespace orthopd
