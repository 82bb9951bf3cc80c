#pragma once
// fields.h5, the field file of one run, and its XDMF sidecar fields.xmf. Points are stored
// in canonical (row-major lattice) order, so the file does not depend on the solver's
// storage order.
//
//   /                       attributes: format "orthopd-fields", format_version, complete
//                           (0 until the run reached its end), status ("running", "complete",
//                           "partial"), error, scene, scene_hash, revision, scene_toml,
//                           metrics_json (at the end), points, snapshots
//   /scene                  the resolved scene, one attribute per key ("plate.width",
//                           "holes[0].center", ...)
//   /points/xy              (points, 2) reference positions, m
//   /points/ix, /points/iy  lattice coordinates;  /points/vertex  0 .. points-1 (XDMF)
//   /points/family_offsets  (family, 2) int32 lattice offsets (a, b), only with intact_bonds
//   /snapshot_times, /snapshot_steps   one entry per snapshot written
//   /snapshots/000000/...   displacement (points, 2) m, damage (points), velocity (points, 2)
//                           m/s, intact_bonds (points) uint32, bit k set while the bond
//                           along family offset k is intact, as the scene asks (intact_bonds
//                           is not in fields.xmf); attributes time (s), step
//   /series/...             the run's series.csv columns, one entry per sample
//
// Every snapshot is followed by H5Fflush and a new fields.xmf: a run that dies leaves every
// snapshot before it readable, and complete = 0 says it did not finish.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/archive.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/output/hdf5_file.hpp"
#include "orthopd/output/xdmf.hpp"

namespace orthopd {

// One sample of the run's time series (the columns of series.csv).
struct SeriesRow {
  double t = 0;
  std::int64_t broken_bonds = 0, damage_points = 0;
  double grip_force = 0, kinetic_energy = 0, strain_energy = 0, grip_work = 0;
  void visit(Archive& a);  // for checkpoints
};

class FieldFile {
 public:
  // Creates dir/fields.h5 (replacing an older one) with the points and the scene.
  FieldFile(const Model& model, const std::string& dir);

  // Kept in memory and written with the next snapshot (or at finish): between snapshots
  // the file is not touched, so it stays as it was after the last flush.
  void add_series(const SeriesRow& row);
  // The scene's fields at step (time t); phi from compute_damage.
  void snapshot(std::int64_t step, double t, const Fields& fields, const std::vector<double>& phi);
  // A resumed run's file: copies the first `count` snapshots (and their attributes) of the
  // field file the run wrote before, `previous`, bit for bit; throws IoError when it cannot.
  void copy_snapshots(const std::string& previous, std::size_t count);
  // Marks the file complete (or partial, with the error) and flushes it.
  void finish(bool complete, const std::string& error, const std::string& metrics_json);

  std::size_t snapshots() const { return snapshots_.size(); }
  static constexpr const char* file_name = "fields.h5";
  static constexpr const char* xdmf_name = "fields.xmf";

 private:
  void write_series();
  void write_xdmf() const;
  void gather(std::span<const double> x, std::span<const double> y);  // -> pair_
  void gather(std::span<const double> v);                             // -> single_
  void gather_intact_bonds();                                         // -> masks_

  const Model& model_;
  std::string dir_;
  Hdf5File h5_;
  XdmfLayout layout_;
  std::vector<XdmfSnapshot> snapshots_;
  std::vector<SeriesRow> pending_;
  std::vector<double> pair_, single_;  // canonical-order buffers
  std::vector<std::uint32_t> masks_;
};

}  // namespace orthopd
