#include "orthopd/observers/energy.hpp"

#include <cmath>

namespace orthopd {

ExactSum kinetic_energy_sum(const Model& m, const Fields& f, std::size_t begin, std::size_t end) {
  // Each point's term added exactly as it is formed, with no vector of terms.
  const double mass = m.scene.material.rho * m.law.volume;
  const double* vx = f.vx.data();
  const double* vy = f.vy.data();
  return exact_sum_of(std::int64_t(begin), std::int64_t(end),
                      [&](std::int64_t i) { return 0.5 * mass * (vx[i] * vx[i] + vy[i] * vy[i]); });
}

double kinetic_energy(const Model& m, const Fields& f) { return kinetic_energy_sum(m, f, 0, f.size()).value(); }

namespace {
// Each pair counted once, at its forward end, from its bit as it is (no breaking test):
// bond_terms's strain energy and contact potential, as the force kernel sums them.
template <bool kContact, bool kScaled>
double strain_energy_of(const Model& m, const Fields& f) {
  const std::int64_t n = static_cast<std::int64_t>(f.size());
  std::vector<double> e(n);
  const Bonds& bonds = m.bonds;
  const Stencil& st = m.stencil;
  const std::vector<OffsetLaw> rows = offset_laws(m.law, st);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    double sum = 0;
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      if (!st.forward[k]) return;
      const DeformedBond<double> d = deform(st.reference(k), f.ux[j] - f.ux[i], f.uy[j] - f.uy[i]);
      const double scale = kScaled ? bonds.stiffness_scale[bonds.slot(i, k)] : 1.0;
      const BondTerms<double> terms = bond_terms<kContact, true, kScaled>(rows[k], d, bonds.is_intact(i, k), scale);
      sum = sum + terms.strain_energy + terms.contact_energy;
    });
    e[i] = sum * m.law.volume;
  }
  return exact_sum(e).value();
}
}  // namespace

double strain_energy(const Model& m, const Fields& f) {
  if (m.kernel.per_bond_stiffness)
    return m.kernel.contact ? strain_energy_of<true, true>(m, f) : strain_energy_of<false, true>(m, f);
  return m.kernel.contact ? strain_energy_of<true, false>(m, f) : strain_energy_of<false, false>(m, f);
}

}  // namespace orthopd
