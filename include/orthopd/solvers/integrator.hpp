#pragma once
// Explicit velocity Verlet (paper Eq. 26, 28): half kick, drift, new forces, half kick,
// with the grips prescribed after each move. It also integrates the work of the grips,
// so that kinetic + strain - grip work can be checked for conservation.
//
// A run spread over MPI ranks (the model's domain) moves and computes each rank's own
// points only, and every rank keeps what the step reports (broken bonds, finiteness,
// grip force and work, strain energy) the same as one process would.

#include <cstdint>
#include <vector>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/archive.hpp"
#include "orthopd/model/model.hpp"

namespace orthopd {

class VelocityVerlet {
 public:
  // Takes the fields as they are (initial velocities included), applies the grips at
  // t = 0 and computes the first forces (and the strain energy, with track_energy).
  VelocityVerlet(Model& model, Fields& fields, bool track_energy = false);

  // Advances one step; returns the number of bonds (pairs) that broke in it. With
  // with_energy (only in a run that tracks energy) the force kernel also sums the strain
  // energy: runs pay for it on their sampling steps only.
  //
  // With observed false the caller promises not to read the velocities before the next
  // step: the step's closing half kick is then left pending and done in the next step's
  // pass over the points (kick, kick, drift), one pass instead of two, the same bits.
  // A non-finite velocity is then found in that pass, and the failure is the pending
  // step's: finite() turns false and steps_done() stays at that step.
  //
  // With a vector build in one process, the force kernel does the step's opening (kicks,
  // drift, grips) in its own pass over the points (forces.hpp: StepOpening,
  // steps_opened_in_force_pass), the same bits; its time is then the force phase's.
  std::int64_t step(bool with_energy = false, bool observed = true);

  // Does the last step's pending closing half kick, if any, so that the velocities are
  // those of the step (for a checkpoint); returns finite(). The next step is unchanged.
  bool complete_step();

  // Strain energy (J) at the last step computed with energy, or at t = 0.
  double strain_energy() const { return state_.strain_energy; }

  double time() const { return double(state_.step) * model_.dt; }
  std::int64_t steps_done() const { return state_.step; }
  double grip_force() const { return state_.grip_force; }  // N, applied by the +axis grip
  double grip_work() const { return state_.grip_work; }    // J, by both grips since t = 0
  bool finite() const { return state_.finite; }            // every velocity finite after the last step

  double force_seconds = 0, integration_seconds = 0;  // phase times
  // Of those, what sampling adds (the run's "sampling" report): the force passes that also
  // sum the strain energy, how many, and the closing half kicks of observed steps.
  double energy_force_seconds = 0, closing_kick_seconds = 0;
  std::int64_t energy_steps = 0;
  double communication_seconds = 0;  // MPI ranks' exchanges, in neither
  double halo_seconds = 0;           // of which the ghosts' displacements

  // What the integrator keeps between steps besides the fields (forces included) and the
  // bonds: a checkpoint saves it through visit() (archive.hpp), and with the fields and
  // bonds back the run continues bit for bit.
  struct State {
    std::int64_t step = 0;
    double strain_energy = 0, grip_force = 0, grip_power = 0, grip_work = 0;
    bool finite = true;
    void visit(Archive& a);
  };
  State& state() { return state_; }

 private:
  void update_grip_power();

  std::int64_t forces(bool with_energy, StepOpening* opening = nullptr);
  // The step's opening and forces, in one pass or two (below); 0 when it failed.
  std::int64_t open_and_force(bool with_energy);
  // A step in two passes (the integrator's loops, then the force kernel), and its closing.
  std::int64_t open_and_compute_forces(bool with_energy);
  void close_step(bool observed);

  bool all_finite(bool finite_here);  // on every rank

  Model& model_;
  Fields& f_;
  FieldArray point_energy_;  // allocated only when the run tracks energy
  State state_;
  bool kick_pending_ = false;  // the last step's closing half kick is not done yet
  // Whether the force kernel opens each step in its own pass (forces.hpp: StepOpening),
  // and only then, the bonds' reach and the grips in storage order.
  bool steps_opened_in_force_pass_ = false;
  std::int64_t opening_reach_ = 0;
  std::vector<GripPoint> grip_points_;
};

}  // namespace orthopd
