#pragma once
// Grips and their motion (docs/model.md section 11): two layers of points within delta of
// opposite edges move apart at the grip speed, from t = 0 or after a linear ramp.

#include <cstdint>
#include <vector>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/discretization/lattice.hpp"
#include "orthopd/scene/scene.hpp"

namespace orthopd {

// A grip point and the sign of its grip (-1 for the negative one, +1 for the positive).
struct GripPoint {
  std::int32_t index;
  double sign;
};

struct GripLoading {
  int axis = 1;                        // 0: x (left-right grips), 1: y (top-bottom)
  std::vector<std::int32_t> negative;  // grip at the low edge, moves towards -axis
  std::vector<std::int32_t> positive;  // grip at the high edge, moves towards +axis
  double velocity = 0;                 // m/s, each grip
  double ramp = 0;                     // s
  bool clamp_transverse = false;

  // Speed and displacement of the positive grip at time t (the negative one mirrors it).
  double speed(double t) const;
  double displacement(double t) const;
  // Acceleration of the grip (nonzero only during the ramp), for the work of the grips.
  double acceleration(double t) const;

  // Both grips' points: the negative grip's, then the positive one's.
  std::vector<std::int32_t> points() const {
    std::vector<std::int32_t> all = negative;
    all.insert(all.end(), positive.begin(), positive.end());
    return all;
  }

  // Prescribes the grip points' displacement and velocity at time t.
  void apply(double t, Fields& fields) const;

  // Both grips' points in storage order, for a pass over the points that prescribes each
  // grip point as it reaches it (hold, with the displacement and speed at its time).
  std::vector<GripPoint> in_storage_order() const;
  void hold(const GripPoint& p, double u, double v, Fields& fields) const;
};

GripLoading build_grips(const Scene& scene, const Lattice& lattice);

// Strain-rate start: velocity varying linearly from -v to +v between the grips.
void set_strain_rate_start(const GripLoading& grips, const Lattice& lattice, Fields& fields);

}  // namespace orthopd
