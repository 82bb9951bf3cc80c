#pragma once
// checkpoint.bin, in a run folder: everything a run needs to continue bit for bit from the
// end of one of its steps (`orthopd run --resume DIR`). The fields (displacement, velocity
// and the forces the velocity Verlet reuses), the intact bit of every bond, the step, the
// integrator's grip state, the crack observer's state, the time series so far, how many
// field snapshots are in fields.h5, and the bookkeeping of the metrics. There is no random
// state to keep: the Weibull critical stretches are drawn once, from the scene's seed,
// when the model is built.
//
// Format (version 1): binary, little-endian, 64-bit values.
//   "ORTHOPD-CHECKPOINT\n", u32 format version, then the sections in the order of
//   RunCheckpoint below, each string and array led by its length (u64), and last the
//   CRC-32 (zlib) of every byte before it.
// Per-point and per-bond data are stored in canonical (row-major lattice) order, so a run
// may resume with another storage order, kernel build or thread count.
//
// It is written like every output (atomic_file.hpp): to checkpoint.bin.part, fsync, rename.
// A run killed at any moment leaves the previous checkpoint or the new one, never a mix.
// It is written as a stream, section after section with a running CRC, from the run's own
// arrays: reordering and the bond bytes go through a buffer of 1 MiB, so a checkpoint
// adds that and a copy of the observer's state (a byte per point) to the run's memory, not
// a second copy of the state. Reading goes through the same buffers, straight into the
// RunCheckpoint's arrays (and a first pass for the CRC).

#include <cstdint>
#include <string>
#include <vector>

#include "orthopd/field_output.hpp"
#include "orthopd/fields.hpp"
#include "orthopd/integrator.hpp"
#include "orthopd/metrics.hpp"
#include "orthopd/model.hpp"
#include "orthopd/run.hpp"

namespace orthopd {

struct RunCheckpoint {
  static constexpr const char* file_name = "checkpoint.bin";

  // Who wrote it, for what: resume refuses a checkpoint of another binary or scene.
  std::string version, revision, scene_hash, scene_toml;

  // The state at the end of step `step`. In memory per-point vectors are in the model's
  // storage order, and intact has the layout of Bonds::intact. Filled by read_checkpoint;
  // write_checkpoint takes the run's own arrays instead.
  std::int64_t step = 0;
  Fields fields;
  std::vector<double> phi;  // damage of the last computation; empty before the first
  std::vector<std::uint8_t> intact;
  VelocityVerlet::State verlet;
  CrackObserver::State observer;

  // What the run loop has recorded.
  std::int64_t broken_bonds = 0;
  std::int64_t next_damage_time = 0;
  std::int64_t damage_points_initial = 0;
  bool path_taken = false;
  CrackPath path;
  std::vector<DamageCount> damage_at;
  std::vector<SeriesRow> series;
  std::int64_t snapshots = 0;  // written to fields.h5
  double max_energy_ratio = 0;  // the blow-up detector's largest ratio so far (stability.hpp)

  // Wall-clock time spent before (added to the resumed run's; not part of the results).
  PhaseTimes phases;
  double loop_s = 0, wall_s = 0;
};

// The checkpoint of model m as it stands: the per-point state from fields and phi, the
// bonds from m, by reference (c.fields, c.phi and c.intact are not read), the rest from c.
// Throws IoError naming checkpoint.bin.part and the system's reason when it cannot be
// written; the .part file is then removed and the previous checkpoint stays.
void write_checkpoint(const std::string& path, const Model& m, const RunCheckpoint& c, const Fields& fields,
                      const std::vector<double>& phi);

// Reads and checks a checkpoint for model m: throws IoError when the file cannot be read
// or is damaged (truncated, checksum), InputError when it comes from another OrthoPD
// build, another scene (hash or [output]) or another lattice.
RunCheckpoint read_checkpoint(const std::string& path, const Model& m);

}  // namespace orthopd
