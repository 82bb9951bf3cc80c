#pragma once
// The material points of a scene: cell centres of the square lattice, holes removed,
// stored in row-major or Morton order (results do not depend on it).

#include <cstdint>
#include <vector>

#include "orthopd/scene.hpp"

namespace orthopd {

enum class PointOrder { morton, row_major };

struct Lattice {
  double dx = 0;
  std::int32_t nx = 0, ny = 0;       // lattice sites along x and y (before holes)
  std::vector<std::int32_t> ix, iy;  // lattice coordinates of each stored point
  std::vector<double> x, y;          // reference positions, m
  // Stored index of every lattice site, -1 where a hole removed it.
  std::vector<std::int32_t> index_of_site;
  // Stored indices sorted by lattice site (row-major): global sums run in this order, so
  // they do not depend on the storage order.
  std::vector<std::int32_t> canonical;

  std::size_t size() const { return x.size(); }
  std::int32_t site(std::int32_t i, std::int32_t j) const { return j * nx + i; }
  // Stored index of lattice site (i, j), or -1 when outside the plate or in a hole.
  std::int32_t find(std::int32_t i, std::int32_t j) const {
    if (i < 0 || j < 0 || i >= nx || j >= ny) return -1;
    return index_of_site[site(i, j)];
  }
};

// True when the point p lies inside the hole (strictly: |p - c|^2 < r^2).
bool inside(const Hole& hole, const Vec2& p);

// Row-major by default: it puts the 8 neighbours of a tile along most offsets at
// consecutive indices (one vector load instead of a gather) and every backward neighbour
// before its point, which the pair kernel needs. Morton order is kept for comparison: the
// benchmarks (bench/, README "Speed") measure both, and results do not depend on it.
constexpr PointOrder default_point_order = PointOrder::row_major;

Lattice build_lattice(const Scene& scene, PointOrder order = default_point_order);

}  // namespace orthopd
