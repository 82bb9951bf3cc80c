#include "orthopd/discretization/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "orthopd/discretization/morton.hpp"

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
}  // namespace

Lattice build_lattice(const Scene& scene, PointOrder order, std::int32_t max_strip_width) {
  Lattice lat;
  lat.dx = scene.lattice.dx;
  lat.nx = static_cast<std::int32_t>(std::llround(scene.plate.width / lat.dx));
  lat.ny = static_cast<std::int32_t>(std::llround(scene.plate.height / lat.dx));
  const double x0 = -0.5 * scene.plate.width, y0 = -0.5 * scene.plate.height;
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
      const Vec2 p{x0 + (i + 0.5) * lat.dx, y0 + (j + 0.5) * lat.dx};
      const bool removed =
          std::any_of(scene.holes.begin(), scene.holes.end(), [&](const Hole& h) { return inside(h, p); });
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
    lat.x[p] = x0 + (kept[p].i + 0.5) * lat.dx;
    lat.y[p] = y0 + (kept[p].j + 0.5) * lat.dx;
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
