#pragma once
// The bond law in single precision, for the mixed-precision kernel (docs/model.md section 19):
// the same law as law.hpp, written in the two numbers that keep their digits in a float.
//
// A bond's stretch is about 1e-4 when it breaks, so l/L and L/l are 1 to four digits, and a
// float (24 bits, 7 digits) keeps only three of the stretch in l/L - 1. The kernel works
// from the displacement difference eta = u_j - u_i instead, where no digit cancels:
//   p = (l/L)^2 - 1 = eta . (2 xi + eta) / L^2
//   g = 1 - L/l = 1 - (1 + p)^(-1/2) = p h(p)
// and the law (law.hpp) in them: the force density per unit of deformed bond vector is
// (k / L) g, the stretch s = l/L - 1 = g (1 + p) L/l, the bond breaks when p > (1 + s0)^2 - 1,
// and it is in contact when p < (d/L)^2 - 1. At rest p and g are exactly 0, so is the force.

#include <bit>
#include <cstdint>
#include <vector>

#include "orthopd/law/law.hpp"
#include "orthopd/law/stencil.hpp"

namespace orthopd {

// The constants of one stencil offset, rounded once to single precision (OffsetLaw's, in
// the terms above).
struct OffsetLawSingle {
  float xi_x, xi_y, inv_length_sq;
  float break_p, force_per_root, contact_p, contact_ratio, contact_coef;  // break_p: (1 + s0)^2 - 1
  float energy_coef, contact_energy_coef, contact_dist, length;
};

inline OffsetLawSingle offset_law_single(const OffsetLaw& c) {
  return {float(c.xi_x),           float(c.xi_y),
          float(c.inv_length_sq),  float(c.break_q - 1.0),
          float(c.force_per_root), float(c.contact_q - 1.0),
          float(c.contact_ratio),  float(c.contact_coef),
          float(c.energy_coef),    float(c.contact_energy_coef),
          float(c.contact_dist),   float(c.length)};
}

inline std::vector<OffsetLawSingle> offset_laws_single(const BondLaw& law, const Stencil& st) {
  std::vector<OffsetLawSingle> rows(st.size());
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = offset_law_single(offset_law(law, st, k));
  return rows;
}

// A per-bond breaking threshold (Bonds::break_q, (1 + s0)^2) in the kernel's terms.
inline float break_p_single(double break_q) { return float(break_q - 1.0); }

template <>
struct LaneSelect<float> {
  static bool between(float x, float low, float high) { return x >= low && x <= high; }
  static bool all(bool mask) { return mask; }
  static float select(bool mask, float a, float b) { return mask ? a : b; }
};

// Halving the exponent through the integer bits, in single precision (Lomont's constant).
inline constexpr std::uint32_t inverse_sqrt_magic_single = 0x5F375A86;

template <>
struct InverseSqrtGuess<float> {
  static float of(float x) {
    return std::bit_cast<float>(inverse_sqrt_magic_single - (std::bit_cast<std::uint32_t>(x) >> 1));
  }
};

// 1/sqrt(x) in single precision: three Newton steps from the guess (1.8e-3, 5e-6, 4e-11,
// then rounding), multiplications and subtractions only, as inverse_sqrt.
template <class T>
inline T inverse_sqrt_single(T x) {
  const T half_x = T(0.5f) * x;
  T y = InverseSqrtGuess<T>::of(x);
  for (int step = 0; step < 3; ++step) y = y * (T(1.5f) - half_x * y * y);
  return y;
}

// deform's band (l within 2.5 % of L) in p.
inline constexpr float near_band_low_p = float(near_band_low - 1.0), near_band_high_p = float(near_band_high - 1.0);

// h(p) = (1 - (1 + p)^(-1/2)) / p to 8.8e-9 relative in the band: the quartic with the smallest
// largest relative error there (made by tools/fit_near_inverse.py --single); evaluated in
// single precision, g = p h(p) is
// within 2.2e-7 of its value (four units in the last place; Estrin's scheme, whose chain is
// two operations shorter than Horner's).
inline constexpr float near_stretch_quartic[5] = {0.4999999997640647f, -0.3749995598169132f, 0.3125007867749928f,
                                                  -0.27414245932595294f, 0.24609375641977896f};

// A deformed bond in single precision: xi + eta, p and g (above).
template <class T>
struct StretchedBond {
  T ex, ey;  // xi + eta
  T p, g;
  bool near;  // l within 2.5 % of L (in every lane): not in contact
};

// In the band g = p h(p); outside it (a broken bond far from its length, or one in contact)
// g = 1 - (1 + p)^(-1/2) from inverse_sqrt_single, where g is far from 0 and loses no digit.
// The path depends on the bond's own p, so every build gives the same bits.
template <class T>
[[gnu::always_inline]] inline StretchedBond<T> stretch_bond(const OffsetLawSingle& c, T du_x, T du_y) {
  using Lanes = LaneSelect<T>;
  StretchedBond<T> b;
  const T xi_x(c.xi_x), xi_y(c.xi_y);
  b.ex = xi_x + du_x;
  b.ey = xi_y + du_y;
  const T p = (du_x * (xi_x + b.ex) + du_y * (xi_y + b.ey)) * T(c.inv_length_sq);
  const float* h = near_stretch_quartic;
  const T p2 = p * p;
  T g = p * (((T(h[0]) + T(h[1]) * p) + (T(h[2]) + T(h[3]) * p) * p2) + T(h[4]) * (p2 * p2));
  const auto in_band = Lanes::between(p, T(near_band_low_p), T(near_band_high_p));
  b.near = Lanes::all(in_band);
  if (!b.near) [[unlikely]]
    g = Lanes::select(in_band, g, T(1.0f) - inverse_sqrt_single(T(1.0f) + p));
  b.p = p;
  b.g = g;
  return b;
}

template <class T>
inline auto breaks_single(const T& p, const T& break_p) {
  return p > break_p;
}

// The bond law on a stretched bond (bond_terms, law.hpp, in p and g): the force when intact,
// minus contact when closer than d, and with kEnergy the strain energy and contact potential.
template <bool kContact, bool kEnergy, bool kScaled = false, class T, class Mask>
[[gnu::always_inline]] inline BondTerms<T> bond_terms_single(const OffsetLawSingle& c, const StretchedBond<T>& b,
                                                             const Mask& intact, const T& scale = T(1.0f)) {
  using Lanes = LaneSelect<T>;
  BondTerms<T> out;
  T per_length = T(c.force_per_root) * b.g;
  if constexpr (kScaled) per_length = per_length * scale;
  out.per_length = Lanes::select(intact, per_length, T(0.0f));
  out.strain_energy = T(0.0f);
  out.contact_energy = T(0.0f);
  if constexpr (kEnergy) {
    const T root = T(1.0f) - b.g;                // L/l
    const T s = b.g * ((T(1.0f) + b.p) * root);  // (1 - L/l) l/L
    T energy = T(c.energy_coef) * s * s;
    if constexpr (kScaled) energy = energy * scale;
    out.strain_energy = Lanes::select(intact, energy, T(0.0f));
  }
  if constexpr (kContact) {
    if (!b.near) [[unlikely]] {
      const auto close = b.p < T(c.contact_p);
      const T root = T(1.0f) - b.g;
      out.per_length = Lanes::select(close, out.per_length - T(c.contact_coef) * (T(c.contact_ratio) * root - T(1.0f)),
                                     out.per_length);
      if constexpr (kEnergy) {
        const T gap = T(c.contact_dist) - T(c.length) * ((T(1.0f) + b.p) * root);  // d - l
        out.contact_energy = Lanes::select(close, T(c.contact_energy_coef) * gap * gap, T(0.0f));
      }
    }
  }
  return out;
}

}  // namespace orthopd
