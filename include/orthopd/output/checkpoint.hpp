#pragma once
// checkpoint.bin, in a run folder: everything a run needs to continue bit for bit from the
// end of one of its steps (`orthopd run --resume DIR`). What that is, the run names field by
// field (the state each component owns: run.cpp's checkpointed_state); this file holds it
// with a header that says who wrote it and for what. There is no random state to keep: the
// Weibull critical stretches are drawn once, from the scene's seed, when the model is built.
//
// Format (version 2): "ORTHOPD-CHECKPOINT\n", u32 format version, then named fields
// (archive.hpp): the header group (OrthoPD's version and revision, the scene hash, the
// resolved scene, the points, the bond slots per point, the step), the state group, and
// last the CRC-32 (zlib) of every byte before it. A checkpoint of another format version
// is refused with both versions named.
//
// It is written like every output (atomic_file.hpp): to checkpoint.bin.part, fsync, rename.
// A run killed at any moment leaves the previous checkpoint or the new one, never a mix.
// It is written as a stream with a running CRC, from the run's own arrays: reordering and
// the bond bytes go through a buffer of 1 MiB, so a checkpoint adds that to the run's
// memory, not a second copy of the state. Reading goes through the same buffers straight
// into the run's arrays, after a first pass that checks the CRC.

#include <cstdint>
#include <functional>
#include <string>

#include "orthopd/model/archive.hpp"
#include "orthopd/model/model.hpp"

namespace orthopd {

constexpr const char* checkpoint_file_name = "checkpoint.bin";

// The run's checkpointed state, named through the archive: called once to write it, once
// to read it back into the same places.
using CheckpointState = std::function<void(Archive&)>;

// The checkpoint of model m after `step` (its bonds' states are those of m.bonds).
void write_checkpoint(const std::string& path, const Model& m, std::int64_t step, const CheckpointState& state);

// Reads a checkpoint for model m into the state (and m.bonds' states) and returns its step.
// Throws IoError when the file cannot be read or is damaged (truncated, checksum, a field
// out of place), InputError when it is of another format version, another OrthoPD build,
// another scene (hash or [output]) or another lattice; all of that is checked before any
// of the state is read.
std::int64_t read_checkpoint(const std::string& path, Model& m, const CheckpointState& state);

}  // namespace orthopd
