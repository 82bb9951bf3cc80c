#pragma once
// The force kernel: for every point, the sum over its bonds of the bond law (law.hpp),
// breaking every intact bond whose stretch exceeds its critical stretch on the way.
//
// One definition of the arithmetic, several builds of it: the scalar reference loop
// (src/forces.cpp) and vector variants for SSE2, AVX2 and AVX-512 (src/simd_forces.hpp)
// that take the k-th bonds of 8 points at once. All of them give the same bits.

#include <cstdint>
#include <optional>

#include "orthopd/bonds.hpp"
#include "orthopd/decomposition.hpp"
#include "orthopd/fields.hpp"
#include "orthopd/law.hpp"
#include "orthopd/simd_isa.hpp"
#include "orthopd/stencil.hpp"
#include "orthopd/step_opening.hpp"

namespace orthopd {

// What a scene needs from the kernel, chosen once per run: a scene that does not need a
// feature runs no branch and reads no array for it. Fibers need no option: they are
// constants of their stencil offsets.
struct KernelOptions {
  bool contact = false;           // short-range repulsive force
  bool per_bond_stretch = false;  // Weibull critical stretch per bond
  Isa isa = Isa::scalar;          // which build of the kernel runs
  // Vector builds: compute each pair once (BondLayout::pairs), else each bond from both
  // ends (per point). Same bits.
  bool pairs = false;
};

// How the vector builds visit the bonds. Per point (the default): each bond from both of
// its ends, in any storage order; it is faster than pairs on the paper's plate and at
// every size the benchmarks measure (docs/performance.md). Pairs: each pair once, at
// its forward end, into a ring of the last rows' pair terms; it needs every backward
// neighbour stored before its point (column strips or row-major order, not Morton).
enum class BondLayout { per_point, pairs };
constexpr BondLayout default_bond_layout = BondLayout::per_point;

// The options of a run with these bonds. The pair layout runs only in a storage order
// with every backward neighbour before its point (Bonds::backward_reach >= 0); in Morton
// order it throws std::invalid_argument (build_model refuses it first, with its reason).
KernelOptions kernel_options_for(const Bonds& bonds, bool contact_enabled, Isa isa, BondLayout layout);

// "reference" (the scalar build), "pairs" or "per-point": what derived.json and the run log say.
const char* bond_layout_name(const KernelOptions& options);

// Which slots' intact bits a force computation keeps current. The pair layout decides a
// pair at its forward end and copies the result into the backward slot (its second pass);
// with forward_ends it skips that copy, and the backward slots whose pair it computed keep
// their bits from before until sync_backward_bits (every other layout, and a backward
// slot computed from its own end, keeps both). For the steps nothing reads the bits on.
enum class SlotBits { both_ends, forward_ends };

// Whether forward_ends can leave backward slots' bits behind: only in the pair layout of
// a vector build. Every other kernel decides each slot at its own end.
inline bool defers_backward_bits(const KernelOptions& options) {
  return options.pairs && options.isa != Isa::scalar;
}

// Whether compute_forces can do a step's opening: the per-point layout of a vector build,
// on all the points (one process). The pair layout and the scalar reference leave it to
// the integrator.
inline bool fuses_step_opening(const KernelOptions& options, bool distributed) {
  return options.isa != Isa::scalar && !options.pairs && !distributed;
}

// Writes f from u; returns the number of bonds (pairs) that broke in this call.
// With point_energy (one value per point), also writes the strain energy, J, of the pairs
// whose forward end the point is (half of c w V L s^2 V per intact pair, and the contact
// potential): each pair counted once, from the same stretches the forces use.
// With tiles, only those tiles' points (a rank's, decomposition.hpp): their forces, the
// bits of their slots, and the pairs whose forward end they are; every other point's
// values are left as they are, and only the displacements of their neighbours are read.
// With opening (fuses_step_opening, all tiles), the step's opening first, point by point.
std::int64_t compute_forces(const KernelOptions& options, const Stencil& stencil,
                            const BondLaw& law, Bonds& bonds, Fields& fields,
                            double* point_energy = nullptr, std::optional<TileRange> tiles = {},
                            SlotBits bits = SlotBits::both_ends, StepOpening* opening = nullptr);

// Sets the bit of every backward slot of the tiles' points whose neighbour is one of
// those points to its pair's, as the pair kernel's second pass does: after compute_forces
// with forward_ends, the bits both_ends would have given. A pair's ends agree wherever both
// are computed, so this changes nothing after both_ends.
void sync_backward_bits(const Stencil& stencil, Bonds& bonds, std::optional<TileRange> tiles = {});

// Scratch memory the kernel holds per thread (the pair layout's ring of pair terms).
std::size_t kernel_scratch_bytes(const KernelOptions& options, const Bonds& bonds);

// The widest column strip (lattice.hpp) whose pair ring, a horizon's rows of the strip,
// takes at most half the L2 cache, leaving the other half to the points and bonds the
// kernel streams through (bench_kernels, StripWidth). A multiple of 8.
std::int32_t pair_strip_columns(const Stencil& stencil);

// The widest column strip whose displacements over a horizon's rows either side of a
// point (what the per-point kernel gathers) take at most half the L2 cache: 4,680 columns
// at 3.015 dx with 1 MiB, so one strip (row-major order) on any plate up to 22 million
// points. A multiple of 8.
std::int32_t per_point_strip_columns(const Stencil& stencil);

// The strip width of the layout's cache budget: one of the two above.
std::int32_t strip_columns_for(BondLayout layout, const Stencil& stencil);

// Local damage (damage.hpp) with the given kernel build.
void compute_damage(Isa isa, const Bonds& bonds, const BondLaw& law,
                    const std::vector<double>& damage_norm, std::vector<double>& phi);

}  // namespace orthopd
