#pragma once
// The opening of a velocity Verlet step (paper Eq. 26, 28) for one point, or for a batch
// of points in a vector kernel: the half kick v += (dt / 2 rho) f and the drift
// u += dt v, with, after a step whose closing half kick was left pending, that kick
// first. The integrator's loops (integrator.cpp) and the per-point force kernel, which
// can open a step in its own pass over the points (StepOpening), both call these, so
// either way a point gets the same bits.

#include <cstdint>
#include <vector>

#include "orthopd/discretization/loading.hpp"
#include "orthopd/law/law.hpp"

namespace orthopd {

template <class T>
inline void kick_and_drift(T& vx, T& vy, T& ux, T& uy, const T& fx, const T& fy, const T& kick, const T& dt) {
  vx = vx + kick * fx;
  vy = vy + kick * fy;
  ux = ux + dt * vx;
  uy = uy + dt * vy;
}

// The pending closing half kick, then the opening kick and drift. Returns 0 when the
// closed velocity is finite and NaN otherwise (v * 0), and then leaves u as it is, so the
// displacements still show where a failure started.
template <class T>
inline T kick_kick_drift(T& vx, T& vy, T& ux, T& uy, const T& fx, const T& fy, const T& kick, const T& dt) {
  const T closed_x = vx + kick * fx, closed_y = vy + kick * fy;
  const T zero_if_finite = closed_x * T(0.0) + closed_y * T(0.0);
  vx = closed_x + kick * fx;
  vy = closed_y + kick * fy;
  const auto finite = zero_if_finite == T(0.0);
  ux = ux + LaneSelect<T>::select(finite, dt * vx, T(0.0));
  uy = uy + LaneSelect<T>::select(finite, dt * vy, T(0.0));
  return zero_if_finite;
}

// A step's opening done by the force pass itself (compute_forces, forces.hpp):
// each point is kicked, moved and, if it is a grip point, prescribed just before the
// first bond that reads it, so a step makes one pass over the points instead of two.
// Per point, the same operations as the integrator's own loops, so the same bits.
struct StepOpening {
  double kick = 0;  // dt / (2 rho)
  double dt = 0;
  // Also the last step's closing half kick (v += 2 kicks, as kick, kick, drift), and a
  // point whose closed velocity is not finite is not moved; not_finite then turns NaN.
  bool closes_last_step = false;
  std::int64_t reach = 0;                               // the largest |j - i| of any slot (bond_reach)
  const GripLoading* grips = nullptr;                   // required, as are its points
  const std::vector<GripPoint>* grip_points = nullptr;  // in storage order
  double grip_u = 0, grip_v = 0;                        // at the step's new time
  double not_finite = 0;                                // out: 0 when every closed velocity is finite
};

}  // namespace orthopd
