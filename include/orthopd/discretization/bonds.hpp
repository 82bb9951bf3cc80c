#pragma once
// The bonds of a scene as flat structure-of-arrays in tiles of 8 points.
//
// Points are stored in the lattice's order (lattice.hpp) and grouped in tiles of
// `Bonds::tile` consecutive points. Every point has one slot per stencil offset; a tile
// stores its slots offset-major, so the k-th bonds of the 8 points of a tile are
// contiguous:
//
//   slot(i, k) = (tile(i) * family + k) * 8 + lane(i)
//
// A vector kernel loads the k-th bond of 8 points at once and multiplies them by the
// k-th offset's constants (one broadcast each: the bond law is per offset, law.hpp),
// and each point still sums its bonds in stencil order, whatever the storage order of
// the points, the instruction set or the thread count. Each pair is stored from both
// ends, so a point's force is a sum over its own slots and no two threads write the
// same value.
//
// A slot holds its neighbour's stored index (4 B); an offset that leads out of the
// plate or into a hole holds the point itself, which is never a bond (a kernel can
// gather through it and gets zero stretch). The intact flags are bits: one byte per
// (tile, offset), bit = lane. Bonds cut by a pre-existing crack exist and are broken.
// A per-bond critical stretch exists only in scenes with Weibull heterogeneity, stored as the
// threshold the kernels test, (1 + s0)^2 (law.hpp: breaks). A per-bond stiffness factor exists
// only in scenes with a surface correction.

#include <cstdint>
#include <vector>

#include "orthopd/discretization/lattice.hpp"
#include "orthopd/law/law.hpp"
#include "orthopd/law/stencil.hpp"
#include "orthopd/scene/scene.hpp"
#include "orthopd/support/aligned_vector.hpp"

namespace orthopd {

struct Bonds {
  static constexpr std::size_t tile = 8;  // points per tile: 8 doubles, one AVX-512 vector

  std::size_t points = 0;                // stored points
  std::size_t family = 0;                // slots per point (stencil offsets)
  std::size_t tiles = 0;                 // ceil(points / tile); lanes past the last point are empty slots
  std::size_t pair_count = 0;            // bonds, each pair once
  std::size_t cut_by_cracks = 0;         // pairs broken at t = 0 by pre-existing cracks
  AlignedVector<std::int32_t> neighbor;  // per slot: j, or the point itself (no bond)
  std::vector<std::uint8_t> intact;      // per (tile, offset): bit lane set while intact
  // Per (tile, offset): j when the 8 neighbours are consecutive stored points (j, j+1, ...,
  // j+7), so a kernel loads them as one vector and never reads their slots; else -1 (the
  // kernel gathers them one by one). Row-major storage makes most of them runs, Morton
  // order few.
  std::vector<std::int32_t> run_start;
  AlignedVector<double> break_q;  // per slot: (1 + s0)^2; empty unless the scene is heterogeneous
  // Per slot: the factor on the bond's micromodulus (surface_correction.hpp); empty unless
  // the scene asks for a surface correction.
  AlignedVector<double> stiffness_scale;
  // The same two per-slot values in single precision, for the mixed-precision kernel
  // (law_single.hpp: (1 + s0)^2 - 1, and the factor); empty unless the scene asks for
  // numerics.precision = "mixed" and has them.
  AlignedVector<float> break_p_single;
  AlignedVector<float> stiffness_scale_single;

  std::size_t slot(std::size_t i, std::size_t k) const { return ((i / tile) * family + k) * tile + i % tile; }
  std::size_t flag_byte(std::size_t i, std::size_t k) const { return (i / tile) * family + k; }
  std::uint8_t flag_bit(std::size_t i) const { return std::uint8_t(1u << (i % tile)); }

  bool exists(std::size_t i, std::size_t k) const { return neighbor[slot(i, k)] != static_cast<std::int32_t>(i); }
  bool is_intact(std::size_t i, std::size_t k) const { return (intact[flag_byte(i, k)] & flag_bit(i)) != 0; }
  void set_intact(std::size_t i, std::size_t k, bool value) {
    std::uint8_t& byte = intact[flag_byte(i, k)];
    byte = value ? std::uint8_t(byte | flag_bit(i)) : std::uint8_t(byte & ~flag_bit(i));
  }

  // The factor on the micromodulus of the bond in slot (i, k): 1 without a surface correction.
  double stiffness_of(std::size_t i, std::size_t k) const {
    return stiffness_scale.empty() ? 1.0 : stiffness_scale[slot(i, k)];
  }

  // Calls f(k, j) for every bond of point i, in stencil order.
  template <class F>
  void for_each_bond(std::size_t i, F&& f) const {
    const std::size_t base = (i / tile) * family * tile + i % tile;
    for (std::size_t k = 0; k < family; ++k) {
      const std::int32_t j = neighbor[base + k * tile];
      if (j != static_cast<std::int32_t>(i)) f(k, j);
    }
  }

  std::size_t pairs() const { return pair_count; }
  std::size_t directed() const { return 2 * pair_count; }
  std::size_t bytes() const;
  double run_fraction() const;  // share of (tile, offset) neighbour sets that are runs
};

class SetupProgress;

// Builds the slots, cuts the bonds that cross a pre-existing crack (testing only the cracks
// near each point, flaw_grid.hpp: the same bonds as testing every crack), and draws the
// per-bond critical stretch when the scene has Weibull heterogeneity. Reports its phases
// to `progress` when given (setup_progress.hpp).
Bonds build_bonds(const Scene& scene, const Lattice& lattice, const Stencil& stencil, const BondLaw& law,
                  SetupProgress* progress = nullptr);

// Fills break_p_single and stiffness_scale_single from break_q and stiffness_scale (those the
// scene has), for the mixed-precision kernel.
void add_single_precision_slots(Bonds& bonds);

// Number of broken pairs (cut by cracks included).
std::size_t broken_pairs(const Bonds& bonds);

// The largest |j - i| over the bonds, broken ones too: how far in storage a point's
// force reaches (about a horizon's rows in row-major order, a strip or more otherwise).
std::int64_t bond_reach(const Bonds& bonds);

}  // namespace orthopd
