#pragma once
// The material points of a scene: cell centres of the square lattice, holes removed,
// stored in column strips, row-major or Morton order (results do not depend on it).

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "orthopd/scene/scene.hpp"

namespace orthopd {

// column_strips: the plate cut into vertical strips of lattice columns, stored strip
// after strip, row-major inside each strip. Row-major order is one strip as wide as the
// plate.
enum class PointOrder { column_strips, row_major, morton };

// Site (i, j) lies at R (u0 + (i + 1/2) dx, v0 + (j + 1/2) dx), R the rotation by the
// lattice's angle about the plate's centre (docs/model.md section 18). On the axis-aligned
// lattice R is the identity, (u0, v0) the plate's lower left corner and every site of the
// nx x ny box lies in the plate; a turned lattice's box is the plate's bounding box in the
// lattice's frame, and only its sites inside the plate are points.
struct Lattice {
  double dx = 0;
  std::int32_t nx = 0, ny = 0;  // lattice sites along the lattice's axes (before the plate's outline and holes)
  double rotation_deg = 0;      // the lattice's angle from the plate's x axis
  double cos_r = 1, sin_r = 0;  // of the rotation
  double u0 = 0, v0 = 0;        // m, the box's lower left corner in the lattice's frame
  // Columns per strip when points are stored row by row inside vertical strips (nx for
  // row-major order); 0 for Morton order.
  std::int32_t strip_width = 0;
  std::vector<std::int32_t> ix, iy;  // lattice coordinates of each stored point
  std::vector<double> x, y;          // reference positions, m
  // Stored index of every lattice site, -1 where a hole removed it.
  std::vector<std::int32_t> index_of_site;
  // Stored indices sorted by lattice site (row-major): global sums run in this order, so
  // they do not depend on the storage order.
  std::vector<std::int32_t> canonical;

  std::size_t size() const { return x.size(); }
  bool turned() const { return rotation_deg != 0; }
  // A plate position in the lattice's frame (R^T p); the identity, to the bit, when not turned.
  Vec2 to_frame(const Vec2& p) const { return {cos_r * p[0] + sin_r * p[1], cos_r * p[1] - sin_r * p[0]}; }
  // A lattice-frame position in the plate (R q); the identity, to the bit, when not turned.
  Vec2 to_plate(const Vec2& q) const { return {cos_r * q[0] - sin_r * q[1], sin_r * q[0] + cos_r * q[1]}; }
  // The site whose dx cell holds the plate position p (it may be outside the box: test with find).
  std::array<std::int32_t, 2> cell_of(const Vec2& p) const {
    const Vec2 q = to_frame(p);
    return {std::int32_t(std::floor((q[0] - u0) / dx)), std::int32_t(std::floor((q[1] - v0) / dx))};
  }
  std::int32_t site(std::int32_t i, std::int32_t j) const { return j * nx + i; }
  // The strip of lattice column i (strip_width > 0).
  std::int32_t strip(std::int32_t i) const { return i / strip_width; }
  // Stored index of lattice site (i, j), or -1 when outside the plate or in a hole.
  std::int32_t find(std::int32_t i, std::int32_t j) const {
    if (i < 0 || j < 0 || i >= nx || j >= ny) return -1;
    return index_of_site[site(i, j)];
  }
};

// True when the point p lies inside the hole (strictly: |p - c|^2 < r^2).
bool inside(const Hole& hole, const Vec2& p);

// Column strips by default: rows inside a strip put the 8 neighbours of a tile along most
// offsets at consecutive indices (one vector load instead of a gather), and a strip is
// as wide as the kernel's cache budget allows (forces.hpp: per_point_strip_columns): the
// displacements of a horizon's rows, one strip (row-major order) on any plate up to
// about 4,680 columns. Row-major and Morton order are kept for comparison: the benchmarks (bench/,
// docs/performance.md) measure them, and results do not depend on the order.
constexpr PointOrder default_point_order = PointOrder::column_strips;

// "column strips" (row-major order being one strip) or "morton": what derived.json says.
inline const char* point_order_name(const Lattice& lattice) {
  return lattice.strip_width > 0 ? "column strips" : "morton";
}

// In column-strip order, the plate is cut into as few strips of at most max_strip_width
// columns as it takes, of equal width (a multiple of 8 where that stays within the
// maximum, so that tiles start at a strip's edge); one strip when the plate is no wider.
// The model takes the maximum from the kernel's cache budget (forces.hpp); 0 sets
// no maximum.
Lattice build_lattice(const Scene& scene, PointOrder order = default_point_order, std::int32_t max_strip_width = 0);

}  // namespace orthopd
