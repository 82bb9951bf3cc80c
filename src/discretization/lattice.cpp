#include "orthopd/discretization/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "orthopd/discretization/morton.hpp"
#include "orthopd/law/stencil.hpp"

namespace orthopd {

bool inside(const Hole& hole, const Vec2& p) {
  const double rx = p[0] - hole.center[0], ry = p[1] - hole.center[1];
  return rx * rx + ry * ry < hole.radius * hole.radius;
}

namespace {
std::int32_t strip_width_for(std::int32_t nx, std::int32_t max_width) {
  const std::int32_t strips = (nx + max_width - 1) / max_width;
  if (strips == 1) return nx;
  const std::int32_t width = (nx + strips - 1) / strips;
  const std::int32_t whole_tiles = (width + 7) / 8 * 8;
  return whole_tiles <= max_width ? whole_tiles : width;
}

// The sites of the lattice's rows (or columns) whose centres u0 + (i + 1/2) dx lie in
// [lo, hi], counted from the plate's corner at `corner`: the first index and the count.
// On the axis-aligned lattice [lo, hi] is the plate's side, so the first is 0 and the
// count its cells.
std::pair<std::int32_t, std::int32_t> sites_over(double lo, double hi, double corner, double dx) {
  const auto first = static_cast<std::int32_t>(std::ceil((lo - corner) / dx - 0.5));
  const auto last = static_cast<std::int32_t>(std::floor((hi - corner) / dx - 0.5));
  return {first, std::max(last - first + 1, 0)};
}

// The lattice's angle, its frame and its box: the plate's bounding box in that frame.
void place(Lattice& lat, const Scene& scene) {
  const double hw = 0.5 * scene.plate.width, hh = 0.5 * scene.plate.height;
  lat.dx = scene.lattice.dx;
  lat.rotation_deg = scene.lattice_rotation_deg();
  const auto [c, s] = cos_sin_of_turn(lat.rotation_deg);
  lat.cos_r = c;
  lat.sin_r = s;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const Vec2& corner : {Vec2{-hw, -hh}, Vec2{hw, -hh}, Vec2{-hw, hh}, Vec2{hw, hh}}) {
    const Vec2 q = lat.to_frame(corner);
    for (int d = 0; d < 2; ++d) {
      lo[d] = std::min(lo[d], q[d]);
      hi[d] = std::max(hi[d], q[d]);
    }
  }
  const auto [i0, nx] = sites_over(lo[0], hi[0], -hw, lat.dx);
  const auto [j0, ny] = sites_over(lo[1], hi[1], -hh, lat.dx);
  lat.nx = nx;
  lat.ny = ny;
  lat.u0 = -hw + i0 * lat.dx;
  lat.v0 = -hh + j0 * lat.dx;
}

}  // namespace

Lattice build_lattice(const Scene& scene, PointOrder order, std::int32_t max_strip_width) {
  Lattice lat;
  place(lat, scene);
  const double hw = 0.5 * scene.plate.width, hh = 0.5 * scene.plate.height;
  auto position = [&](std::int32_t i, std::int32_t j) {
    return lat.to_plate({lat.u0 + (i + 0.5) * lat.dx, lat.v0 + (j + 0.5) * lat.dx});
  };
  lat.strip_width =
      order == PointOrder::morton ? 0
      : order == PointOrder::row_major
          ? std::max(lat.nx, 1)
          : strip_width_for(std::max(lat.nx, 1), max_strip_width > 0 ? max_strip_width : std::max(lat.nx, 1));

  struct Site {
    std::int32_t i, j;
    std::uint64_t key;
  };
  std::vector<Site> kept;
  kept.reserve(static_cast<std::size_t>(lat.nx) * lat.ny);
  for (std::int32_t j = 0; j < lat.ny; ++j) {
    for (std::int32_t i = 0; i < lat.nx; ++i) {
      const Vec2 p = position(i, j);
      // Every site of the axis-aligned lattice's box is inside the plate.
      const bool outside = !(std::abs(p[0]) < hw && std::abs(p[1]) < hh);
      const bool removed =
          outside || std::any_of(scene.holes.begin(), scene.holes.end(), [&](const Hole& h) { return inside(h, p); });
      if (removed) continue;
      // Strip order: (strip, row, column), row-major order being a single strip.
      const std::uint64_t key =
          order == PointOrder::morton
              ? morton_code(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j))
              : (std::uint64_t(lat.strip(i)) * std::uint64_t(lat.ny) + std::uint64_t(j)) * std::uint64_t(lat.nx) +
                    std::uint64_t(i);
      kept.push_back({i, j, key});
    }
  }
  std::sort(kept.begin(), kept.end(), [](const Site& a, const Site& b) { return a.key < b.key; });

  const std::size_t n = kept.size();
  lat.ix.resize(n);
  lat.iy.resize(n);
  lat.x.resize(n);
  lat.y.resize(n);
  lat.index_of_site.assign(static_cast<std::size_t>(lat.nx) * lat.ny, -1);
  for (std::size_t p = 0; p < n; ++p) {
    lat.ix[p] = kept[p].i;
    lat.iy[p] = kept[p].j;
    const Vec2 at = position(kept[p].i, kept[p].j);
    lat.x[p] = at[0];
    lat.y[p] = at[1];
    lat.index_of_site[lat.site(kept[p].i, kept[p].j)] = static_cast<std::int32_t>(p);
  }
  lat.canonical.resize(n);
  std::iota(lat.canonical.begin(), lat.canonical.end(), 0);
  std::sort(lat.canonical.begin(), lat.canonical.end(), [&](std::int32_t a, std::int32_t b) {
    return lat.site(lat.ix[a], lat.iy[a]) < lat.site(lat.ix[b], lat.iy[b]);
  });
  return lat;
}

}  // namespace orthopd
