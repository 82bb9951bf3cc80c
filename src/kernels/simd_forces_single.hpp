#pragma once
// The vector builds of the mixed-precision force kernel (docs/model.md section 19), written
// once over xsimd batches of floats, as simd_forces.hpp is over doubles. Included by one
// translation unit per instruction set, which provides SingleLanes<A>: masks to and from
// lane bits, and the two halves of a float batch widened to double batches.
//
// A float batch holds twice the lanes of a double one: the k-th bonds of 16 points (two
// tiles) on AVX-512, 8 (a tile) on AVX2, 4 on SSE2. Each lane does the scalar reference's
// operations (forces_single.cpp) in its order: the bond in single precision, its force summed
// per point in stencil order in single precision, and its energy widened to double and summed
// in double. So the bits are the reference's.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include <omp.h>

#include <xsimd/xsimd.hpp>

#include "orthopd/law/law_single.hpp"
#include "kernels/simd_forces.hpp"

namespace orthopd::kernels {

template <class A>
struct SingleLanes;  // intact(flags0, flags1, g), bits(mask), low(F), high(F) (and join(lo, hi) with 16 lanes)

}  // namespace orthopd::kernels

namespace orthopd {
template <class A>
struct InverseSqrtGuess<xsimd::batch<float, A>> {
  using F = xsimd::batch<float, A>;
  using U = xsimd::batch<std::uint32_t, A>;
  static F of(const F& x) {
    const U bits = xsimd::bitwise_cast<U>(x);
    return xsimd::bitwise_cast<F>(U(inverse_sqrt_magic_single) - (bits >> 1));
  }
};

template <class A>
struct LaneSelect<xsimd::batch<float, A>> {
  using F = xsimd::batch<float, A>;
  using M = xsimd::batch_bool<float, A>;
  static M between(const F& x, const F& low, const F& high) { return (x >= low) && (x <= high); }
  static bool all(const M& near) { return xsimd::all(near); }
  static F select(const M& near, const F& a, const F& b) { return xsimd::select(near, a, b); }
};
}  // namespace orthopd

namespace orthopd::kernels {

// Where a float batch's lanes lie: `tiles` whole tiles from lane 0 (16 lanes), or `lanes`
// points of one tile from lane g on (8 or 4 lanes).
template <class A>
struct SingleShape {
  static constexpr std::size_t N = xsimd::batch<float, A>::size, T = Bonds::tile;
  static constexpr std::size_t tiles = N >= T ? N / T : 1;
  static constexpr std::size_t lanes = N >= T ? T : N;  // of each tile, per batch
  static_assert(tiles <= 2 && T % lanes == 0);
};

// The per-offset constants in single precision, and the per-slot arrays, taken once per
// thread (OffsetTables, simd_forces.hpp, says why).
struct SingleTables {
  std::vector<OffsetLawSingle> rows;
  const OffsetLawSingle* c;
  const float* bond_break_p;
  const float* bond_scale;
  const std::uint8_t* forward;
  explicit SingleTables(const ForceArgs& a) : rows(offset_laws_single(a.law, a.stencil)) {
    c = rows.data();
    bond_break_p = a.bonds.break_p_single.data();
    bond_scale = a.bonds.stiffness_scale_single.data();
    forward = a.stencil.forward.data();
  }
};

// N floats of a per-slot array for the k-th bonds of the batch: slot0 is the first tile's
// (lane g's), slot1 the second tile's.
template <class A>
inline xsimd::batch<float, A> slot_floats(const float* values, std::size_t slot0, std::size_t slot1) {
  using F = xsimd::batch<float, A>;
  if constexpr (SingleShape<A>::tiles == 2) return SingleLanes<A>::join(values + slot0, values + slot1);
  else return F::load_unaligned(values + slot0);
}

// The neighbours' single-precision displacements of the k-th bonds: one load when the
// batch's neighbours are consecutive points, two when each tile's are, else lane by lane.
template <class A>
inline xsimd::batch<float, A> neighbour_floats(const float* u, const std::int32_t* neighbor, std::size_t slot0,
                                               std::size_t slot1, std::int32_t run0, std::int32_t run1, std::size_t g) {
  using F = xsimd::batch<float, A>;
  using S = SingleShape<A>;
  if constexpr (S::tiles == 2) {
    if (run0 >= 0 && run1 == run0 + std::int32_t(S::T)) return F::load_unaligned(u + run0);
    if (run0 >= 0 && run1 >= 0) return SingleLanes<A>::join(u + run0, u + run1);
    alignas(64) float lanes[S::N];
    for (std::size_t l = 0; l < S::T; ++l) {
      lanes[l] = u[neighbor[slot0 + l]];
      lanes[S::T + l] = u[neighbor[slot1 + l]];
    }
    return F::load_aligned(lanes);
  } else {
    if (run0 >= 0) return F::load_unaligned(u + run0 + g);
    alignas(64) float lanes[S::N];
    for (std::size_t l = 0; l < S::N; ++l) lanes[l] = u[neighbor[slot0 + l]];
    return F::load_aligned(lanes);
  }
}

// A batch's intact bits from its tile's (tile, offset) byte, for the sets whose batch lies
// in one tile (SingleLanes<A>::intact with two tiles joins their bytes itself); and the
// breaks written back.
template <class A>
inline unsigned intact_bits(const std::uint8_t* flags0, std::size_t g) {
  return (unsigned(*flags0) >> g) & ((1u << SingleShape<A>::N) - 1);
}
template <class A>
inline void clear_bits(std::uint8_t* flags0, std::uint8_t* flags1, std::size_t g, unsigned breaking) {
  if constexpr (SingleShape<A>::tiles == 2) {
    *flags0 = std::uint8_t(*flags0 & ~(breaking & 0xFFu));
    *flags1 = std::uint8_t(*flags1 & ~(breaking >> 8));
  } else {
    *flags0 = std::uint8_t(*flags0 & ~(breaking << g));
  }
}

// The per-point sums of a float batch's points in double: lanes [0, N/2) and [N/2, N).
template <class A>
struct WideSum {
  using B = xsimd::batch<double, A>;
  B low = B(0.0), high = B(0.0);
  void add(const xsimd::batch<float, A>& x) {
    low += SingleLanes<A>::low(x);
    high += SingleLanes<A>::high(x);
  }
  void store(double* to) const {
    low.store_unaligned(to);
    high.store_unaligned(to + B::size);
  }
};

// One batch of points (from i0 = t T + g): the k-th bonds in stencil order, each in single
// precision; the forces summed per point in single precision (docs/model.md section 19 says
// why) and stored in double, the energies summed in double.
template <class A, bool kContact, bool kPerBondStretch, bool kScaled, bool kEnergy>
[[gnu::always_inline]] inline void single_batch(const ForceArgs& a, const SingleTables& o, std::size_t t, std::size_t g,
                                                std::int64_t& broke) {
  using F = xsimd::batch<float, A>;
  using S = SingleShape<A>;
  using B = xsimd::batch<double, A>;
  Bonds& bonds = a.bonds;
  const std::size_t K = bonds.family, T = S::T;
  const float* const ux = a.fields.ux_single.data();
  const float* const uy = a.fields.uy_single.data();
  const std::int32_t* const neighbors = bonds.neighbor.data();
  const std::int32_t* const runs = bonds.run_start.data();
  std::uint8_t* const flags_of = bonds.intact.data();
  const std::size_t i0 = t * T + g, t1 = S::tiles == 2 ? t + 1 : t;
  const F uxi = F::load_unaligned(ux + i0), uyi = F::load_unaligned(uy + i0);
  F sum_x(0.0f), sum_y(0.0f);
  WideSum<A> energy;
  for (std::size_t k = 0; k < K; ++k) {
    const std::size_t slot0 = (t * K + k) * T + g, slot1 = (t1 * K + k) * T;
    const std::int32_t run0 = runs[t * K + k], run1 = runs[t1 * K + k];
    const F uxj = neighbour_floats<A>(ux, neighbors, slot0, slot1, run0, run1, g);
    const F uyj = neighbour_floats<A>(uy, neighbors, slot0, slot1, run0, run1, g);
    const OffsetLawSingle& row = o.c[k];
    const StretchedBond<F> d = stretch_bond(row, uxj - uxi, uyj - uyi);
    const F break_p = kPerBondStretch ? slot_floats<A>(o.bond_break_p, slot0, slot1) : F(row.break_p);
    std::uint8_t* const flags0 = flags_of + t * K + k;
    std::uint8_t* const flags1 = flags_of + t1 * K + k;
    const auto was_intact = SingleLanes<A>::intact(flags0, flags1, g);
    const auto over = breaks_single(d.p, break_p);
    if (xsimd::any(was_intact && over)) [[unlikely]] {
      const unsigned breaking = SingleLanes<A>::bits(was_intact && over);
      clear_bits<A>(flags0, flags1, g, breaking);
      if (o.forward[k]) broke += std::popcount(breaking);
    }
    const F scale = kScaled ? slot_floats<A>(o.bond_scale, slot0, slot1) : F(1.0f);
    const BondTerms<F> terms = bond_terms_single<kContact, kEnergy, kScaled>(row, d, was_intact && !over, scale);
    sum_x += terms.per_length * d.ex;
    sum_y += terms.per_length * d.ey;
    if constexpr (kEnergy) {
      if (o.forward[k]) {
        energy.low = energy.low + SingleLanes<A>::low(terms.strain_energy) + SingleLanes<A>::low(terms.contact_energy);
        energy.high =
            energy.high + SingleLanes<A>::high(terms.strain_energy) + SingleLanes<A>::high(terms.contact_energy);
      }
    }
  }
  WideSum<A> fx, fy;
  fx.add(sum_x);
  fy.add(sum_y);
  fx.store(a.fields.fx.data() + i0);
  fy.store(a.fields.fy.data() + i0);
  if constexpr (kEnergy) {
    const B volume(a.law.volume);
    (energy.low * volume).store_unaligned(a.point_energy + i0);
    (energy.high * volume).store_unaligned(a.point_energy + i0 + B::size);
  }
}

// A step's opening on the points [begin, end) (open_points, simd_forces.hpp), and their
// displacements rounded for the bonds that read them.
template <class A>
double open_and_round(const StepOpening& o, Fields& f, std::size_t begin, std::size_t end, std::size_t& grip_cursor) {
  const double not_finite = open_points<A>(o, f, begin, end, grip_cursor);
  round_displacements(f, begin, end);
  return not_finite;
}

// Every bond from both of its ends, as simd_force_loop (simd_forces.hpp), with its
// opening; threads take whole batches of tiles, and the tiles left over from the last
// batch and the partial last tile go to the scalar reference.
template <class A, bool kContact, bool kPerBondStretch, bool kScaled, bool kEnergy>
std::int64_t simd_single_force_loop(const ForceArgs& a) {
  using S = SingleShape<A>;
  constexpr std::size_t T = S::T;
  Bonds& bonds = a.bonds;
  const std::int64_t full_tiles = std::int64_t(bonds.points / T);
  const std::int64_t begin = std::int64_t(a.tile_begin), end = std::min(std::int64_t(a.tile_end), full_tiles);
  const std::int64_t batches = std::max<std::int64_t>(end - begin, 0) / std::int64_t(S::tiles);
  const std::int64_t batched_end = begin + batches * std::int64_t(S::tiles);
  std::int64_t broke = 0;
  double not_finite = 0.0;
  StepOpening* const opening = a.opening;
  const std::int64_t zone = opening ? (opening->reach + std::int64_t(T) - 1) / std::int64_t(T) : 0;

#pragma omp parallel reduction(+ : broke, not_finite)
  {
    const SingleTables o(a);
    const std::int64_t threads = omp_get_num_threads(), id = omp_get_thread_num();
    const std::int64_t first = begin + std::int64_t(S::tiles) * (batches * id / threads),
                       last = begin + std::int64_t(S::tiles) * (batches * (id + 1) / threads);
    std::int64_t ahead = first, ahead_end = first;
    std::size_t grip_cursor = 0;
    if (opening) {
      const std::int64_t head = std::min(last, first + zone), tail = std::max(head, last - zone);
      const std::vector<GripPoint>& grip = *opening->grip_points;
      auto cursor_at = [&](std::int64_t tile) {
        return std::size_t(
            std::lower_bound(grip.begin(), grip.end(), std::size_t(tile) * T,
                             [](const GripPoint& p, std::size_t i) { return std::size_t(p.index) < i; }) -
            grip.begin());
      };
      // The last thread also opens the tiles after the batches.
      const std::size_t tail_end = id == threads - 1 ? a.point_end() : std::size_t(last) * T;
      grip_cursor = cursor_at(tail);
      not_finite += open_and_round<A>(*opening, a.fields, std::size_t(tail) * T, tail_end, grip_cursor);
      grip_cursor = cursor_at(first);
      not_finite += open_and_round<A>(*opening, a.fields, std::size_t(first) * T, std::size_t(head) * T, grip_cursor);
      ahead = head;
      ahead_end = tail;
#pragma omp barrier
    }
    for (std::int64_t t = first; t < last; t += std::int64_t(S::tiles)) {
      if (opening && ahead < std::min(ahead_end, t + std::int64_t(S::tiles) + zone)) {
        constexpr std::int64_t chunk = 4;
        const std::int64_t to = std::min(ahead_end, t + std::int64_t(S::tiles) + zone + chunk - 1);
        not_finite += open_and_round<A>(*opening, a.fields, std::size_t(ahead) * T, std::size_t(to) * T, grip_cursor);
        ahead = to;
      }
      for (std::size_t g = 0; g < T; g += S::lanes)
        single_batch<A, kContact, kPerBondStretch, kScaled, kEnergy>(a, o, std::size_t(t), g, broke);
    }
  }
  if (opening) opening->not_finite = not_finite;
  const std::size_t rest = std::max(std::size_t(batched_end) * T, a.point_begin());
  return broke + forces_single_scalar(a, rest, a.point_end());
}

template <class A>
std::int64_t simd_single_forces(const ForceArgs& a) {
  return with_options(a, [&](auto contact, auto stretch, auto scaled, auto energy) {
    constexpr bool c = decltype(contact)::value, w = decltype(stretch)::value, g = decltype(scaled)::value,
                   e = decltype(energy)::value;
    return simd_single_force_loop<A, c, w, g, e>(a);
  });
}

}  // namespace orthopd::kernels
