#pragma once
// The family of an interior point on the square lattice: every lattice offset (a, b)
// with |xi| <= delta, its length and its partial-volume weight (paper Eq. 27).
// Every bond of the scene is one of these offsets, so per-offset constants live here
// once instead of once per bond.

#include <array>
#include <cstdint>
#include <vector>

namespace orthopd {

// What deform (law.hpp) needs of an offset's reference bond: xi and 1/L^2. A template so
// that the vector kernels hold it in batches.
template <class T>
struct ReferenceBond {
  T xi_x, xi_y;
  T inv_length_sq;
};

struct Stencil {
  double dx = 0, delta = 0;
  double cos_r = 1, sin_r = 0;        // of the lattice's angle from the plate's x axis (lattice.hpp)
  std::vector<std::int32_t> a, b;     // lattice offset of j from i, along the lattice's axes
  std::vector<double> xi_x, xi_y;     // m, reference bond vector in the plate's frame
  std::vector<double> length;         // m, |xi|
  std::vector<double> inv_length;     // 1/m, y0 = 1/|xi| to a few ulp (inverse_sqrt of |xi|^2)
  std::vector<double> inv_length_sq;  // y0^2: it turns l^2 into q = (l/L)^2 (law.hpp: deform)
  // deform's L/l at rest, 1 to a few ulp: the law takes it for 1 so that a bond at rest
  // has exactly no stretch and no force.
  std::vector<double> rest_root;
  std::vector<double> weight;          // partial-volume weight w in (0, 1]
  std::vector<std::uint16_t> reverse;  // index of the offset (-a, -b)
  // 1 for the half of the offsets with b > 0, or b = 0 and a > 0: a pair belongs to the
  // end that sees it along a forward offset (its break and its energy are counted there).
  std::vector<std::uint8_t> forward;

  std::size_t size() const { return a.size(); }
  ReferenceBond<double> reference(std::size_t k) const { return {xi_x[k], xi_y[k], inv_length_sq[k]}; }
};

// Offsets ordered by (b, a); included when a^2 + b^2 <= ratio^2 (+1e-9, so that an
// integer ratio keeps the offsets that lie exactly on the horizon). On a lattice turned by
// rotation_deg (lattice.hpp) the bond vectors turn with it; at 0 they are (a dx, b dx) to the bit.
Stencil build_stencil(double dx, double horizon_ratio, double rotation_deg = 0);

// cos and sin of the lattice's turn: the stencil's bond vectors and the lattice's sites
// (lattice.hpp) take the same bits from here.
std::array<double, 2> cos_sin_of_turn(double rotation_deg);

// Partial-volume weight of a neighbour at distance L (paper Eq. 27, r = dx/2).
double partial_volume_weight(double L, double delta, double dx);

// Bond vectors parallel to the direction theta (a line: theta and theta + 180 deg agree),
// to 1e-6 rad.
bool parallel_to(double xi_x, double xi_y, double theta_rad);

// The squared direction cosines of offset k along the plate's x and y axes, from the
// integer offset and the lattice's angle (the same bits from either end of a bond).
std::array<double, 2> squared_direction(const Stencil& st, std::size_t k);

}  // namespace orthopd
