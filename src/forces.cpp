#include "orthopd/forces.hpp"

#include <cmath>

namespace orthopd {

KernelOptions kernel_options_for(const Bonds& bonds, bool contact_enabled) {
  return KernelOptions{contact_enabled, !bonds.crit_stretch.empty()};
}

namespace {

// One kernel; the options are template parameters, so a scene that does not need a
// feature runs no branch and reads no array for it.
template <bool kContact, bool kPerBondStretch>
std::int64_t force_loop(const Stencil& st, const BondLaw& law, Bonds& bonds, Fields& fld) {
  const std::int64_t n = static_cast<std::int64_t>(bonds.points());
  const std::uint32_t* offset = bonds.offset.data();
  const std::int32_t* neighbor = bonds.neighbor.data();
  const std::uint16_t* stencil = bonds.stencil.data();
  std::uint8_t* intact = bonds.intact.data();
  const double* bond_s0 = bonds.crit_stretch.data();
  const double* ux = fld.ux.data();
  const double* uy = fld.uy.data();
  double* fx = fld.fx.data();
  double* fy = fld.fy.data();
  std::int64_t broke = 0;

#pragma omp parallel for schedule(static) reduction(+ : broke)
  for (std::int64_t i = 0; i < n; ++i) {
    const double uxi = ux[i], uyi = uy[i];
    double sum_x = 0.0, sum_y = 0.0;
    for (std::uint32_t b = offset[i]; b < offset[i + 1]; ++b) {
      const std::int32_t j = neighbor[b];
      const std::uint16_t k = stencil[b];
      const auto [ex, ey, l, s] = deform(st.xi_x[k], st.xi_y[k], st.length[k], ux[j] - uxi, uy[j] - uyi);
      const double s0 = kPerBondStretch ? bond_s0[b] : law.crit_stretch[k];
      if (intact[b] && s > s0) {
        intact[b] = 0;
        ++broke;
      }
      double magnitude = intact[b] ? law.force_coef[k] * s : 0.0;
      if constexpr (kContact) {
        const double d = law.contact_dist[k];
        if (l < d) magnitude -= law.contact_coef[k] * (d - l);
      }
      const double per_length = magnitude / l;
      sum_x += per_length * ex;
      sum_y += per_length * ey;
    }
    fx[i] = sum_x;
    fy[i] = sum_y;
  }
  return broke;
}

}  // namespace

std::int64_t compute_forces(const KernelOptions& opt, const Stencil& st, const BondLaw& law,
                            Bonds& bonds, Fields& fld) {
  if (opt.contact) {
    return opt.per_bond_stretch ? force_loop<true, true>(st, law, bonds, fld)
                                : force_loop<true, false>(st, law, bonds, fld);
  }
  return opt.per_bond_stretch ? force_loop<false, true>(st, law, bonds, fld)
                              : force_loop<false, false>(st, law, bonds, fld);
}

}  // namespace orthopd
