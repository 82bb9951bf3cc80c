// The scalar reference of the mixed-precision kernel (docs/model.md section 19): each
// bond in single precision (law_single.hpp), its force summed per point in single precision
// and its energy in double. The vector builds (simd_forces_single.hpp) do these operations
// lane by lane.
#include <algorithm>
#include <vector>

#include "orthopd/law/law_single.hpp"
#include "kernels/force_kernels.hpp"

namespace orthopd::kernels {

namespace {

template <bool kContact, bool kPerBondStretch, bool kScaled, bool kEnergy>
std::int64_t single_force_loop(const ForceArgs& a, std::size_t begin, std::size_t end) {
  const Stencil& st = a.stencil;
  Bonds& bonds = a.bonds;
  const float* ux = a.fields.ux_single.data();
  const float* uy = a.fields.uy_single.data();
  double* fx = a.fields.fx.data();
  double* fy = a.fields.fy.data();
  const std::vector<OffsetLawSingle> rows = offset_laws_single(a.law, st);
  std::int64_t broke = 0;
  // Whole tiles per thread, as the double reference (forces.cpp): a tile's points share
  // their intact bytes.
  const std::int64_t first_tile = std::int64_t(begin / Bonds::tile),
                     end_tile = std::int64_t((end + Bonds::tile - 1) / Bonds::tile);
#pragma omp parallel for schedule(static) reduction(+ : broke) if (end - begin > Bonds::tile)
  for (std::int64_t t = first_tile; t < end_tile; ++t)
    for (std::size_t i = std::max(begin, std::size_t(t) * Bonds::tile);
         i < std::min(end, std::size_t(t + 1) * Bonds::tile); ++i) {
      const float uxi = ux[i], uyi = uy[i];
      float sum_x = 0.0f, sum_y = 0.0f;
      double energy = 0.0;
      for (std::size_t k = 0; k < bonds.family; ++k) {
        const std::size_t b = bonds.slot(i, k);
        const std::int32_t j = bonds.neighbor[b];
        if (j == std::int32_t(i)) continue;  // no bond at this offset
        const StretchedBond<float> d = stretch_bond(rows[k], ux[j] - uxi, uy[j] - uyi);
        const float break_p = kPerBondStretch ? bonds.break_p_single[b] : rows[k].break_p;
        bool intact = bonds.is_intact(i, k);
        if (intact && breaks_single(d.p, break_p)) {
          bonds.set_intact(i, k, false);
          intact = false;
          broke += st.forward[k];
        }
        const float scale = kScaled ? bonds.stiffness_scale_single[b] : 1.0f;
        const BondTerms<float> terms = bond_terms_single<kContact, kEnergy, kScaled>(rows[k], d, intact, scale);
        if constexpr (kEnergy) {
          if (st.forward[k]) energy = energy + double(terms.strain_energy) + double(terms.contact_energy);
        }
        sum_x += terms.per_length * d.ex;
        sum_y += terms.per_length * d.ey;
      }
      fx[i] = double(sum_x);
      fy[i] = double(sum_y);
      if constexpr (kEnergy) a.point_energy[i] = energy * a.law.volume;
    }
  return broke;
}

}  // namespace

std::int64_t forces_single_scalar(const ForceArgs& a, std::size_t begin, std::size_t end) {
  if (begin >= end) return 0;
  return with_options(a, [&](auto contact, auto stretch, auto scaled, auto energy) {
    return single_force_loop<decltype(contact)::value, decltype(stretch)::value, decltype(scaled)::value,
                             decltype(energy)::value>(a, begin, end);
  });
}

}  // namespace orthopd::kernels
