#include "orthopd/kernels/forces.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <omp.h>

#include "kernels/force_kernels.hpp"

namespace orthopd {

KernelOptions kernel_options_for(const Bonds& bonds, bool contact_enabled, Isa isa, Precision precision) {
  return KernelOptions{contact_enabled, !bonds.break_q.empty(), !bonds.stiffness_scale.empty(),
                       precision == Precision::mixed, isa};
}

namespace kernels {

namespace {

// The reference: one point at a time, its bonds in stencil order. The options are
// template parameters, so a scene that does not need a feature pays nothing for it.
template <bool kContact, bool kPerBondStretch, bool kScaled, bool kEnergy>
std::int64_t force_loop(const ForceArgs& a, std::size_t begin, std::size_t end) {
  const Stencil& st = a.stencil;
  const BondLaw& law = a.law;
  Bonds& bonds = a.bonds;
  const double* ux = a.fields.ux.data();
  const double* uy = a.fields.uy.data();
  double* fx = a.fields.fx.data();
  double* fy = a.fields.fy.data();
  const std::vector<OffsetLaw> rows = offset_laws(law, st);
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
        const double break_q = kPerBondStretch ? bonds.break_q[b] : rows[k].break_q;
        bool intact = bonds.is_intact(i, k);
        if (intact && breaks(d.q, break_q)) {
          bonds.set_intact(i, k, false);  // each end breaks its own half, from the same stretch
          intact = false;
          broke += st.forward[k];
        }
        const double scale = kScaled ? bonds.stiffness_scale[b] : 1.0;
        const BondTerms<double> terms = bond_terms<kContact, kEnergy, kScaled>(rows[k], d, intact, scale);
        // A pair's energy is counted once, at its forward end.
        if constexpr (kEnergy) {
          if (st.forward[k]) energy = energy + terms.strain_energy + terms.contact_energy;
        }
        sum_x += terms.per_length * d.ex;
        sum_y += terms.per_length * d.ey;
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
  return with_options(a, [&](auto contact, auto stretch, auto scaled, auto energy) {
    return force_loop<decltype(contact)::value, decltype(stretch)::value, decltype(scaled)::value,
                      decltype(energy)::value>(a, begin, end);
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
std::int64_t forces_single_sse2(const ForceArgs& a) { return forces_single_scalar(a, a.point_begin(), a.point_end()); }
std::int64_t forces_single_avx2(const ForceArgs& a) { return forces_single_scalar(a, a.point_begin(), a.point_end()); }
std::int64_t forces_single_avx512(const ForceArgs& a) {
  return forces_single_scalar(a, a.point_begin(), a.point_end());
}
void damage_sse2(const DamageArgs& a) { damage_scalar(a, 0, a.bonds.points); }
void damage_avx2(const DamageArgs& a) { damage_scalar(a, 0, a.bonds.points); }
void damage_avx512(const DamageArgs& a) { damage_scalar(a, 0, a.bonds.points); }
#endif

}  // namespace kernels

const char* bond_layout_name(const KernelOptions& opt) { return opt.isa == Isa::scalar ? "reference" : "per-point"; }

namespace {
std::int32_t horizon_rows(const Stencil& st) {
  std::int32_t rows = 1;
  for (std::int32_t b : st.b) rows = std::max(rows, b < 0 ? -b : b);
  return rows;
}
}  // namespace

std::int32_t per_point_strip_columns(const Stencil& st) {
  const std::size_t rows = 2 * std::size_t(horizon_rows(st)) + 1;
  const std::size_t column_bytes = rows * 2 * sizeof(double);  // ux and uy
  const std::size_t width = (l2_cache_bytes() / 2) / column_bytes;
  return std::int32_t(std::max<std::size_t>(8, width / 8 * 8));
}

namespace {
// The mixed-precision kernel: the single-precision displacements first, each thread rounding
// its share, unless the step's opening writes them as it moves the points.
std::int64_t single_precision_forces(Isa isa, const kernels::ForceArgs& a) {
  Fields& f = a.fields;
  if (f.ux_single.size() != f.size()) {
    f.ux_single.resize(f.size());
    f.uy_single.resize(f.size());
  }
  if (!a.opening) {
#pragma omp parallel
    {
      const std::size_t n = f.size(), threads = std::size_t(omp_get_num_threads()),
                        id = std::size_t(omp_get_thread_num());
      round_displacements(f, n * id / threads, n * (id + 1) / threads);
    }
  }
  switch (isa) {
    case Isa::sse2: return kernels::forces_single_sse2(a);
    case Isa::avx2: return kernels::forces_single_avx2(a);
    case Isa::avx512: return kernels::forces_single_avx512(a);
    case Isa::scalar: break;
  }
  return kernels::forces_single_scalar(a, a.point_begin(), a.point_end());
}
}  // namespace

std::int64_t compute_forces(const KernelOptions& opt, const Stencil& st, const BondLaw& law, Bonds& bonds, Fields& fld,
                            double* point_energy, std::optional<TileRange> tiles, StepOpening* opening) {
  const TileRange range = tiles.value_or(TileRange{0, bonds.tiles});
  if (opening && (!steps_opened_in_force_pass(opt, false) || range.begin != 0 || range.end != bonds.tiles ||
                  !opening->grips || !opening->grip_points)) {
    throw std::invalid_argument("compute_forces: a step's opening needs a vector build on every tile, and the grips");
  }
  const kernels::ForceArgs a{
      st,          law,       bonds,  fld, point_energy, opt.contact, opt.per_bond_stretch, opt.per_bond_stiffness,
      range.begin, range.end, opening};
  if (opt.single_bonds) return single_precision_forces(opt.isa, a);
  switch (opt.isa) {
    case Isa::sse2: return kernels::forces_sse2(a);
    case Isa::avx2: return kernels::forces_avx2(a);
    case Isa::avx512: return kernels::forces_avx512(a);
    case Isa::scalar: break;
  }
  return kernels::forces_scalar(a, a.point_begin(), a.point_end());
}

void compute_damage(Isa isa, const Bonds& bonds, const BondLaw& law, const std::vector<double>& damage_norm,
                    std::vector<double>& phi, std::optional<TileRange> tiles) {
  phi.resize(bonds.points);
  const kernels::DamageArgs a{bonds, law, damage_norm, phi, tiles.value_or(TileRange{0, bonds.tiles})};
  switch (isa) {
    case Isa::sse2: return kernels::damage_sse2(a);
    case Isa::avx2: return kernels::damage_avx2(a);
    case Isa::avx512: return kernels::damage_avx512(a);
    case Isa::scalar: break;
  }
  kernels::damage_scalar(a, a.tiles.begin * Bonds::tile, std::min(a.tiles.end * Bonds::tile, bonds.points));
}

}  // namespace orthopd
