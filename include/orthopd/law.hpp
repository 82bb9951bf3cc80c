#pragma once
// The bond law, written once: micromodulus (MODEL.md section 2), critical stretch
// (section 3) and short-range contact (section 4), tabulated per stencil offset.
//
// Pairwise force density on i from j, times the neighbour volume w_ij V_j:
//   F_ij = k_ij * s * mu_ij * e,           k_ij = c_ij w_ij V_j,  s = (l - L)/L
//   contact, when l < d_ij:  F_ij -= (k_ij / delta) (d_ij - l) e,  d_ij = min(0.9 L, 1.35 dx)
// with e = (xi + eta)/l the unit vector from i to j in the deformed state.

#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "orthopd/scene.hpp"
#include "orthopd/stencil.hpp"

namespace orthopd {

struct BondLaw {
  double volume = 0;  // m^3, V = dx^2 h, the same for every point
  double delta = 0;
  // Derived constants, reported with every run.
  double c0 = 0;          // micromodulus without the kernel: c_ij = c0 g(xi) (+ c_a on fibers)
  double c_a = 0;         // fiber micromodulus (0 without fibers)
  double fiber_sum = 0;   // S = sum over fiber offsets of |xi| w V (0 without fibers)
  std::size_t fiber_offsets = 0;

  // Per stencil offset.
  std::vector<double> micromodulus;  // c_ij, N/m^6
  std::vector<double> force_coef;    // k = c w V, N/m^3 per unit stretch
  std::vector<double> crit_stretch;  // s0 of the offset's bond type (matrix or fiber)
  std::vector<double> contact_dist;  // d = min(0.9 L, 1.35 dx)
  std::vector<double> contact_coef;  // k / delta
  std::vector<double> damage_weight; // w V: weight of the bond in the damage sum
  std::vector<std::uint8_t> is_fiber;
};

BondLaw build_law(const Scene& scene, const Stencil& stencil);

// First guess of 1/sqrt(x) from the bits of x (relative error below 3.5e-2 for normal
// positive x). Specialised for double here and for xsimd batches in the vector kernels.
template <class T>
struct InverseSqrtGuess;

// Halving the exponent through the integer bits: magic - bits / 2 (Lomont's constant).
inline constexpr std::uint64_t inverse_sqrt_magic = 0x5FE6EB50C7B537A9;

template <>
struct InverseSqrtGuess<double> {
  static double of(double x) {
    return std::bit_cast<double>(inverse_sqrt_magic - (std::bit_cast<std::uint64_t>(x) >> 1));
  }
};

// 1/sqrt(x) by four Newton steps from the guess (each squares the error: 3.5e-2, 1.8e-3,
// 5e-6, 4e-11, then rounding): multiplications and subtractions only.
// A divide or square root costs as much as 15 multiplications on the CPUs OrthoPD runs on
// (they do not widen with the vector), and these operations give the same bits in
// every build of the kernel. Relative error within a few ulp (tests/unit/test_law.cpp).
template <class T>
inline T inverse_sqrt(T x) {
  const T half_x = T(0.5) * x;
  T y = InverseSqrtGuess<T>::of(x);
  for (int step = 0; step < 4; ++step) y = y * (T(1.5) - half_x * y * y);
  return y;
}

// Lane operations deform needs: double here, xsimd batches in the vector kernels.
template <class T>
struct LaneSelect;

template <>
struct LaneSelect<double> {
  static bool between(double x, double low, double high) { return x >= low && x <= high; }
  static bool all(bool near) { return near; }
  static double select(bool near, double a, double b) { return near ? a : b; }
};

// (l / L)^2 within which a bond takes the short path to 1/l: l within 2.5 % of L.
// Contact needs l < d <= 0.9 L (law.cpp), so no bond in the band is in contact.
inline constexpr double near_band_low = 0.975 * 0.975, near_band_high = 1.025 * 1.025;

// q^(-1/2) = sum c_i q^i to 4.8e-9 relative for q = (l/L)^2 in the band: the quartic with
// the smallest largest error there (made by tools/fit_near_inverse.py).
inline constexpr double near_inverse_quartic[5] = {2.4617710463799605, -3.2838150308733147, 2.9558180528122135,
                                                   -1.4072756797968646, 0.2735016112777378};

// The deformed bond xi + eta from i to j, its length l, 1/l and its stretch
// s = (|xi + eta| - |xi|) / |xi| (paper Eq. 5). A template over the value type, so the
// scalar reference, the energy sum and vector kernels share this one definition.
// `near`: l is within 2.5 % of L (in every lane, for a batch), so it is not in contact.
template <class T>
struct DeformedBond {
  T ex, ey, l, s, inv_l;
  bool near;
};

// 1/l. Most bonds of a run are within 2.5 % of their length, so 1/l starts from 1/L:
// with q = (l/L)^2, 1/l = (1/L) q^(-1/2), which a quartic in q approximates to 4.8e-9
// relative over that band (near_inverse_quartic); one Newton step takes that below 1e-16
// (3/2 of its square). The quartic, written as (c0 + c1 q) + (c2 + c3 q) q^2 + c4 q^4 with
// the c_i / L stored per offset, and the step make a chain of 10 dependent operations
// from l^2 instead of inverse_sqrt's 18 from the bit guess (the whole run measured
// faster: README, "Speed"). A bond outside the band (broken and gone, or in contact) takes
// inverse_sqrt. The path depends on the bond's own l only, so every build gives the same
// bits. Always inlined: GCC called it out of line from the AVX-512 kernels, passing and
// returning its vectors through the stack, which took a fifth of the kernel's time.
template <class T>
[[gnu::always_inline]] inline DeformedBond<T> deform(const ReferenceBond<T>& r, T du_x, T du_y) {
  using Lanes = LaneSelect<T>;
  const T ex = r.xi_x + du_x, ey = r.xi_y + du_y;
  const T l2 = ex * ex + ey * ey;
  const T q = l2 * r.inv_length_sq, q2 = q * q;  // (l / L)^2
  const T* c = r.near_inverse;
  T inv_l = ((c[0] + c[1] * q) + (c[2] + c[3] * q) * q2) + c[4] * (q2 * q2);
  inv_l = inv_l * (T(1.5) - (T(0.5) * l2) * inv_l * inv_l);
  const auto in_band = Lanes::between(q, T(near_band_low), T(near_band_high));
  const bool near = Lanes::all(in_band);
  if (!near) inv_l = Lanes::select(in_band, inv_l, inverse_sqrt(l2));
  const T l = l2 * inv_l;
  return {ex, ey, l, (l - r.length) * r.inv_length, inv_l, near};  // l - L is exact while l is within 2x of L
}

// The bond law on a deformed bond, written once for the scalar reference and the vector
// kernels (T: double or a batch), in the form that needs neither l nor s: both come later
// in deform's chain than 1/l.
// Breaking: s > s0, that is l > (1 + s0) L, that is (1 + s0) / l < 1/L.
template <class T>
inline auto breaks(const T& one_plus_s0, const T& inv_l, const T& inv_L) {
  return one_plus_s0 * inv_l < inv_L;
}
// The force density per unit of deformed bond vector: k s / l = k (l - L) / (L l) = k (1/L - 1/l).
template <class T>
inline T force_per_length(const T& k, const T& inv_L, const T& inv_l) {
  return k * (inv_L - inv_l);
}
// Contact's, for l < d: (k / delta) (d - l) / l, subtracted.
template <class T>
inline T contact_per_length(const T& coef, const T& d, const T& l, const T& inv_l) {
  return coef * (d - l) * inv_l;
}

// The micromodulus without kernel of the material's model (MODEL.md section 2 table):
// c_ij = c0 g(xi) for the improved models, c0 for the classical one.
double micromodulus_c0(const Material& material, double h, double delta);

// g(xi) of the improved models (paper Eq. 14).
inline double kernel_g(double L, double delta) {
  const double q = L / delta;
  return (1.0 - q * q) * (1.0 - q * q);
}

// Critical stretch from a fracture energy G0 for the given micromodulus without kernel:
// G0 = h c0 s0^2 delta^4 / 4 (classical, Eq. 11) or / 24 (improved kernel).
double crit_stretch_from_energy(double G0, double c0, double h, double delta, bool improved);

// Stable time step of paper Eq. 29 for an interior point: sqrt(2 rho / sum_j w V c / |xi|).
double interior_dt_crit(const BondLaw& law, const Stencil& stencil, double rho);

}  // namespace orthopd
