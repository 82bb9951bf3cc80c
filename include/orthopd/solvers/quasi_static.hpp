#pragma once
// The quasi-static solver (paper section 5.1, docs/model.md section 14): a cantilever with
// one end clamped and a transverse load on the other, raised in equal increments, each
// solved to equilibrium with the same force evaluation as the dynamic runs (forces.hpp).
//
//   clamp     the points within delta of the clamped end: displacement held at zero
//   load      F (N, along -y) on the last lattice column of the other end, spread equally
//             as a body force b = -F / (n V) on its n points
//   converged |r|_2 <= tolerance * F, r_i = V (f_i + b_i) the residual force (N) of every
//             free point: the stated criterion, checked with a fresh force evaluation
//   deflection of the midpoint of the free end: the mean -u_y of the middle point of the
//             last column (the two middle points when the column has an even count)
//
// Two solvers (scene key quasi_static.solver):
//   dynamic-relaxation  adaptive dynamic relaxation (Kilic and Madenci 2010): fictitious
//                       masses from a Gershgorin bound of the stiffness, unit time step,
//                       damping from Rayleigh's quotient of the local diagonal stiffness
//   conjugate-gradient  Newton steps, each solved by conjugate gradients with a Jacobi
//                       preconditioner; the stiffness times a vector is a finite
//                       difference of two force evaluations (no second bond loop)
// Both count force evaluations per increment, the measure of their cost. Sums over points
// run in canonical order: results do not depend on thread count or storage order.

#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/solvers/run.hpp"

namespace orthopd {

struct StaticSetup {
  std::vector<std::uint8_t> clamped;   // per point: 1 within delta of the clamped end
  std::vector<std::int32_t> loaded;    // the last column of the free end
  std::vector<std::int32_t> midpoint;  // one or two points of that column at mid-height
  double span = 0;                     // m, L of Eq. 30: the plate width
};

StaticSetup build_static_setup(const Model& model);

// Paper Eq. 30 for the scene's beam: F (L^3 / (3 E I) + L / (kappa G A)), kappa = 2/3,
// I = h H^3 / 12, A = h H, G = E / (2 (1 + nu)), nu = 1/3, E = material.E (E1). Metres,
// downward positive.
double timoshenko_deflection(const Scene& scene, double F);

struct Increment {
  double load = 0;        // N
  double deflection = 0;  // m, downward positive
  double eq30 = 0;        // m, Eq. 30 at this load
  double residual = 0;    // |r|_2 / F at convergence
  std::int64_t force_evaluations = 0;
  double wall_s = 0;
};

struct StaticResult {
  std::vector<Increment> increments;
  Fields fields;  // the state at the last converged load
  std::int64_t force_evaluations = 0;
  double wall_s = 0;  // whole run, including building the setup
};

// Solves for equilibrium under the end load F, starting from the displacement in fields;
// returns the force evaluations it took and writes |r|_2 / F to relative_residual. Throws
// NumericalError when it does not converge within quasi_static.max_iterations, goes
// non-finite, or breaks a bond (the solver is elastic: raise the critical stretch). When
// stop points at a nonzero value (the number of the signal that asked), it throws Stopped
// (errors.hpp) at its next iteration, fields left unconverged: the flag is read once per
// iteration of the dynamic relaxation, and of the Newton and conjugate-gradient loops.
std::int64_t solve_equilibrium(Model& model, const StaticSetup& setup, double F, Fields& fields,
                               double& relative_residual, const volatile std::sig_atomic_t* stop = nullptr);

// Relative residual |r|_2 / F of a state (a fresh force evaluation): the convergence test.
double relative_residual(Model& model, const StaticSetup& setup, double F, Fields& fields);

// Every increment, from the run folder's point of view:
//   scene.toml, derived.json      as for dynamic runs (derived values of the beam)
//   load_deflection.csv           one row per converged increment, beside Eq. 30
//   metrics.json                  written last; "complete": true only when every
//                                 increment converged
// options.stop (SIGINT, SIGTERM, SIGHUP) ends the run within one solver iteration: the increment
// being solved is dropped, the rows of the converged ones and a metrics.json with
// "complete": false, "status": "partial" and the reason are written, and it throws Stopped.
// There is no checkpoint (options.resume does not apply): a stopped run is run again.
StaticResult run_quasi_static(Model& model, const RunOptions& options);

std::string static_derived_json(const Model& model, const StaticSetup& setup);

}  // namespace orthopd
