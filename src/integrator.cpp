#include "orthopd/integrator.hpp"

#include <chrono>
#include <cmath>

#include "orthopd/denormals.hpp"
#include "orthopd/energy.hpp"
#include "orthopd/forces.hpp"

namespace orthopd {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Returns false when a velocity became NaN or Inf: checked here, where the values are in
// registers anyway, so a failing run stops at the step it fails.
// The kick is v += (dt / 2 rho) f: one multiplication, since a division costs as much as
// the rest of the loop.
bool half_kick(Fields& f, double dt, double rho) {
  const std::int64_t n = static_cast<std::int64_t>(f.size());
  const double kick = 0.5 * dt / rho;
  bool finite = true;
#pragma omp parallel for schedule(static) reduction(&& : finite)
  for (std::int64_t i = 0; i < n; ++i) {
    f.vx[i] += kick * f.fx[i];
    f.vy[i] += kick * f.fy[i];
    finite = finite && std::isfinite(f.vx[i] + f.vy[i]);
  }
  return finite;
}

void half_kick_and_drift(Fields& f, double dt, double rho) {
  const std::int64_t n = static_cast<std::int64_t>(f.size());
  const double kick = 0.5 * dt / rho;
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    f.vx[i] += kick * f.fx[i];
    f.vy[i] += kick * f.fy[i];
    f.ux[i] += dt * f.vx[i];
    f.uy[i] += dt * f.vy[i];
  }
}
}  // namespace

VelocityVerlet::VelocityVerlet(Model& model, Fields& fields, bool track_energy) : model_(model), f_(fields) {
  flush_subnormals_to_zero();
  if (track_energy) point_energy_.resize(f_.size());
  model_.grips.apply(0.0, f_);
  forces(track_energy);
  update_grip_power();
}

std::int64_t VelocityVerlet::forces(bool with_energy) {
  double* energy = with_energy && !point_energy_.empty() ? point_energy_.data() : nullptr;
  const std::int64_t broke = compute_forces(model_.kernel, model_.stencil, model_.law, model_.bonds, f_, energy);
  if (energy) strain_energy_ = canonical_sum(model_.lattice, point_energy_);
  return broke;
}

std::int64_t VelocityVerlet::step(bool with_energy) {
  const double dt = model_.dt, rho = model_.scene.material.rho;
  ++step_;
  const double t = time();
  auto t0 = Clock::now();
  half_kick_and_drift(f_, dt, rho);
  model_.grips.apply(t, f_);
  integration_seconds += seconds_since(t0);

  t0 = Clock::now();
  const std::int64_t broke = forces(with_energy);
  force_seconds += seconds_since(t0);

  t0 = Clock::now();
  finite_ = half_kick(f_, dt, rho);
  model_.grips.apply(t, f_);
  const double previous_power = grip_power_;
  update_grip_power();
  grip_work_ += 0.5 * dt * (previous_power + grip_power_);  // trapezoid rule
  integration_seconds += seconds_since(t0);
  return broke;
}

void VelocityVerlet::update_grip_power() {
  // Grip points follow their path, so the grip supplies what the bonds do not:
  // m a_grip - F_internal on each of its points.
  const GripLoading& g = model_.grips;
  const double t = time();
  const std::vector<double>& fa = g.axis == 0 ? f_.fx : f_.fy;
  const double volume = model_.law.volume, mass = model_.scene.material.rho * volume;
  const double accel = g.acceleration(t);
  double positive = 0, negative = 0;  // external force on each grip along +axis
  for (std::int32_t i : g.positive) positive += mass * accel - fa[i] * volume;
  for (std::int32_t i : g.negative) negative += -mass * accel - fa[i] * volume;
  grip_force_ = positive;
  grip_power_ = g.speed(t) * (positive - negative);
}

}  // namespace orthopd
