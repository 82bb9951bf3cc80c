#pragma once
// The force kernel: for every point, the sum over its bonds of the bond law (law.hpp),
// breaking every intact bond whose stretch exceeds its critical stretch on the way.
//
// One definition of the arithmetic, several builds of it: the scalar reference loop
// (src/kernels/forces.cpp) and vector variants for SSE2, AVX2 and AVX-512 (src/kernels/simd_forces.hpp)
// that take the k-th bonds of 8 points at once. All of them give the same bits.

#include <cstdint>
#include <optional>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/discretization/decomposition.hpp"
#include "orthopd/discretization/fields.hpp"
#include "orthopd/kernels/simd_isa.hpp"
#include "orthopd/kernels/step_opening.hpp"
#include "orthopd/law/law.hpp"
#include "orthopd/law/stencil.hpp"

namespace orthopd {

// What a scene needs from the kernel, chosen once per run: a scene that does not need a
// feature runs no branch and reads no array for it. Fibers need no option: they are
// constants of their stencil offsets.
struct KernelOptions {
  bool contact = false;             // short-range repulsive force
  bool per_bond_stretch = false;    // Weibull critical stretch per bond
  bool per_bond_stiffness = false;  // surface correction: a stiffness factor per bond
  bool single_bonds = false;        // numerics.precision = "mixed": each bond in single precision
  Isa isa = Isa::scalar;            // which build of the kernel runs
};

// The options of a run with these bonds. The vector builds visit each bond from both of
// its ends, each point summing its own slots, in any storage order.
KernelOptions kernel_options_for(const Bonds& bonds, bool contact_enabled, Isa isa,
                                 Precision precision = Precision::double_precision);

// "reference" (the scalar build) or "per-point" (a vector build): what derived.json and
// the run log say.
const char* bond_layout_name(const KernelOptions& options);

// Whether compute_forces does each step's opening in its force pass: a vector build, on
// all the points (one process). The scalar reference leaves it to the integrator.
inline bool steps_opened_in_force_pass(const KernelOptions& options, bool distributed) {
  return options.isa != Isa::scalar && !distributed;
}

// Writes f from u; returns the number of bonds (pairs) that broke in this call.
// With single_bonds, the bonds read u rounded to single precision (Fields::ux_single,
// written here, or by the opening as it moves the points), a point sums their forces in
// single precision and their energies in double (law_single.hpp, docs/model.md section 19);
// the bits are again the same in every build.
// With point_energy (one value per point), also writes the strain energy, J, of the pairs
// whose forward end the point is (half of c w V L s^2 V per intact pair, and the contact
// potential): each pair counted once, from the same stretches the forces use.
// With tiles, only those tiles' points (a rank's, decomposition.hpp): their forces, the
// bits of their slots, and the pairs whose forward end they are; every other point's
// values are left as they are, and only the displacements of their neighbours are read.
// With opening (steps_opened_in_force_pass, all tiles), the step's opening first, point
// by point.
std::int64_t compute_forces(const KernelOptions& options, const Stencil& stencil, const BondLaw& law, Bonds& bonds,
                            Fields& fields, double* point_energy = nullptr, std::optional<TileRange> tiles = {},
                            StepOpening* opening = nullptr);

// The widest column strip (lattice.hpp) whose displacements over a horizon's rows either
// side of a point (what the vector kernels gather) take at most half the L2 cache: 4,680
// columns at 3.015 dx with 1 MiB, so one strip (row-major order) on any plate up to 22
// million points. A multiple of 8.
std::int32_t per_point_strip_columns(const Stencil& stencil);

// Local damage (damage.hpp) with the given kernel build, of the points of the tiles given
// (a rank's own), or of every point; phi holds a value per stored point.
void compute_damage(Isa isa, const Bonds& bonds, const BondLaw& law, const std::vector<double>& damage_norm,
                    std::vector<double>& phi, std::optional<TileRange> tiles = {});

}  // namespace orthopd
