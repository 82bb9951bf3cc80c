#pragma once
// What a rank of a run on several MPI ranks takes from the others, only when a step needs
// it: the bits of their bonds, their damage, displacements and velocities at the output
// steps and for failure messages, and their forces too for checkpoints and the final
// state; and the plate's kinetic energy, an exact sum of the ranks' (no point gathered).
// On one process it gathers nothing.

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/model.hpp"

namespace orthopd {

class PlateGather {
 public:
  enum What : unsigned { bits = 1, motion = 2, forces = 4 };

  // seconds: where the time spent gathering is added (the communication phase).
  PlateGather(Model& model, Fields& fields, double& seconds);

  void operator()(unsigned what);
  // Every point's damage (a value per stored point; each rank computes its own).
  void damage(std::vector<double>& phi);
  // A damage image's plate pixels, each rank's own painted (plate_pixels), combined on the root.
  void plate_image(std::vector<std::uint8_t>& pixels);
  // The plate's kinetic energy, to the same bits on every rank as on one process: each
  // rank's exact sum over its own points, added over the ranks.
  double kinetic_energy();

 private:
  Model& m_;
  Fields& f_;
  double& seconds_;
  const Communicator& world_;
};

}  // namespace orthopd
