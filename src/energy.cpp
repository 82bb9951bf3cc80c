#include "orthopd/energy.hpp"

#include <cmath>

namespace orthopd {

double canonical_sum(const Lattice& lat, std::span<const double> values) {
  double sum = 0;
  for (std::int32_t i : lat.canonical) sum += values[i];
  return sum;
}

double kinetic_energy(const Model& m, const Fields& f) {
  // Each point's term summed in canonical order as it is formed: canonical_sum's bits,
  // without a vector of terms on every sampling step.
  const double mass = m.scene.material.rho * m.law.volume;
  double sum = 0;
  for (std::int32_t i : m.lattice.canonical) sum += 0.5 * mass * (f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i]);
  return sum;
}

void kinetic_energy_terms(const Model& m, const Fields& f, std::size_t begin, std::size_t end,
                          std::span<double> terms) {
  const double mass = m.scene.material.rho * m.law.volume;
  for (std::size_t i = begin; i < end; ++i) terms[i] = 0.5 * mass * (f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i]);
}

double strain_energy(const Model& m, const Fields& f) {
  const std::int64_t n = static_cast<std::int64_t>(f.size());
  std::vector<double> e(n);
  const Bonds& bonds = m.bonds;
  const Stencil& st = m.stencil;
  const BondLaw& law = m.law;
  const bool contact = m.kernel.contact;
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    double sum = 0;
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      // Each pair counted once, at its forward end: half of c w V L s^2 V.
      if (!st.forward[k]) return;
      const double L = st.length[k];
      const DeformedBond<double> d = deform(st.reference(k), f.ux[j] - f.ux[i], f.uy[j] - f.uy[i]);
      if (bonds.is_intact(i, k)) {
        const double s = stretch(d, st.rest_root[k]);
        sum += bond_energy_coef(law.force_coef[k], L) * s * s;
      }
      if (contact && in_contact(d.q, law.contact_q[k])) {
        const double gap = contact_gap(law.contact_dist[k], L, d);
        sum += contact_energy_coef(law.contact_coef[k]) * gap * gap;
      }
    });
    e[i] = sum * law.volume;
  }
  return canonical_sum(m.lattice, e);
}

}  // namespace orthopd
