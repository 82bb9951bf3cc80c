#include "orthopd/solvers/integrator.hpp"

#include <chrono>
#include <cmath>
#include <span>

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/kernels/denormals.hpp"
#include "orthopd/kernels/forces.hpp"
#include "orthopd/kernels/step_opening.hpp"
#include "orthopd/model/archive.hpp"
#include "orthopd/observers/energy.hpp"
#include "support/stopwatch.hpp"

namespace orthopd {

namespace {

// The loops run over the points [begin, n) this process computes (all, or a rank's).
// The kick is v += (dt / 2 rho) f: one multiplication, since a division costs as much as
// the rest of the loop. The loops take plain pointers so that they vectorise (the
// compiler cannot otherwise rule out that the field vectors overlap); each loop names its
// own __restrict pointers, since GCC does not carry restrict through a struct of them.

// Returns false when a velocity became NaN or Inf: checked here, where the values are in
// registers anyway, so a failing run stops at the step it fails. v * 0 is 0 for a finite
// v and NaN otherwise, so the check is a sum that vectorises.
bool half_kick(Fields& f, double dt, double rho, std::int64_t begin, std::int64_t n) {
  const double kick = 0.5 * dt / rho;
  double* __restrict vx = f.vx.data();
  double* __restrict vy = f.vy.data();
  const double* __restrict fx = f.fx.data();
  const double* __restrict fy = f.fy.data();
  double not_finite = 0.0;
#pragma omp parallel for simd schedule(static) reduction(+ : not_finite)
  for (std::int64_t i = begin; i < n; ++i) {
    vx[i] += kick * fx[i];
    vy[i] += kick * fy[i];
    not_finite += vx[i] * 0.0 + vy[i] * 0.0;
  }
  return not_finite == 0.0;
}

void open_step(Fields& f, double dt, double rho, std::int64_t begin, std::int64_t n) {
  const double kick = 0.5 * dt / rho;
  double* __restrict vx = f.vx.data();
  double* __restrict vy = f.vy.data();
  double* __restrict ux = f.ux.data();
  double* __restrict uy = f.uy.data();
  const double* __restrict fx = f.fx.data();
  const double* __restrict fy = f.fy.data();
#pragma omp parallel for simd schedule(static)
  for (std::int64_t i = begin; i < n; ++i) kick_and_drift(vx[i], vy[i], ux[i], uy[i], fx[i], fy[i], kick, dt);
}
// The closing half kick of the last step and the opening kick and drift of this one, in
// one pass: the same operations in the same order as half_kick then open_step.
// The grips' update between them is skipped: it sets only values of grip points that the
// grips set again after the drift. Returns false when the closed step's velocities are not
// finite, as half_kick does; such points are not moved (step_opening.hpp).
bool close_and_open_step(Fields& f, double dt, double rho, std::int64_t begin, std::int64_t n) {
  const double kick = 0.5 * dt / rho;
  double* __restrict vx = f.vx.data();
  double* __restrict vy = f.vy.data();
  double* __restrict ux = f.ux.data();
  double* __restrict uy = f.uy.data();
  const double* __restrict fx = f.fx.data();
  const double* __restrict fy = f.fy.data();
  double not_finite = 0.0;
  // The select in kick_kick_drift vectorises because this file is compiled with
  // -fno-trapping-math.
#pragma omp parallel for simd schedule(static) reduction(+ : not_finite)
  for (std::int64_t i = begin; i < n; ++i) {
    not_finite += kick_kick_drift(vx[i], vy[i], ux[i], uy[i], fx[i], fy[i], kick, dt);
  }
  return not_finite == 0.0;
}
}  // namespace

VelocityVerlet::VelocityVerlet(Model& model, Fields& fields, bool track_energy) : model_(model), f_(fields) {
  flush_subnormals_to_zero();
  steps_opened_in_force_pass_ = steps_opened_in_force_pass(model_.kernel, model_.domain.distributed());
  if (steps_opened_in_force_pass_) {
    opening_reach_ = bond_reach(model_.bonds);
    grip_points_ = model_.grips.in_storage_order();
  }
  if (track_energy) point_energy_.resize(f_.size());
  model_.grips.apply(0.0, f_);
  forces(track_energy);
  update_grip_power();
}

std::int64_t VelocityVerlet::forces(bool with_energy, StepOpening* opening) {
  double* energy = with_energy && !point_energy_.empty() ? point_energy_.data() : nullptr;
  const Decomposition& d = model_.domain;
  std::int64_t broke =
      compute_forces(model_.kernel, model_.stencil, model_.law, model_.bonds, f_, energy, d.tiles, opening);
  // Each pair broke on the rank of its forward end, and each rank's points hold their own
  // strain energy: integer and exact sums over the ranks.
  ExactSum strain;
  if (energy)
    strain = exact_sum(std::span<const double>(point_energy_).subspan(d.point_begin, d.point_end - d.point_begin));
  if (d.distributed()) {
    const auto t0 = Clock::now();
    const Communicator& world = Communicator::world();
    world.sum(&broke, 1);
    if (energy) world.sum(&strain, 1);
    communication_seconds += seconds_since(t0);
  }
  if (energy) state_.strain_energy = strain.value();
  return broke;
}

bool VelocityVerlet::all_finite(bool finite_here) {
  if (!model_.domain.distributed()) return finite_here;
  const auto t0 = Clock::now();
  const bool all = !Communicator::world().any(!finite_here);
  communication_seconds += seconds_since(t0);
  return all;
}

std::int64_t VelocityVerlet::step(bool with_energy, bool observed) {
  const double force_before = force_seconds;
  const std::int64_t broke = open_and_force(with_energy);
  if (with_energy) {
    energy_force_seconds += force_seconds - force_before;
    ++energy_steps;
  }
  if (!state_.finite) return 0;
  close_step(observed);
  return broke;
}

std::int64_t VelocityVerlet::open_and_force(bool with_energy) {
  const double dt = model_.dt, rho = model_.scene.material.rho;
  const auto t0 = Clock::now();
  std::int64_t broke = 0;
  if (steps_opened_in_force_pass_) {
    // The opening in the force pass: its time is the force phase's. A non-finite closed
    // velocity fails the pending step, as below, but this pass's forces and breaks are
    // done by then (the run stops at that step all the same).
    const GripLoading& grips = model_.grips;
    const double t_new = double(state_.step + 1) * dt;
    StepOpening opening{
        0.5 * dt / rho,    dt, kick_pending_, opening_reach_, &grips, &grip_points_, grips.displacement(t_new),
        grips.speed(t_new)};
    broke = forces(with_energy, &opening);
    force_seconds += seconds_since(t0);
    if (kick_pending_) {
      kick_pending_ = false;
      state_.finite = all_finite(opening.not_finite == 0.0);
      if (!state_.finite) return 0;
    }
    ++state_.step;
    return broke;
  }
  return open_and_compute_forces(with_energy);
}

std::int64_t VelocityVerlet::open_and_compute_forces(bool with_energy) {
  const double dt = model_.dt, rho = model_.scene.material.rho;
  auto t0 = Clock::now();
  const Decomposition& d = model_.domain;
  const std::int64_t begin = std::int64_t(d.point_begin), end = std::int64_t(d.point_end);
  if (kick_pending_) {
    kick_pending_ = false;
    state_.finite = all_finite(close_and_open_step(f_, dt, rho, begin, end));
    if (!state_.finite) {
      integration_seconds += seconds_since(t0);
      return 0;
    }
  } else {
    open_step(f_, dt, rho, begin, end);
  }
  ++state_.step;
  const double t = time();
  model_.grips.apply(t, f_);
  integration_seconds += seconds_since(t0);
  if (d.distributed()) {
    // The ghosts' displacements, for this rank's bonds that reach other ranks' points.
    t0 = Clock::now();
    Communicator::world().exchange(d, {f_.ux.data(), f_.uy.data()});
    const double s = seconds_since(t0);
    communication_seconds += s;
    halo_seconds += s;
  }

  t0 = Clock::now();
  const double communication_before = communication_seconds;
  const std::int64_t broke = forces(with_energy);
  force_seconds += seconds_since(t0) - (communication_seconds - communication_before);
  return broke;
}

void VelocityVerlet::close_step(bool observed) {
  const double dt = model_.dt, rho = model_.scene.material.rho;
  const Decomposition& d = model_.domain;
  const std::int64_t begin = std::int64_t(d.point_begin), end = std::int64_t(d.point_end);
  const double t = time();
  const auto t0 = Clock::now();
  if (observed) {
    state_.finite = all_finite(half_kick(f_, dt, rho, begin, end));
    model_.grips.apply(t, f_);
    closing_kick_seconds += seconds_since(t0);
  } else {
    kick_pending_ = true;
  }
  const double previous_power = state_.grip_power;
  update_grip_power();
  state_.grip_work += 0.5 * dt * (previous_power + state_.grip_power);  // trapezoid rule
  integration_seconds += seconds_since(t0);
}

bool VelocityVerlet::complete_step() {
  if (kick_pending_) {
    const auto t0 = Clock::now();
    kick_pending_ = false;
    const Decomposition& d = model_.domain;
    state_.finite = all_finite(
        half_kick(f_, model_.dt, model_.scene.material.rho, std::int64_t(d.point_begin), std::int64_t(d.point_end)));
    model_.grips.apply(time(), f_);
    integration_seconds += seconds_since(t0);
  }
  return state_.finite;
}

void VelocityVerlet::update_grip_power() {
  // Grip points follow their path, so the grip supplies what the bonds do not:
  // m a_grip - F_internal on each of its points.
  const GripLoading& g = model_.grips;
  const double t = time();
  const FieldArray& fa = g.axis == 0 ? f_.fx : f_.fy;
  const double volume = model_.law.volume, mass = model_.scene.material.rho * volume;
  const double accel = g.acceleration(t);
  // The external force on each grip along +axis: exact sums over each rank's own grip
  // points, the same on any number of ranks.
  const Decomposition& d = model_.domain;
  ExactSum sums[2];  // positive, negative grip
  for (std::int32_t i : g.positive)
    if (d.owns(std::size_t(i))) sums[0].add(mass * accel - fa[i] * volume);
  for (std::int32_t i : g.negative)
    if (d.owns(std::size_t(i))) sums[1].add(-mass * accel - fa[i] * volume);
  if (d.distributed()) {
    const auto t0 = Clock::now();
    Communicator::world().sum(sums, 2);
    communication_seconds += seconds_since(t0);
  }
  const double positive = sums[0].value(), negative = sums[1].value();
  state_.grip_force = positive;
  state_.grip_power = g.speed(t) * (positive - negative);
}

void VelocityVerlet::State::visit(Archive& a) {
  a.field("step", step);
  a.field("strain_energy", strain_energy);
  a.field("grip_force", grip_force);
  a.field("grip_power", grip_power);
  a.field("grip_work", grip_work);
  a.field("finite", finite);
}

}  // namespace orthopd
