#pragma once
// One run of a scene, from the built model to the run folder:
//   scene.toml     the resolved scene (every default written out; runs again as it is)
//   derived.json   point and bond counts, dt_crit, c_m, c_a, memory
//   series.csv     t, broken bonds, damage points, grip force, energies, grip work
//   metrics.json   the crack-time metrics; written last, "complete": true only when the
//                  run reached time.end
//   fields.h5, fields.xmf, images/   only when the scene's [output] asks (run_output.hpp)
//   checkpoint.bin the state to continue from (checkpoint.hpp): every
//                  output.checkpoint_interval, and when stopped; removed once complete
// Files are written to a temporary name and renamed, so a crash never leaves a file that
// looks complete.

#include <csignal>
#include <cstdint>
#include <functional>
#include <string>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/archive.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/observers/metrics.hpp"
#include "orthopd/output/provenance.hpp"

namespace orthopd {

struct RunOptions {
  std::string out_dir;        // empty: write nothing (tests)
  bool progress = false;      // progress line on stderr
  bool log = true;            // summary and phase table on stdout
  bool track_energy = false;  // strain energy at sampling steps without writing (always when writing)
  // Continue the run in out_dir from its checkpoint.bin (checkpoint.hpp) instead of
  // starting it; the model must be built from the run folder's scene.toml.
  bool resume = false;
  // When it points at a nonzero value (the number of the signal that asked), the run stops
  // at the end of the current step, writes a checkpoint and partial results, and throws
  // Stopped (errors.hpp).
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct PhaseTimes {
  double forces = 0, integration = 0, output = 0;  // s
  // s, of the recording steps: the damage kernel, the crack observer (damage counts, the
  // metrics' searches, the crack path) and the energies (kinetic energy, blow-up check).
  double damage = 0, observers = 0, energies = 0;
  // s, what sampling adds inside the phases above: the force passes that also sum the strain
  // energy (energy_steps of them; part of forces) and the closing half kicks of the steps
  // that record (part of integration).
  double energy_forces = 0, closing_kicks = 0;
  std::int64_t energy_steps = 0;
  std::int64_t recording_steps = 0;  // the steps that recorded (Recorder::records), t = 0 included
  // What the strain energy adds to the force passes that sum it, s: their time less as many
  // of the other steps' (0 when every step of the `steps` sums it: no steps to compare).
  double energy_in_forces(std::int64_t steps) const;
  // What sampling costs, s: damage, observers, energies, closing kicks and the strain
  // energy in the force passes (docs/performance.md, "Sampling").
  double sampling(std::int64_t steps) const;
  double communication = 0;  // s, MPI exchanges and gathers (runs on several ranks only)
  double halo = 0;           // s, of which the ghosts' displacements every step
  void visit(Archive& a);    // for checkpoints
};

struct RunResult {
  CrackTimes times;
  std::vector<DamageCount> damage_at;
  std::int64_t damage_points_initial = 0;
  std::int64_t damage_points_final = 0;
  std::size_t broken_bonds_final = 0;
  CrackPath path;
  std::int64_t steps = 0;
  double t_end = 0;
  double wall_s = 0;              // whole run, including building the model
  double loop_s = 0;              // the time loop alone
  double bond_updates_per_s = 0;  // pairs x steps / loop_s
  PhaseTimes phases;
  // Largest energy (kinetic + strain; kinetic alone when the run does not track energy) over
  // the energy given (at t = 0 plus grip work) at the sampling steps: the blow-up detector
  // stops a run above blow_up_energy_factor (stability.hpp).
  double max_energy_ratio = 0;
  // Each rank's peak resident memory over the run (bytes, getrusage), in rank order.
  std::vector<std::int64_t> peak_resident_bytes;
  Fields fields;  // final state
};

// Called at every sampling step (tests look inside a run through it).
using SampleHook = std::function<void(double t, const Model&, const Fields&)>;

RunResult run_model(Model& model, const RunOptions& options, const SampleHook& hook = {});

// Derived values of a model as JSON text (what `orthopd info` prints).
std::string derived_json(const Model& model);

// How the model would split over `ranks` MPI ranks (decomposition.hpp) as JSON text: per
// rank its points, bond slots, peers and ghosts, and the bytes a rank receives every step
// and every sampling step (what `orthopd info --ranks N` prints, to size a cluster run).
std::string decomposition_json(const Model& model, int ranks);

// Metrics of a finished (or failed) run as JSON text.
std::string metrics_json(const Model& model, const RunResult& result, bool complete, const std::string& error);


// The name of a stop signal in messages: "SIGINT", "SIGTERM", "SIGHUP", else "a signal".
const char* signal_name(int signal);

}  // namespace orthopd
