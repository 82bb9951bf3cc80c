#pragma once
// Everything a scene builds before its first step: points, stencil, law, bonds, grips,
// the stable time step, and the point sets the metrics look at.

#include <cstdint>
#include <vector>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/discretization/decomposition.hpp"
#include "orthopd/discretization/lattice.hpp"
#include "orthopd/discretization/loading.hpp"
#include "orthopd/kernels/forces.hpp"
#include "orthopd/kernels/simd_isa.hpp"
#include "orthopd/law/law.hpp"
#include "orthopd/law/stencil.hpp"
#include "orthopd/scene/scene.hpp"
#include "orthopd/support/setup_progress.hpp"

namespace orthopd {

struct Model {
  Scene scene;
  Lattice lattice;
  Stencil stencil;
  BondLaw law;
  Bonds bonds;
  GripLoading grips;
  KernelOptions kernel;
  double dt_crit = 0;                   // s, paper Eq. 29, minimum over all points
  double dt = 0;                        // s, the step the run uses
  std::int64_t steps = 0;               // number of steps to reach time.end
  std::int64_t sample_every = 0;        // steps between metric samples
  std::vector<std::uint8_t> near_flaw;  // within delta of a hole or crack
  std::vector<std::uint8_t> near_edge;  // within delta of an outer edge
  std::vector<double> damage_norm;      // sum_j w_ij V_j over the full family, per point
  // Which points this process computes: all of them, unless the run is spread over MPI
  // ranks (communicator.hpp).
  Decomposition domain;

  // Memory held by the points' arrays, the fields and the bonds (derived.json "memory_bytes",
  // and the bytes per bond of the benchmarks); not the run's peak.
  std::size_t bytes() const;
  // The peak resident memory of `orthopd run` on this model (bytes), writing a checkpoint
  // included: the process's base, the model, every array the run adds, and the largest of
  // those that come and go (derived.json "peak_memory_bytes_estimate"; within 10 % of the
  // measured peak on plates of millions of points, tests/physics/test_memory.cpp).
  std::size_t peak_bytes() const;
};

// The same peak before the lattice exists, for a plate of `sites` lattice sites with
// `family` bond slots each, every site taken as a point (holes only take memory away).
double estimated_peak_bytes(const Scene& scene, double sites, std::size_t family);

// What the peak grows by per lattice site (bytes).
double estimated_bytes_per_point(const Scene& scene, std::size_t family);

// Builds the model; a quasi-static scene gets only points, stencil, law, bonds and the
// kernel options (quasi_static.hpp does the rest). Throws InputError when dt exceeds dt_crit
// (unless the scene allows it) or the metrics interval is not a whole number of steps, and,
// before allocating anything for it, when the run's peak (estimated_peak_bytes) would need
// more memory than the machine has (the estimate and the memory in the message) or the
// lattice more than 2^31 - 1 points.
// The force kernel build is the widest this CPU runs unless one is named (all builds
// give the same bits), and so do all storage orders and strip widths (lattice.hpp): the
// strips are at most max_strip_width columns wide, or, with 0, as wide as the kernel's
// cache budget allows (per_point_strip_columns, forces.hpp). The domain is this process's share
// of the run's ranks (Communicator::world()). The cracks and holes are binned on a grid
// (flaw_grid.hpp), so the build's time grows with the points, not with points x flaws.
// With `progress`, it reports its phases there (setup_progress.hpp: a bar on a terminal).
Model build_model(const Scene& scene, PointOrder order = default_point_order, Isa isa = best_isa(),
                  std::int32_t max_strip_width = 0, SetupProgress* progress = nullptr);

}  // namespace orthopd
