#include "orthopd/forces.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "force_kernels.hpp"

namespace orthopd {

KernelOptions kernel_options_for(const Bonds& bonds, bool contact_enabled, Isa isa, BondLayout layout) {
  const bool pairs = layout == BondLayout::pairs;
  if (pairs && bonds.backward_reach < 0) {  // a caller's error: not quietly the other layout
    throw std::invalid_argument("kernel_options_for: the pair bond layout needs points stored by rows in "
                                "column strips (Bonds::backward_reach >= 0), not Morton order");
  }
  return KernelOptions{contact_enabled, !bonds.break_q.empty(), isa, pairs};
}

namespace kernels {

namespace {

// The reference: one point at a time, its bonds in stencil order. The options are
// template parameters, so a scene that does not need a feature pays nothing for it.
template <bool kContact, bool kPerBondStretch, bool kEnergy>
std::int64_t force_loop(const ForceArgs& a, std::size_t begin, std::size_t end) {
  const Stencil& st = a.stencil;
  const BondLaw& law = a.law;
  Bonds& bonds = a.bonds;
  const double* ux = a.fields.ux.data();
  const double* uy = a.fields.uy.data();
  double* fx = a.fields.fx.data();
  double* fy = a.fields.fy.data();
  std::int64_t broke = 0;

  // Threads take whole tiles: the 8 points of a tile share their intact bytes, and two
  // threads updating bits of one byte would lose one of the updates. A vector kernel's
  // last partial tile (under 8 points) runs here without threads.
  const std::int64_t first_tile = std::int64_t(begin / Bonds::tile),
                     end_tile = std::int64_t((end + Bonds::tile - 1) / Bonds::tile);
#pragma omp parallel for schedule(static) reduction(+ : broke) if (end - begin > Bonds::tile)
  for (std::int64_t t = first_tile; t < end_tile; ++t)
  for (std::size_t i = std::max(begin, std::size_t(t) * Bonds::tile);
       i < std::min(end, std::size_t(t + 1) * Bonds::tile); ++i) {
    const double uxi = ux[i], uyi = uy[i];
    double sum_x = 0.0, sum_y = 0.0, energy = 0.0;
    for (std::size_t k = 0; k < bonds.family; ++k) {
      const std::size_t b = bonds.slot(i, k);
      const std::int32_t j = bonds.neighbor[b];
      if (j == std::int32_t(i)) continue;  // no bond at this offset
      const DeformedBond<double> d = deform(st.reference(k), ux[j] - uxi, uy[j] - uyi);
      const double break_q = kPerBondStretch ? bonds.break_q[b] : law.break_q[k];
      bool intact = bonds.is_intact(i, k);
      if (intact && breaks(d.q, break_q)) {
        bonds.set_intact(i, k, false);  // each end breaks its own half, from the same stretch
        intact = false;
        broke += st.forward[k];
      }
      double per_length = intact ? force_per_length(law.force_per_root[k], st.rest_root[k], d.root) : 0.0;
      // A pair's energy is counted once, at its forward end.
      if constexpr (kEnergy) {
        if (intact && st.forward[k]) {
          const double s = stretch(d, st.rest_root[k]);
          energy += bond_energy_coef(law.force_coef[k], st.length[k]) * s * s;
        }
      }
      if constexpr (kContact) {
        if (in_contact(d.q, law.contact_q[k])) {
          per_length -= contact_per_length(law.contact_coef[k], law.contact_ratio[k], d.root);
          if constexpr (kEnergy) {
            if (st.forward[k]) {
              const double gap = contact_gap(law.contact_dist[k], st.length[k], d);
              energy += contact_energy_coef(law.contact_coef[k]) * gap * gap;
            }
          }
        }
      }
      sum_x += per_length * d.ex;
      sum_y += per_length * d.ey;
    }
    fx[i] = sum_x;
    fy[i] = sum_y;
    if constexpr (kEnergy) a.point_energy[i] = energy * law.volume;
  }
  return broke;
}

}  // namespace

std::int64_t forces_scalar(const ForceArgs& a, std::size_t begin, std::size_t end) {
  if (begin >= end) return 0;
  return with_options(a, [&](auto contact, auto stretch, auto energy) {
    return force_loop<decltype(contact)::value, decltype(stretch)::value, decltype(energy)::value>(a, begin, end);
  });
}

void damage_scalar(const DamageArgs& a, std::size_t begin, std::size_t end) {
#pragma omp parallel for schedule(static) if (end - begin > Bonds::tile)
  for (std::int64_t ii = std::int64_t(begin); ii < std::int64_t(end); ++ii) {
    const std::size_t i = std::size_t(ii);
    double intact = 0;
    for (std::size_t k = 0; k < a.bonds.family; ++k) {
      if (a.bonds.is_intact(i, k)) intact += a.law.damage_weight[k];
    }
    a.phi[i] = a.damage_norm[i] > 0 ? 1.0 - intact / a.damage_norm[i] : 1.0;
  }
}

#if !ORTHOPD_X86_KERNELS
// Builds without the x86 variants never select them (available_isas()).
std::int64_t forces_sse2(const ForceArgs& a) { return forces_scalar(a, a.point_begin(), a.point_end()); }
std::int64_t forces_avx2(const ForceArgs& a) { return forces_scalar(a, a.point_begin(), a.point_end()); }
std::int64_t forces_avx512(const ForceArgs& a) { return forces_scalar(a, a.point_begin(), a.point_end()); }
void damage_sse2(const DamageArgs& a) { damage_scalar(a, 0, a.bonds.points); }
void damage_avx2(const DamageArgs& a) { damage_scalar(a, 0, a.bonds.points); }
void damage_avx512(const DamageArgs& a) { damage_scalar(a, 0, a.bonds.points); }
#endif

}  // namespace kernels

const char* bond_layout_name(const KernelOptions& opt) {
  return opt.isa == Isa::scalar ? "reference" : (opt.pairs ? "pairs" : "per-point");
}

namespace {
std::size_t ring_bytes(std::int32_t backward_reach, std::size_t planes) {
  const std::size_t w = kernels::pair_ring_width(backward_reach);
  return planes * ((w + Bonds::tile) * sizeof(double) * 2 + w / 8 + 2);  // fx, fy, bits
}
}  // namespace

std::size_t kernel_scratch_bytes(const KernelOptions& opt, const Bonds& bonds) {
  if (opt.isa == Isa::scalar || !opt.pairs || bonds.backward_reach < 0) return 0;
  return ring_bytes(bonds.backward_reach, bonds.family / 2);
}

namespace {
std::int32_t horizon_rows(const Stencil& st) {
  std::int32_t rows = 1;
  for (std::int32_t b : st.b) rows = std::max(rows, b < 0 ? -b : b);
  return rows;
}
}  // namespace

std::int32_t pair_strip_columns(const Stencil& st) {
  // A backward neighbour within the strip is at most `rows` strip rows and `rows` columns
  // back: i - j <= rows * (width + 1).
  const std::int32_t rows = horizon_rows(st);
  const std::size_t budget = l2_cache_bytes() / 2;
  std::int32_t width = 8;
  while (ring_bytes(rows * (width + 8 + 1), st.forward_offsets.size()) <= budget) width += 8;
  return width;
}

std::int32_t per_point_strip_columns(const Stencil& st) {
  const std::size_t rows = 2 * std::size_t(horizon_rows(st)) + 1;
  const std::size_t column_bytes = rows * 2 * sizeof(double);  // ux and uy
  const std::size_t width = (l2_cache_bytes() / 2) / column_bytes;
  return std::int32_t(std::max<std::size_t>(8, width / 8 * 8));
}

std::int32_t strip_columns_for(BondLayout layout, const Stencil& st) {
  return layout == BondLayout::pairs ? pair_strip_columns(st) : per_point_strip_columns(st);
}

std::int64_t compute_forces(const KernelOptions& opt, const Stencil& st, const BondLaw& law,
                            Bonds& bonds, Fields& fld, double* point_energy, std::optional<TileRange> tiles,
                            SlotBits bits, StepOpening* opening) {
  const TileRange range = tiles.value_or(TileRange{0, bonds.tiles});
  if (opening && (!fuses_step_opening(opt, false) || range.begin != 0 || range.end != bonds.tiles ||
                  !opening->grips || !opening->grip_points)) {
    throw std::invalid_argument(
        "compute_forces: a step's opening needs the per-point layout of a vector build on every tile, and the grips");
  }
  const kernels::ForceArgs a{st,
                             law,
                             bonds,
                             fld,
                             point_energy,
                             opt.contact,
                             opt.per_bond_stretch,
                             opt.pairs && bonds.backward_reach >= 0,
                             bits == SlotBits::both_ends,
                             range.begin,
                             range.end,
                             opening};
  switch (opt.isa) {
    case Isa::sse2: return kernels::forces_sse2(a);
    case Isa::avx2: return kernels::forces_avx2(a);
    case Isa::avx512: return kernels::forces_avx512(a);
    case Isa::scalar: break;
  }
  return kernels::forces_scalar(a, a.point_begin(), a.point_end());
}

void sync_backward_bits(const Stencil& st, Bonds& bonds, std::optional<TileRange> tiles) {
  const TileRange range = tiles.value_or(TileRange{0, bonds.tiles});
  const std::int64_t begin = std::int64_t(std::min(range.begin * Bonds::tile, bonds.points)),
                     end = std::int64_t(std::min(range.end * Bonds::tile, bonds.points));
  // Whole tiles per thread: the 8 points of a tile share their bytes.
#pragma omp parallel for schedule(static)
  for (std::int64_t t = std::int64_t(range.begin); t < std::int64_t(range.end); ++t) {
    for (std::int64_t i = std::max(begin, t * std::int64_t(Bonds::tile));
         i < std::min(end, (t + 1) * std::int64_t(Bonds::tile)); ++i) {
      for (std::size_t k = 0; k < bonds.family; ++k) {
        if (st.forward[k]) continue;
        const std::int32_t j = bonds.neighbor[bonds.slot(std::size_t(i), k)];
        if (j == i || j < begin) continue;  // no bond, or the pair is another rank's
        bonds.set_intact(std::size_t(i), k, bonds.is_intact(std::size_t(j), st.reverse[k]));
      }
    }
  }
}

void compute_damage(Isa isa, const Bonds& bonds, const BondLaw& law, const std::vector<double>& damage_norm,
                    std::vector<double>& phi) {
  phi.resize(bonds.points);
  const kernels::DamageArgs a{bonds, law, damage_norm, phi};
  switch (isa) {
    case Isa::sse2: return kernels::damage_sse2(a);
    case Isa::avx2: return kernels::damage_avx2(a);
    case Isa::avx512: return kernels::damage_avx512(a);
    case Isa::scalar: break;
  }
  kernels::damage_scalar(a, 0, bonds.points);
}

}  // namespace orthopd
