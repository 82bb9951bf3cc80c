#include "orthopd/law/law.hpp"

#include <numbers>

namespace orthopd {

BondLaw build_law(const Scene& scene, const Stencil& st) {
  const Material& mat = scene.material;
  const double h = scene.plate.thickness, delta = st.delta, pi = std::numbers::pi;
  BondLaw law;
  law.volume = st.dx * st.dx * h;
  law.delta = delta;

  const std::size_t n = st.size();
  law.is_fiber.assign(n, 0);
  const bool improved = mat.model != MaterialModel::classical_isotropic;
  law.c0 = micromodulus_c0(mat, h, delta);
  switch (mat.model) {
    case MaterialModel::classical_isotropic:
    case MaterialModel::improved_isotropic: break;
    case MaterialModel::improved_orthotropic: {
      const double E1 = mat.E1, E2 = mat.E2;
      const double theta = mat.theta_deg * pi / 180.0;
      for (std::size_t k = 0; k < n; ++k) {
        if (!parallel_to(st.xi_x[k], st.xi_y[k], theta)) continue;
        law.is_fiber[k] = 1;
        law.fiber_sum += st.length[k] * st.weight[k] * law.volume;
        ++law.fiber_offsets;
      }
      // The fiber stiffness is normalised with the same discrete sum the forces use, so
      // its D11 contribution E1 (E1 - E2) / (E1 - E2/9) is exact on the lattice.
      if (law.fiber_offsets > 0) law.c_a = 2.0 * E1 * (E1 - E2) / ((E1 - E2 / 9.0) * law.fiber_sum);
      break;
    }
  }

  law.micromodulus.resize(n);
  law.force_coef.resize(n);
  law.crit_stretch.resize(n);
  law.contact_dist.resize(n);
  law.contact_coef.resize(n);
  law.damage_weight.resize(n);
  law.force_per_root.resize(n);
  law.break_q.resize(n);
  law.contact_q.resize(n);
  law.contact_ratio.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double L = st.length[k];
    const double g = improved ? kernel_g(L, delta) : 1.0;
    const double c = law.c0 * g + (law.is_fiber[k] ? law.c_a : 0.0);
    law.micromodulus[k] = c;
    law.force_coef[k] = c * st.weight[k] * law.volume;
    law.crit_stretch[k] = law.is_fiber[k] ? mat.s_a0 : mat.s_m0;
    law.contact_dist[k] = std::min(0.9 * L, 1.35 * st.dx);
    law.contact_coef[k] = law.force_coef[k] / delta;
    law.damage_weight[k] = st.weight[k] * law.volume;
    const double inv_L = st.inv_length[k];
    law.force_per_root[k] = law.force_coef[k] * inv_L;
    law.break_q[k] = break_q_of(law.crit_stretch[k]);
    law.contact_ratio[k] = law.contact_dist[k] * inv_L;
    law.contact_q[k] = law.contact_ratio[k] * law.contact_ratio[k];
  }
  return law;
}

}  // namespace orthopd
