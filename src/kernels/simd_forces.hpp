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
#include <bit>
#include <cstdint>
#include <vector>

#include <omp.h>

#include <xsimd/xsimd.hpp>

#include "orthopd/kernels/step_opening.hpp"
#include "kernels/force_kernels.hpp"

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

// The per-offset constants (law.hpp: OffsetLaw), packed one offset to a row and taken
// once per call: one base register instead of eight table pointers (the compiler spilled
// and reloaded those on every bond), and the kernels store intact bytes, which may alias
// anything, so nothing here may be reached through the shared tables.
struct OffsetTables {
  std::vector<OffsetLaw> rows;
  const OffsetLaw* c;
  const double* bond_break_q;
  const double* bond_scale;
  const std::uint8_t* forward;
  explicit OffsetTables(const ForceArgs& a) : rows(offset_laws(a.law, a.stencil)) {
    c = rows.data();
    bond_break_q = a.bonds.break_q.data();
    bond_scale = a.bonds.stiffness_scale.data();
    forward = a.stencil.forward.data();
  }
};

// What one bond (the k-th of N points) adds to its point: the force density
// (per_length * e) and, with energy, the pair's strain energy and contact potential
// (which only its forward end adds).
template <class B>
struct BondForce {
  B fx, fy, energy_bond, energy_contact;
};

// The bond law on the k-th bonds of the N points from lane i0 on: stretch, breaking
// (the intact bits of this (tile, offset) byte, from bit g on), then bond_terms (law.hpp).
template <class A, bool kContact, bool kPerBondStretch, bool kScaled, bool kEnergy>
[[gnu::always_inline]] inline BondForce<xsimd::batch<double, A>> bond_force(
    const OffsetTables& o, std::size_t k, std::size_t slot, std::size_t g, const xsimd::batch<double, A>& uxj,
    const xsimd::batch<double, A>& uyj, const xsimd::batch<double, A>& uxi, const xsimd::batch<double, A>& uyi,
    std::uint8_t& flags, std::int64_t& broke) {
  using B = xsimd::batch<double, A>;
  constexpr unsigned all_lanes = (1u << B::size) - 1;
  const OffsetLaw& row = o.c[k];
  const ReferenceBond<B> reference{B(row.xi_x), B(row.xi_y), B(row.inv_length_sq)};
  const DeformedBond<B> d = deform(reference, uxj - uxi, uyj - uyi);
  const B break_q = kPerBondStretch ? B::load_unaligned(o.bond_break_q + slot) : B(row.break_q);
  const unsigned bits = flags;
  const auto was_intact = Lanes<A>::mask((bits >> g) & all_lanes);
  const auto over = breaks(d.q, break_q);
  if (xsimd::any(was_intact && over)) [[unlikely]] {
    const unsigned breaking = Lanes<A>::bits(was_intact && over);
    flags = std::uint8_t(bits & ~(breaking << g));
    if (o.forward[k]) broke += std::popcount(breaking);
  }
  const B scale = kScaled ? B::load_unaligned(o.bond_scale + slot) : B(1.0);
  const BondTerms<B> terms = bond_terms<kContact, kEnergy, kScaled>(row, d, was_intact && !over, scale);
  BondForce<B> out;
  out.fx = terms.per_length * d.ex;
  out.fy = terms.per_length * d.ey;
  out.energy_bond = terms.strain_energy;
  out.energy_contact = terms.contact_energy;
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

// Every bond computed from both of its ends, each point summing its own slots. Works in
// any storage order.
//
// With a step's opening, a point is opened before the first tile whose bonds read it:
// tile t reads points within the reach, that is the tiles up to `zone` either side. Each
// thread opens its first and last `zone` tiles (which its neighbours' threads read) before
// a barrier, and the others `zone` tiles ahead of the tile it computes; every point is
// still opened before its own old force is overwritten.
template <class A, bool kContact, bool kPerBondStretch, bool kScaled, bool kEnergy>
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
        return std::size_t(
            std::lower_bound(grip.begin(), grip.end(), std::size_t(tile) * T,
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
          const BondForce<B> b = bond_force<A, kContact, kPerBondStretch, kScaled, kEnergy>(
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

template <class A>
std::int64_t simd_forces(const ForceArgs& a) {
  return with_options(a, [&](auto contact, auto stretch, auto scaled, auto energy) {
    constexpr bool c = decltype(contact)::value, w = decltype(stretch)::value, g = decltype(scaled)::value,
                   e = decltype(energy)::value;
    return simd_force_loop<A, c, w, g, e>(a);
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
  const std::int64_t full_tiles = std::int64_t(std::min(a.tiles.end, a.bonds.points / T));
#pragma omp parallel for schedule(static)
  for (std::int64_t t = std::int64_t(a.tiles.begin); t < full_tiles; ++t) {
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
  // The last partial tile, when it is among a's.
  damage_scalar(a, std::max(std::size_t(full_tiles), a.tiles.begin) * T, std::min(a.tiles.end * T, a.bonds.points));
}

}  // namespace orthopd::kernels
