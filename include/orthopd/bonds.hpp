#pragma once
// The bonds of a scene as flat structure-of-arrays, rows in the lattice's (Morton) point
// order with per-point offsets: the bonds of point i are offset[i] .. offset[i+1]-1, each
// pair stored once from each end, so a point's force is a sum over its own row and no two
// threads ever write the same value. Within a row bonds follow the stencil order, so a
// point sums its forces in the same order whatever the storage order of the points.
//
// A bond holds only its topology (neighbour, stencil offset, intact flag); the constants
// of its offset are in BondLaw. A per-bond critical stretch exists only in scenes with
// Weibull heterogeneity.

#include <cstdint>
#include <vector>

#include "orthopd/lattice.hpp"
#include "orthopd/law.hpp"
#include "orthopd/scene.hpp"
#include "orthopd/stencil.hpp"

namespace orthopd {

struct Bonds {
  std::vector<std::uint32_t> offset;    // size points + 1
  std::vector<std::int32_t> neighbor;   // j, stored index
  std::vector<std::uint16_t> stencil;   // offset index into Stencil / BondLaw
  std::vector<std::uint8_t> intact;     // mu: 1 intact, 0 broken (forever)
  std::vector<double> crit_stretch;     // per bond; empty unless the scene is heterogeneous
  std::size_t cut_by_cracks = 0;        // bonds (pairs) broken at t = 0 by pre-existing cracks

  std::size_t points() const { return offset.empty() ? 0 : offset.size() - 1; }
  std::size_t directed() const { return neighbor.size(); }
  std::size_t pairs() const { return neighbor.size() / 2; }
  std::size_t bytes() const;
};

// Builds the rows, cuts the bonds that cross a pre-existing crack, and draws the
// per-bond critical stretch when the scene has Weibull heterogeneity.
Bonds build_bonds(const Scene& scene, const Lattice& lattice, const Stencil& stencil,
                  const BondLaw& law);

// Number of broken pairs.
std::size_t broken_pairs(const Bonds& bonds);

}  // namespace orthopd
