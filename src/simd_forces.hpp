#pragma once
// The vector builds of the force and damage kernels, written once over xsimd batches.
// Included by one translation unit per instruction set (forces_sse2.cpp, ...), each
// compiled with that set's flags and providing Lanes<A>, the three operations xsimd 8.1
// does not have: a gather through 32-bit indices, and masks to and from lane bits.
//
// A batch holds the k-th bond of N consecutive points of a tile (N = 8, 4 or 2). Every
// lane performs the scalar reference's operations in the scalar reference's order, so
// the results are the same bits; lanes without a bond (the slot points at its own point)
// see zero stretch and add exactly zero.

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdint>
#include <type_traits>
#include <vector>

#include <omp.h>

#include <xsimd/xsimd.hpp>

#include "force_kernels.hpp"
#include "orthopd/aligned_vector.hpp"
#include "orthopd/step_opening.hpp"

namespace orthopd::kernels {

template <class A>
struct Lanes;  // gather(base, idx), mask(bits), bits(mask): one specialisation per set

}  // namespace orthopd::kernels

namespace orthopd {
// The bit-level first guess of inverse_sqrt (law.hpp), lane by lane.
template <class A>
struct InverseSqrtGuess<xsimd::batch<double, A>> {
  using B = xsimd::batch<double, A>;
  using U = xsimd::batch<std::uint64_t, A>;
  static B of(const B& x) {
    const U bits = xsimd::bitwise_cast<U>(x);
    return xsimd::bitwise_cast<B>(U(inverse_sqrt_magic) - (bits >> 1));
  }
};

// deform's choice of path, lane by lane: a batch takes the short path alone when every
// lane is in the band, else both paths and a select.
template <class A>
struct LaneSelect<xsimd::batch<double, A>> {
  using B = xsimd::batch<double, A>;
  using M = xsimd::batch_bool<double, A>;
  static M between(const B& x, const B& low, const B& high) { return (x >= low) && (x <= high); }
  static bool all(const M& near) { return xsimd::all(near); }
  static B select(const M& near, const B& a, const B& b) { return xsimd::select(near, a, b); }
};
}  // namespace orthopd

namespace orthopd::kernels {

// The per-offset constants, packed one offset to a row and taken once per call: one base
// register instead of eight table pointers (the compiler spilled and reloaded those on
// every bond), and the kernels store intact bytes, which may alias anything, so nothing
// here may be reached through the shared tables.
struct OffsetConstants {
  double xi_x, xi_y, inv_length_sq, rest_root;
  double break_q, force_per_root, contact_q, contact_ratio, contact_coef;  // break_q: (1 + s0)^2
  double energy_coef, contact_energy_coef;  // law.hpp: bond_energy_coef, contact_energy_coef
  double contact_dist, length;              // for the contact gap d - l (energy only)
};

struct OffsetTables {
  std::vector<OffsetConstants> rows;
  const OffsetConstants* c;
  const double* bond_break_q;
  const std::uint8_t* forward;
  explicit OffsetTables(const ForceArgs& a) : rows(a.stencil.xi_x.size()) {
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Stencil& st = a.stencil;
      const BondLaw& law = a.law;
      rows[k] = {st.xi_x[k],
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
    c = rows.data();
    bond_break_q = a.bonds.break_q.data();
    forward = a.stencil.forward.data();
  }
};

// What one bond (the k-th of N points) adds to its point: the force density
// (per_length * e) and, with energy, the pair's strain energy and contact potential
// (which only its forward end adds).
template <class B>
struct BondTerms {
  B fx, fy, energy_bond, energy_contact;
  unsigned intact;  // lane bits after this step
};

// The bond law on the k-th bonds of the N points from lane i0 on: stretch, breaking
// (the intact bits of this (tile, offset) byte, from bit g on), force and energy. With
// kWriteBits false the bits are read only and nothing is counted (a pair kernel's halo).
template <class A, bool kContact, bool kPerBondStretch, bool kEnergy, bool kWriteBits = true>
inline BondTerms<xsimd::batch<double, A>> bond_terms(const OffsetTables& o, std::size_t k, std::size_t slot,
                                                     std::size_t g, const xsimd::batch<double, A>& uxj,
                                                     const xsimd::batch<double, A>& uyj,
                                                     const xsimd::batch<double, A>& uxi,
                                                     const xsimd::batch<double, A>& uyi, std::uint8_t& flags,
                                                     std::int64_t& broke) {
  using B = xsimd::batch<double, A>;
  constexpr unsigned all_lanes = (1u << B::size) - 1;
  const OffsetConstants& row = o.c[k];
  const ReferenceBond<B> reference{B(row.xi_x), B(row.xi_y), B(row.inv_length_sq)};
  const DeformedBond<B> d = deform(reference, uxj - uxi, uyj - uyi);
  const B break_q = kPerBondStretch ? B::load_unaligned(o.bond_break_q + slot) : B(row.break_q);
  std::atomic_ref<std::uint8_t> shared_flags(flags);  // a pair kernel's halo reads it from the other thread
  const unsigned bits = shared_flags.load(std::memory_order_relaxed);
  const auto was_intact = Lanes<A>::mask((bits >> g) & all_lanes);
  const auto over = breaks(d.q, break_q);
  if constexpr (kWriteBits) {
    if (xsimd::any(was_intact && over)) [[unlikely]] {
      const unsigned breaking = Lanes<A>::bits(was_intact && over);
      shared_flags.store(std::uint8_t(bits & ~(breaking << g)), std::memory_order_relaxed);
      if (o.forward[k]) broke += std::popcount(breaking);
    }
  }
  const auto is_intact = was_intact && !over;
  const B rest_root(row.rest_root);
  B per_length = xsimd::select(is_intact, force_per_length(B(row.force_per_root), rest_root, d.root), B(0.0));
  BondTerms<B> out{B(0.0), B(0.0), B(0.0), B(0.0), Lanes<A>::bits(is_intact)};
  if constexpr (kEnergy) {
    const B s = stretch(d, rest_root);
    out.energy_bond = xsimd::select(is_intact, B(row.energy_coef) * s * s, B(0.0));
  }
  // A batch with every lane in deform's band is farther apart than d <= 0.9 L everywhere.
  if constexpr (kContact) {
    if (!d.near) [[unlikely]] {
      const auto close = in_contact(d.q, B(row.contact_q));
      per_length = xsimd::select(
          close, per_length - contact_per_length(B(row.contact_coef), B(row.contact_ratio), d.root), per_length);
      if constexpr (kEnergy) {
        const B gap = contact_gap(B(row.contact_dist), B(row.length), d);
        out.energy_contact = xsimd::select(close, B(row.contact_energy_coef) * gap * gap, B(0.0));
      }
    }
  }
  out.fx = per_length * d.ex;
  out.fy = per_length * d.ey;
  return out;
}

// The neighbours' displacements of the k-th bonds: one load when they are consecutive
// points, else lane by lane.
template <class A>
inline void neighbour_displacements(const double* ux, const double* uy, const std::int32_t* neighbor,
                                    std::int32_t run_start, std::size_t g, xsimd::batch<double, A>& uxj,
                                    xsimd::batch<double, A>& uyj) {
  using B = xsimd::batch<double, A>;
  if (run_start >= 0) {
    uxj = B::load_unaligned(ux + run_start + g);
    uyj = B::load_unaligned(uy + run_start + g);
  } else {
    uxj = Lanes<A>::gather(ux, neighbor);
    uyj = Lanes<A>::gather(uy, neighbor);
  }
}

// A step's opening (StepOpening) on the points [begin, end): each point kicked and moved
// (a batch at a time, the rest of a partial tile one by one), then the grip points among them
// prescribed, from grip_cursor on (the first grip point at or after begin, left at the
// first after end). Returns the sum of the closed velocities' finiteness terms (0 when
// all are finite).
template <class A>
double open_points(const StepOpening& o, Fields& f, std::size_t begin, std::size_t end, std::size_t& grip_cursor) {
  using B = xsimd::batch<double, A>;
  constexpr std::size_t N = B::size;
  double* const ux = f.ux.data();
  double* const uy = f.uy.data();
  double* const vx = f.vx.data();
  double* const vy = f.vy.data();
  const double* const fx = f.fx.data();
  const double* const fy = f.fy.data();
  const B kick(o.kick), dt(o.dt);
  B not_finite(0.0);
  std::size_t i = begin;
  for (; i + N <= end; i += N) {
    B bvx = B::load_unaligned(vx + i), bvy = B::load_unaligned(vy + i);
    B bux = B::load_unaligned(ux + i), buy = B::load_unaligned(uy + i);
    const B bfx = B::load_unaligned(fx + i), bfy = B::load_unaligned(fy + i);
    if (o.closes_last_step) {
      not_finite += kick_kick_drift(bvx, bvy, bux, buy, bfx, bfy, kick, dt);
    } else {
      kick_and_drift(bvx, bvy, bux, buy, bfx, bfy, kick, dt);
    }
    bvx.store_unaligned(vx + i);
    bvy.store_unaligned(vy + i);
    bux.store_unaligned(ux + i);
    buy.store_unaligned(uy + i);
  }
  double rest = 0.0;
  for (; i < end; ++i) {
    if (o.closes_last_step) {
      rest += kick_kick_drift(vx[i], vy[i], ux[i], uy[i], fx[i], fy[i], o.kick, o.dt);
    } else {
      kick_and_drift(vx[i], vy[i], ux[i], uy[i], fx[i], fy[i], o.kick, o.dt);
    }
  }
  const std::vector<GripPoint>& grip = *o.grip_points;
  for (; grip_cursor < grip.size() && std::size_t(grip[grip_cursor].index) < end; ++grip_cursor) {
    o.grips->hold(grip[grip_cursor], o.grip_u, o.grip_v, f);
  }
  alignas(64) double lanes[N];
  not_finite.store_aligned(lanes);
  for (double lane : lanes) rest += lane;
  return rest;
}

// Per-point layout: every bond computed from both of its ends, each point summing its
// own slots. Works in any storage order.
//
// With a step's opening, a point is opened before the first tile whose bonds read it:
// tile t reads points within the reach, that is the tiles up to `zone` either side. Each
// thread opens its first and last `zone` tiles (which its neighbours' threads read) before
// a barrier, and the others `zone` tiles ahead of the tile it computes; every point is
// still opened before its own old force is overwritten.
template <class A, bool kContact, bool kPerBondStretch, bool kEnergy>
std::int64_t simd_force_loop(const ForceArgs& a) {
  using B = xsimd::batch<double, A>;
  constexpr std::size_t N = B::size, T = Bonds::tile;
  static_assert(T % N == 0);
  Bonds& bonds = a.bonds;
  const std::int64_t full_tiles = std::int64_t(bonds.points / T);
  const std::int64_t begin = std::int64_t(a.tile_begin), end = std::min(std::int64_t(a.tile_end), full_tiles);
  std::int64_t broke = 0;
  double not_finite = 0.0;
  StepOpening* const opening = a.opening;
  const std::int64_t zone = opening ? (opening->reach + std::int64_t(T) - 1) / std::int64_t(T) : 0;

#pragma omp parallel reduction(+ : broke, not_finite)
  {
  // Thread-local copies: the compiler would reload shared ones after every byte store.
  const std::size_t K = bonds.family;
  const OffsetTables o(a);
  const double* const ux = a.fields.ux.data();
  const double* const uy = a.fields.uy.data();
  double* const fx = a.fields.fx.data();
  double* const fy = a.fields.fy.data();
  double* const point_energy = a.point_energy;
  const std::int32_t* const neighbors = bonds.neighbor.data();
  const std::int32_t* const runs = bonds.run_start.data();
  std::uint8_t* const flags_of = bonds.intact.data();
  const double volume = a.law.volume;
  // Contiguous ranges of tiles, as a static schedule gives.
  const std::int64_t threads = omp_get_num_threads(), id = omp_get_thread_num();
  const std::int64_t tiles = std::max<std::int64_t>(end - begin, 0);
  const std::int64_t first = begin + tiles * id / threads, last = begin + tiles * (id + 1) / threads;
  std::int64_t ahead = first, ahead_end = first;  // the tiles the loop opens as it goes
  std::size_t grip_cursor = 0;
  if (opening) {
    const std::int64_t head = std::min(last, first + zone), tail = std::max(head, last - zone);
    const std::vector<GripPoint>& grip = *opening->grip_points;
    auto cursor_at = [&](std::int64_t tile) {
      return std::size_t(std::lower_bound(grip.begin(), grip.end(), std::size_t(tile) * T,
                                          [](const GripPoint& p, std::size_t i) { return std::size_t(p.index) < i; }) -
                         grip.begin());
    };
    // The last thread also opens the partial tile after the full ones.
    const std::size_t tail_end = id == threads - 1 ? a.point_end() : std::size_t(last) * T;
    grip_cursor = cursor_at(tail);
    not_finite += open_points<A>(*opening, a.fields, std::size_t(tail) * T, tail_end, grip_cursor);
    grip_cursor = cursor_at(first);
    not_finite += open_points<A>(*opening, a.fields, std::size_t(first) * T, std::size_t(head) * T, grip_cursor);
    ahead = head;
    ahead_end = tail;
#pragma omp barrier
  }
  for (std::int64_t t = first; t < last; ++t) {
    if (opening && ahead < std::min(ahead_end, t + 1 + zone)) {
      // A few tiles at once: fewer calls, and the same tiles are opened either way.
      constexpr std::int64_t chunk = 4;
      const std::int64_t to = std::min(ahead_end, t + 1 + zone + chunk - 1);
      not_finite += open_points<A>(*opening, a.fields, std::size_t(ahead) * T, std::size_t(to) * T, grip_cursor);
      ahead = to;
    }
    for (std::size_t g = 0; g < T; g += N) {
      const std::size_t i0 = std::size_t(t) * T + g;
      const B uxi = B::load_unaligned(ux + i0), uyi = B::load_unaligned(uy + i0);
      B sum_x(0.0), sum_y(0.0), energy(0.0);
      for (std::size_t k = 0; k < K; ++k) {
        const std::size_t slot = (std::size_t(t) * K + k) * T + g;
        B uxj, uyj;
        neighbour_displacements<A>(ux, uy, neighbors + slot, runs[std::size_t(t) * K + k], g, uxj, uyj);
        const BondTerms<B> b = bond_terms<A, kContact, kPerBondStretch, kEnergy>(
            o, k, slot, g, uxj, uyj, uxi, uyi, flags_of[std::size_t(t) * K + k], broke);
        sum_x += b.fx;
        sum_y += b.fy;
        if constexpr (kEnergy) {
          if (o.forward[k]) energy = energy + b.energy_bond + b.energy_contact;
        }
      }
      sum_x.store_unaligned(fx + i0);
      sum_y.store_unaligned(fy + i0);
      if constexpr (kEnergy) (energy * B(volume)).store_unaligned(point_energy + i0);
    }
  }
  }
  if (opening) opening->not_finite = not_finite;
  // The last, partial tile.
  return broke + forces_scalar(a, std::max(std::size_t(full_tiles) * T, a.point_begin()), a.point_end());
}

// Pair layout, for points stored by rows in column strips (Bonds::backward_reach >= 0).
// Each pair is computed once, at its forward end, into a ring of the last W points' pair
// terms (W > backward_reach, so it stays in L2); a point then sums its slots in stencil
// order: its forward pairs from its own ring entries, its backward ones as minus its
// neighbours' (the pair seen from j is -e, the same bits negated), or, for a neighbour
// outside the ring (in another strip, or before the tiles asked for), computed from this
// end as the per-point layout does. The backward slots' intact bits are copied from the
// pair's, so every slot keeps its state as in the per-point layout; with SlotBits
// forward_ends (steps nobody reads the bits on) the copy is skipped, and
// sync_backward_bits does it later. A pair's energy belongs to its forward end, so
// pass 1 sums it and the ring holds forces and bits only.
//
// Threads take contiguous ranges of the tiles asked for (all, or a rank's); each first
// recomputes, read-only, the pairs of the backward_reach points before its range (its
// halo) into its own ring.
struct PairRing {
  std::size_t width = 0, mask = 0, planes = 0;
  AlignedVector<double> fx, fy;      // [plane][width + tile]
  std::vector<std::uint8_t> intact;  // [plane][width/8 + 2] bits

  void reserve(std::int32_t reach, std::size_t forward_offsets) {
    const std::size_t w = pair_ring_width(reach);
    if (w != width || planes != forward_offsets) {
      width = w;
      mask = w - 1;
      planes = forward_offsets;
      // One tile past the end mirrors the first, so any 8 consecutive entries are one load.
      const std::size_t stride = w + Bonds::tile;
      fx.assign(planes * stride, 0.0);
      fy.assign(planes * stride, 0.0);
      intact.assign(planes * (w / 8 + 2), 0);
    }
  }
  std::size_t stride() const { return width + Bonds::tile; }
  std::size_t bit_stride() const { return width / 8 + 2; }
};

template <class A, bool kContact, bool kPerBondStretch, bool kEnergy>
std::int64_t simd_pair_loop(const ForceArgs& a) {
  using B = xsimd::batch<double, A>;
  constexpr std::size_t N = B::size, T = Bonds::tile;
  constexpr unsigned all_lanes = (1u << N) - 1;
  Bonds& bonds = a.bonds;
  const Stencil& st = a.stencil;
  const std::int64_t full_tiles = std::int64_t(bonds.points / T);
  const std::int64_t begin = std::int64_t(a.tile_begin), end = std::min(std::int64_t(a.tile_end), full_tiles);
  std::int64_t broke = 0;

#pragma omp parallel reduction(+ : broke)
  {
    thread_local PairRing ring;
    ring.reserve(bonds.backward_reach, st.forward_offsets.size());
    const std::size_t K = bonds.family;
    const std::size_t forward_count = st.forward_offsets.size();
    const std::uint16_t* const forward_list = st.forward_offsets.data();
    double* const point_energy = a.point_energy;
    const std::int64_t threads = omp_get_num_threads(), id = omp_get_thread_num();
    const std::int64_t tiles = std::max<std::int64_t>(end - begin, 0);
    const std::int64_t first = begin + tiles * id / threads, last = begin + tiles * (id + 1) / threads;
    const std::int64_t reach = bonds.backward_reach;
    // The ring holds pairs of this range's points only: a backward neighbour before it
    // (another rank's) is computed from this end, like one in another strip.
    const std::int64_t range_start = begin * std::int64_t(T);
    const std::int64_t halo_tiles = (reach + std::int64_t(T) - 1) / std::int64_t(T);
    // Plain pointers: the compiler must not reload them after every byte store.
    const std::size_t stride = ring.stride(), bit_stride = ring.bit_stride(), width = ring.width,
                      ring_mask = ring.mask;
    double* const ring_fx = ring.fx.data();
    double* const ring_fy = ring.fy.data();
    std::uint8_t* const ring_intact = ring.intact.data();
    const double* const ux = a.fields.ux.data();
    const double* const uy = a.fields.uy.data();
    double* const fx = a.fields.fx.data();
    double* const fy = a.fields.fy.data();
    const std::int32_t* const neighbors = bonds.neighbor.data();
    const std::int32_t* const runs = bonds.run_start.data();
    std::uint8_t* const flags_of = bonds.intact.data();
    const std::uint16_t* const plane_of = st.pair_plane.data();
    const std::uint8_t* const forward = st.forward.data();
    const double volume = a.law.volume;
    const bool copy_bits = a.backward_bits;
    const OffsetTables o(a);
    // Each forward offset's bits after this step. A local buffer: kept in the thread_local
    // ring, the compiler must assume its stores may alias the ring's other members.
    std::vector<unsigned> tile_intact(forward_count);
    unsigned* const after = tile_intact.data();

    // Pass 1 on one tile: its forward pairs into the ring, and their energy (not for the
    // halo, whose points another thread owns).
    auto compute_pairs = [&](std::int64_t t, auto write_bits) {
      constexpr bool kWrite = decltype(write_bits)::value, kTileEnergy = kEnergy && kWrite;
      const std::size_t pos = (std::size_t(t) * T) & ring_mask;  // a multiple of the tile
      for (std::size_t g = 0; g < T; g += N) {
        const std::size_t i0 = std::size_t(t) * T + g;
        const B uxi = B::load_unaligned(ux + i0), uyi = B::load_unaligned(uy + i0);
        B energy(0.0);
        for (std::size_t f = 0; f < forward_count; ++f) {
          const std::size_t k = forward_list[f];
          const std::size_t slot = (std::size_t(t) * K + k) * T + g;
          B uxj, uyj;
          neighbour_displacements<A>(ux, uy, neighbors + slot, runs[std::size_t(t) * K + k], g, uxj, uyj);
          const BondTerms<B> b = bond_terms<A, kContact, kPerBondStretch, kTileEnergy, kWrite>(
              o, k, slot, g, uxj, uyj, uxi, uyi, flags_of[std::size_t(t) * K + k], broke);
          const std::size_t at = std::size_t(plane_of[k]) * stride + pos + g;
          b.fx.store_unaligned(ring_fx + at);
          b.fy.store_unaligned(ring_fy + at);
          if (pos == 0) {  // the mirror past the end
            b.fx.store_unaligned(ring_fx + at + width);
            b.fy.store_unaligned(ring_fy + at + width);
          }
          if constexpr (kTileEnergy) energy = energy + b.energy_bond + b.energy_contact;
          after[f] = (g == 0 ? 0u : after[f]) | (b.intact << g);
        }
        if constexpr (kTileEnergy) (energy * B(volume)).store_unaligned(point_energy + i0);
      }
      for (std::size_t f = 0; f < forward_count; ++f) {
        std::uint8_t* bits = ring_intact + std::size_t(plane_of[forward_list[f]]) * bit_stride;
        bits[pos / 8] = std::uint8_t(after[f]);
        if (pos == 0) bits[width / 8] = std::uint8_t(after[f]);
      }
    };

    for (std::int64_t t = std::max<std::int64_t>(begin, first - halo_tiles); t < first; ++t) {
      compute_pairs(t, std::false_type{});
    }
    for (std::int64_t t = first; t < last; ++t) {
      compute_pairs(t, std::true_type{});
      // Pass 2: each point sums its slots in stencil order.
      for (std::size_t g = 0; g < T; g += N) {
        const std::size_t i0 = std::size_t(t) * T + g;
        B sum_x(0.0), sum_y(0.0);
        for (std::size_t k = 0; k < K; ++k) {
          const std::size_t p = std::size_t(plane_of[k]) * stride;
          if (forward[k]) {
            const std::size_t r = p + (i0 & ring_mask);
            sum_x += B::load_unaligned(ring_fx + r);
            sum_y += B::load_unaligned(ring_fy + r);
            continue;
          }
          const std::size_t slot = (std::size_t(t) * K + k) * T + g;
          const std::int32_t* neighbor = neighbors + slot;
          const std::int32_t run_start = runs[std::size_t(t) * K + k];
          // A neighbour in another strip is not in the ring: this end computes the bond
          // itself, from the same displacements, so both halves see the same stretch.
          bool in_ring = true;
          if (run_start >= 0) {
            const std::int64_t back = std::int64_t(i0) - (std::int64_t(run_start) + std::int64_t(g));
            in_ring = back > 0 && back <= reach && std::int64_t(run_start) + std::int64_t(g) >= range_start;
          } else {
            for (std::size_t lane = 0; lane < N; ++lane) {
              const std::int64_t i = std::int64_t(i0 + lane), back = i - neighbor[lane];
              in_ring = in_ring && (back == 0 || (back > 0 && back <= reach && neighbor[lane] >= range_start));  // 0: no bond
            }
          }
          if (!in_ring) {
            const B uxi = B::load_unaligned(ux + i0), uyi = B::load_unaligned(uy + i0);
            B uxj, uyj;
            neighbour_displacements<A>(ux, uy, neighbor, run_start, g, uxj, uyj);
            const BondTerms<B> b = bond_terms<A, kContact, kPerBondStretch, false>(
                o, k, slot, g, uxj, uyj, uxi, uyi, flags_of[std::size_t(t) * K + k], broke);
            sum_x += b.fx;
            sum_y += b.fy;
            continue;
          }
          const std::uint8_t* ring_bits = ring_intact + std::size_t(plane_of[k]) * bit_stride;
          unsigned mu = 0;
          B fx_j, fy_j;
          if (run_start >= 0) {
            const std::size_t r = std::size_t(run_start + std::int32_t(g)) & ring_mask;
            fx_j = B::load_unaligned(ring_fx + p + r);
            fy_j = B::load_unaligned(ring_fy + p + r);
            if (copy_bits) {
              const unsigned two_bytes = unsigned(ring_bits[r / 8]) | (unsigned(ring_bits[r / 8 + 1]) << 8);
              mu = (two_bytes >> (r % 8)) & all_lanes;
            }
          } else {
            alignas(64) double lx[N], ly[N];
            for (std::size_t lane = 0; lane < N; ++lane) {
              const std::int32_t j = neighbor[lane];
              const bool bond = j != std::int32_t(i0 + lane);  // else no bond: adds nothing
              const std::size_t r = std::size_t(j) & ring_mask;
              lx[lane] = bond ? ring_fx[p + r] : 0.0;
              ly[lane] = bond ? ring_fy[p + r] : 0.0;
              if (copy_bits && bond && ((ring_bits[r / 8] >> (r % 8)) & 1u)) mu |= 1u << lane;
            }
            fx_j = B::load_aligned(lx);
            fy_j = B::load_aligned(ly);
          }
          sum_x -= fx_j;
          sum_y -= fy_j;
          // This end's half of the pair takes the pair's state (or, with forward_ends
          // bits, keeps its old one until sync_backward_bits).
          if (copy_bits) {
            std::uint8_t& flags = flags_of[std::size_t(t) * K + k];
            flags = std::uint8_t((flags & ~(all_lanes << g)) | (mu << g));
          }
        }
        sum_x.store_unaligned(fx + i0);
        sum_y.store_unaligned(fy + i0);
      }
    }
  }
  // The last, partial tile: its points' backward pairs are recomputed there, with the
  // same result, and its forward pairs have no neighbour after it in the full tiles.
  return broke + forces_scalar(a, std::max(std::size_t(full_tiles) * T, a.point_begin()), a.point_end());
}

template <class A>
std::int64_t simd_forces(const ForceArgs& a) {
  return with_options(a, [&](auto contact, auto stretch, auto energy) {
    constexpr bool c = decltype(contact)::value, w = decltype(stretch)::value, e = decltype(energy)::value;
    return a.pairs ? simd_pair_loop<A, c, w, e>(a) : simd_force_loop<A, c, w, e>(a);
  });
}

// phi = 1 - sum_k mu_k w_k V / sum_k w_k V, the k-th bonds of N points at a time.
template <class A>
void simd_damage(const DamageArgs& a) {
  using B = xsimd::batch<double, A>;
  constexpr std::size_t N = B::size, T = Bonds::tile;
  constexpr unsigned all_lanes = (1u << N) - 1;
  const std::size_t K = a.bonds.family;
  const std::uint8_t* intact = a.bonds.intact.data();
  const std::int64_t full_tiles = std::int64_t(a.bonds.points / T);
#pragma omp parallel for schedule(static)
  for (std::int64_t t = 0; t < full_tiles; ++t) {
    for (std::size_t g = 0; g < T; g += N) {
      B sum(0.0);
      for (std::size_t k = 0; k < K; ++k) {
        const auto mu = Lanes<A>::mask((intact[std::size_t(t) * K + k] >> g) & all_lanes);
        sum = xsimd::select(mu, sum + B(a.law.damage_weight[k]), sum);
      }
      const std::size_t i0 = std::size_t(t) * T + g;
      const B norm = B::load_unaligned(a.damage_norm.data() + i0);
      xsimd::select(norm > B(0.0), B(1.0) - sum / norm, B(1.0)).store_unaligned(a.phi.data() + i0);
    }
  }
  damage_scalar(a, std::size_t(full_tiles) * T, a.bonds.points);
}

}  // namespace orthopd::kernels
