#include "orthopd/discretization/flaw_grid.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "orthopd/discretization/crack_cut.hpp"

namespace orthopd {

namespace {

// The cells [first, last] along one axis that overlap [lo, hi]; first > last when none do.
std::pair<std::int64_t, std::int64_t> cells_over(double lo, double hi, double origin, double cell, std::int32_t n) {
  const double first = std::floor((lo - origin) / cell), last = std::floor((hi - origin) / cell);
  if (!(last >= 0) || !(first <= double(n - 1))) return {1, 0};
  return {std::int64_t(std::max(first, 0.0)), std::int64_t(std::min(last, double(n - 1)))};
}

}  // namespace

FlawGrid::FlawGrid(const Lattice& lattice, double reach)
    : x0_(lattice.u0),
      y0_(lattice.v0),
      reach_(reach + lattice.dx),
      m_(std::int32_t(std::ceil(reach / lattice.dx)) + 1) {
  cell_ = m_ * lattice.dx;
  ncx_ = std::max<std::int32_t>(1, (lattice.nx + m_ - 1) / m_);
  ncy_ = std::max<std::int32_t>(1, (lattice.ny + m_ - 1) / m_);
}

FlawGrid FlawGrid::of_cracks(const Scene& scene, const Lattice& lattice, double reach, double cut_tol) {
  FlawGrid grid(lattice, reach);
  std::vector<Entry> entries;
  for (std::size_t c = 0; c < scene.cracks.size(); ++c) {
    const Crack& crack = scene.cracks[c];
    grid.list_segment(std::int32_t(c), lattice.to_frame(crack.a), lattice.to_frame(crack.b), entries);
    if (cut_tol > 0) grid.list_far_cuts(std::int32_t(c), crack, lattice, cut_tol, entries);
  }
  grid.fill(entries);
  return grid;
}

FlawGrid FlawGrid::of_holes(const Scene& scene, const Lattice& lattice, double reach) {
  FlawGrid grid(lattice, reach);
  std::vector<Entry> entries;
  for (std::size_t h = 0; h < scene.holes.size(); ++h) {
    const Hole& hole = scene.holes[h];
    const Vec2 c = lattice.to_frame(hole.center);
    grid.list_box(std::int32_t(h), c[0] - hole.radius, c[0] + hole.radius, c[1] - hole.radius, c[1] + hole.radius,
                  entries);
  }
  grid.fill(entries);
  return grid;
}

// Row by row of cells: the part of the segment inside the row's band (grown by the reach)
// and the columns within the reach of that part. a and b are in the lattice's frame.
void FlawGrid::list_segment(std::int32_t flaw, const Vec2& a, const Vec2& b, std::vector<Entry>& out) const {
  const double tx = b[0] - a[0], ty = b[1] - a[1], r = reach_;
  const auto [row_first, row_last] = cells_over(std::min(a[1], b[1]) - r, std::max(a[1], b[1]) + r, y0_, cell_, ncy_);
  for (std::int64_t cy = row_first; cy <= row_last; ++cy) {
    double t0 = 0, t1 = 1;  // a horizontal crack lies in the band of every row found
    if (ty != 0) {
      const double lo = y0_ + double(cy) * cell_ - r, hi = lo + cell_ + 2 * r;
      t0 = (lo - a[1]) / ty;
      t1 = (hi - a[1]) / ty;
      if (t0 > t1) std::swap(t0, t1);
      t0 = std::max(t0, 0.0);
      t1 = std::min(t1, 1.0);
      if (t0 > t1) continue;
    }
    const double xa = a[0] + t0 * tx, xb = a[0] + t1 * tx;
    const auto [first, last] = cells_over(std::min(xa, xb) - r, std::max(xa, xb) + r, x0_, cell_, ncx_);
    for (std::int64_t cx = first; cx <= last; ++cx) out.push_back({cy * ncx_ + cx, flaw});
  }
}

void FlawGrid::list_box(std::int32_t flaw, double x_lo, double x_hi, double y_lo, double y_hi,
                        std::vector<Entry>& out) const {
  const auto [col_first, col_last] = cells_over(x_lo - reach_, x_hi + reach_, x0_, cell_, ncx_);
  const auto [row_first, row_last] = cells_over(y_lo - reach_, y_hi + reach_, y0_, cell_, ncy_);
  for (std::int64_t cy = row_first; cy <= row_last; ++cy)
    for (std::int64_t cx = col_first; cx <= col_last; ++cx) out.push_back({cy * ncx_ + cx, flaw});
}

// Walks the crack's whole line across the plate, one lattice column (or row, whichever the
// line runs along) at a time, in the lattice's frame, and evaluates crack_cuts' signed
// distance, the same bits, at the sites next to it. Such a site L, within tol behind the
// line, is a bond end whose partner is at most reach away: within one cell of L's, as
// m dx > reach.
void FlawGrid::list_far_cuts(std::int32_t flaw, const Crack& crack, const Lattice& lattice, double tol,
                             std::vector<Entry>& out) const {
  const CrackLine line(crack);
  if (!(line.len > 0)) return;  // NaN distances: a zero-length crack cuts nothing
  Crack framed = crack;
  framed.a = lattice.to_frame(crack.a);
  framed.b = lattice.to_frame(crack.b);
  const CrackLine walk(framed);  // the line in the lattice's frame, which the walk follows
  const bool along_x = std::abs(walk.tx) >= std::abs(walk.ty);
  const double dx = lattice.dx;
  // Within tol of the line is within sqrt(2) tol of it along the other axis; the rest of
  // the band is for round-off, in lattice spacings.
  const double band = 2 * tol / dx + 1e-6;
  const std::int32_t along = along_x ? lattice.nx : lattice.ny, across = along_x ? lattice.ny : lattice.nx;
  for (std::int32_t u = 0; u < along; ++u) {
    double v;  // the line's position across, in lattice spacings from the first site
    if (along_x) {
      const double x = x0_ + (u + 0.5) * dx;
      v = (walk.a[1] + (x - walk.a[0]) * walk.ty / walk.tx - y0_) / dx - 0.5;
    } else {
      const double y = y0_ + (u + 0.5) * dx;
      v = (walk.a[0] + (y - walk.a[1]) * walk.tx / walk.ty - x0_) / dx - 0.5;
    }
    const double below = std::floor(v);
    for (const double w : {below, below + 1}) {
      if (!(std::abs(v - w) <= band) || w < 0 || w >= double(across)) continue;
      const std::int32_t ix = along_x ? u : std::int32_t(w), iy = along_x ? std::int32_t(w) : u;
      const std::int32_t i = lattice.find(ix, iy);
      if (i < 0) continue;
      const double s = line.side({lattice.x[i], lattice.y[i]});
      if (!(s >= -tol && s < 0)) continue;
      const std::int64_t cx = ix / m_, cy = iy / m_;
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min<std::int64_t>(cy + 1, ncy_ - 1); ++y)
        for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min<std::int64_t>(cx + 1, ncx_ - 1); ++x)
          out.push_back({y * ncx_ + x, flaw});
    }
  }
}

void FlawGrid::fill(std::vector<Entry>& entries) {
  const auto key = [](const Entry& e) { return std::pair(e.cell, e.flaw); };
  std::sort(entries.begin(), entries.end(), [&](const Entry& p, const Entry& q) { return key(p) < key(q); });
  entries.erase(
      std::unique(entries.begin(), entries.end(), [&](const Entry& p, const Entry& q) { return key(p) == key(q); }),
      entries.end());
  const std::size_t cells = std::size_t(ncx_) * std::size_t(ncy_);
  start_.assign(cells + 1, 0);
  for (const Entry& e : entries) ++start_[std::size_t(e.cell) + 1];
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  ids_.resize(entries.size());
  for (std::size_t e = 0; e < entries.size(); ++e) ids_[e] = entries[e].flaw;  // sorted by cell, then flaw
}

}  // namespace orthopd
