#pragma once
// The bond law, written once: micromodulus (docs/model.md section 4), critical stretch
// (section 6) and short-range contact (section 9), tabulated per stencil offset.
//
// Pairwise force density on i from j, times the neighbour volume w_ij V_j:
//   F_ij = k_ij * s * mu_ij * e,           k_ij = c_ij w_ij V_j,  s = (l - L)/L
//   contact, when l < d_ij:  F_ij -= (k_ij / delta) (d_ij - l) e,  d_ij = min(0.9 L, 1.35 dx)
// with e = (xi + eta)/l the unit vector from i to j in the deformed state.

#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "orthopd/law/stencil.hpp"
#include "orthopd/scene/material_constants.hpp"
#include "orthopd/scene/scene.hpp"

namespace orthopd {

struct BondLaw {
  double volume = 0;  // m^3, V = dx^2 h, the same for every point
  double delta = 0;
  // Derived constants, reported with every run.
  double c0 = 0;         // micromodulus without the kernel: c_ij = c0 g(xi) (+ c_a on fibers)
  double c_a = 0;        // fiber micromodulus (0 without fibers)
  double fiber_sum = 0;  // S = sum over fiber offsets of |xi| w V (0 without fibers)
  std::size_t fiber_offsets = 0;

  // Per stencil offset.
  std::vector<double> micromodulus;  // c_ij, N/m^6
  std::vector<double> force_coef;    // k = c w V, N/m^3 per unit stretch
  std::vector<double> crit_stretch;  // s0 of the offset's bond type (matrix or fiber)
  std::vector<double> contact_dist;  // d = min(0.9 L, 1.35 dx)
  std::vector<double> contact_coef;  // k / delta
  // The same in the terms deform gives (q = (l/L)^2, root = L/l), with 1/L = Stencil::inv_length.
  std::vector<double> force_per_root;  // k / L
  std::vector<double> break_q;         // (1 + s0)^2
  std::vector<double> contact_q;       // (d / L)^2
  std::vector<double> contact_ratio;   // d / L
  std::vector<double> damage_weight;   // w V: weight of the bond in the damage sum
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

// Lane operations deform and bond_terms need: double here, xsimd batches in the vector
// kernels.
template <class T>
struct LaneSelect;

template <>
struct LaneSelect<double> {
  static bool between(double x, double low, double high) { return x >= low && x <= high; }
  static bool all(bool mask) { return mask; }
  static double select(bool mask, double a, double b) { return mask ? a : b; }
};

// (l / L)^2 within which a bond takes the short path to L/l: l within 2.5 % of L.
// Contact needs l < d <= 0.9 L (law.cpp), so no bond in the band is in contact.
inline constexpr double near_band_low = 0.975 * 0.975, near_band_high = 1.025 * 1.025;

// q^(-1/2) = sum c_i q^i to 4.8e-9 relative for q = (l/L)^2 in the band: the quartic with
// the smallest largest error there (made by tools/fit_near_inverse.py).
inline constexpr double near_inverse_quartic[5] = {2.4617710463799605, -3.2838150308733147, 2.9558180528122135,
                                                   -1.4072756797968646, 0.2735016112777378};

// The deformed bond xi + eta from i to j (paper Eq. 5) in the two numbers the law needs:
// q = (l/L)^2 and root = L/l = q^(-1/2). The force, the breaking test and contact are
// written in them below, so no bond computes l, 1/l or s unless it needs the energy.
// A template over the value type, so the scalar reference, the energy sum and the vector
// kernels share this one definition.
// `near`: l is within 2.5 % of L (in every lane, for a batch), so it is not in contact.
template <class T>
struct DeformedBond {
  T ex, ey;  // xi + eta
  T q, root;
  bool near;
};

// L/l. Most bonds of a run are within 2.5 % of their length, where a quartic in q gives
// q^(-1/2) to 4.8e-9 relative (near_inverse_quartic, the same coefficients for every
// offset) and one Newton step takes that below 1e-16 (3/2 of its square): 10
// multiplications and a chain of 9 operations from q, where inverse_sqrt takes 13 and 18
// from the bit guess. The quartic is in Estrin's form, 2 multiplications more than
// Horner's but a chain 3 operations shorter, and the chain is what a bond waits on. A bond
// outside the band (broken and gone, or in contact) takes inverse_sqrt(q). The path
// depends on the bond's own q only, so every build gives the same bits. Always inlined: GCC
// called it out of line from the AVX-512 kernels, passing and returning its vectors
// through the stack.
// It fills a named result member by member: returned as a braced list, the result lived
// in a stack temporary in the AVX-512 kernels, ex, ey and q stored and loaded again on
// every bond.
template <class T>
[[gnu::always_inline]] inline DeformedBond<T> deform(const ReferenceBond<T>& r, T du_x, T du_y) {
  using Lanes = LaneSelect<T>;
  DeformedBond<T> b;
  b.ex = r.xi_x + du_x;
  b.ey = r.xi_y + du_y;
  const T q = (b.ex * b.ex + b.ey * b.ey) * r.inv_length_sq;
  const double* c = near_inverse_quartic;
  const T q2 = q * q;
  T root = ((T(c[0]) + T(c[1]) * q) + (T(c[2]) + T(c[3]) * q) * q2) + T(c[4]) * (q2 * q2);
  root = root * (T(1.5) - (T(0.5) * q) * (root * root));
  const auto in_band = Lanes::between(q, T(near_band_low), T(near_band_high));
  b.near = Lanes::all(in_band);
  if (!b.near) [[unlikely]]
    root = Lanes::select(in_band, root, inverse_sqrt(q));
  b.q = q;
  b.root = root;
  return b;
}

// The bond law on a deformed bond, written once for the scalar reference and the vector
// kernels (T: double or a batch). The per-offset constants (BondLaw, Stencil::rest_root)
// put L into them once, so a bond needs neither l nor 1/l.
// Breaking: s > s0, that is l > (1 + s0) L, that is q > (1 + s0)^2.
template <class T>
inline T break_q_of(const T& s0) {
  const T r = T(1.0) + s0;
  return r * r;
}
template <class T>
inline auto breaks(const T& q, const T& break_q) {
  return q > break_q;
}
// The force density per unit of deformed bond vector: k s / l = k (1/L - 1/l)
// = (k / L) (1 - L/l), with the root at rest for 1, so that it is exactly 0 at rest.
template <class T>
inline T force_per_length(const T& force_per_root, const T& rest_root, const T& root) {
  return force_per_root * (rest_root - root);
}
// s = l/L - 1 = (1 - L/l) (l/L), with l/L = q^(1/2) = q root (exactly 0 at rest, as the force).
template <class T>
inline T stretch(const DeformedBond<T>& b, const T& rest_root) {
  return (rest_root - b.root) * (b.q * b.root);
}
// A pair's strain energy k L s^2 / 2 and contact potential (k / delta) (d - l)^2 / 2, per
// unit volume of its point, as a coefficient times a square: the vector kernels tabulate
// the coefficient per offset, and the reference and strain_energy form it the same way,
// so all three give the same bits.
inline double bond_energy_coef(double force_coef, double L) { return 0.5 * force_coef * L; }
inline double contact_energy_coef(double contact_coef) { return 0.5 * contact_coef; }

// Contact: l < d, that is q < (d/L)^2. Its force, subtracted: (k / delta) (d - l) / l
// = (k / delta) ((d/L) (L/l) - 1).
template <class T>
inline auto in_contact(const T& q, const T& contact_q) {
  return q < contact_q;
}
template <class T>
inline T contact_per_length(const T& coef, const T& contact_ratio, const T& root) {
  return coef * (contact_ratio * root - T(1.0));
}
// d - l, for the contact potential (k / delta) (d - l)^2 / 2.
template <class T>
inline T contact_gap(const T& d, const T& L, const DeformedBond<T>& b) {
  return d - L * (b.q * b.root);
}

// The constants of one stencil offset that a bond needs, in one row (offset_law below).
struct OffsetLaw {
  double xi_x, xi_y, inv_length_sq, rest_root;
  double break_q, force_per_root, contact_q, contact_ratio, contact_coef;  // break_q: (1 + s0)^2
  double energy_coef, contact_energy_coef;                                 // bond_energy_coef, contact_energy_coef
  double contact_dist, length;                                             // for the contact gap d - l (energy only)
};

inline OffsetLaw offset_law(const BondLaw& law, const Stencil& st, std::size_t k) {
  return {st.xi_x[k],
          st.xi_y[k],
          st.inv_length_sq[k],
          st.rest_root[k],
          law.break_q[k],
          law.force_per_root[k],
          law.contact_q[k],
          law.contact_ratio[k],
          law.contact_coef[k],
          bond_energy_coef(law.force_coef[k], st.length[k]),
          contact_energy_coef(law.contact_coef[k]),
          law.contact_dist[k],
          st.length[k]};
}

// Every offset's row, in stencil order: the table each kernel call and the energy sum take.
inline std::vector<OffsetLaw> offset_laws(const BondLaw& law, const Stencil& st) {
  std::vector<OffsetLaw> rows(st.size());
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = offset_law(law, st, k);
  return rows;
}

// What a bond adds to its point: the force density per unit of deformed bond vector
// (its force is per_length * (xi + eta)), and, with energy, the pair's strain energy and
// contact potential per unit volume (which only the pair's forward end adds).
template <class T>
struct BondTerms {
  T per_length, strain_energy, contact_energy;
};

// The bond law on a deformed bond, composed once for the scalar reference, the vector
// kernels and strain_energy (T: double or a batch; Mask: bool or the batch's mask):
// the force when intact (after the caller's breaking test), minus contact when closer
// than d, and with kEnergy the two energy terms (0 in a lane without them). A bond in
// deform's near band (in every lane) is farther apart than d <= 0.9 L, so it skips the
// contact test: the same result. Always inlined and filled member by member, as deform.
// With kScaled, the bond's own stiffness factor (the surface correction, docs/model.md
// section 17) multiplies its force and its strain energy, not its contact: without it the
// factor is never read, so a scene without the correction runs the same operations.
template <bool kContact, bool kEnergy, bool kScaled = false, class T, class Mask>
[[gnu::always_inline]] inline BondTerms<T> bond_terms(const OffsetLaw& c, const DeformedBond<T>& d, const Mask& intact,
                                                      const T& scale = T(1.0)) {
  using Lanes = LaneSelect<T>;
  BondTerms<T> out;
  const T rest_root(c.rest_root);
  T per_length = force_per_length(T(c.force_per_root), rest_root, d.root);
  if constexpr (kScaled) per_length = per_length * scale;
  out.per_length = Lanes::select(intact, per_length, T(0.0));
  out.strain_energy = T(0.0);
  out.contact_energy = T(0.0);
  if constexpr (kEnergy) {
    const T s = stretch(d, rest_root);
    T energy = T(c.energy_coef) * s * s;
    if constexpr (kScaled) energy = energy * scale;
    out.strain_energy = Lanes::select(intact, energy, T(0.0));
  }
  if constexpr (kContact) {
    if (!d.near) [[unlikely]] {
      const auto close = in_contact(d.q, T(c.contact_q));
      out.per_length = Lanes::select(
          close, out.per_length - contact_per_length(T(c.contact_coef), T(c.contact_ratio), d.root), out.per_length);
      if constexpr (kEnergy) {
        const T gap = contact_gap(T(c.contact_dist), T(c.length), d);
        out.contact_energy = Lanes::select(close, T(c.contact_energy_coef) * gap * gap, T(0.0));
      }
    }
  }
  return out;
}

// g(xi) of the improved models (paper Eq. 14).
inline double kernel_g(double L, double delta) {
  const double q = L / delta;
  return (1.0 - q * q) * (1.0 - q * q);
}

}  // namespace orthopd
