#include "orthopd/damage.hpp"

namespace orthopd {

void compute_damage(const Model& m, std::vector<double>& phi) {
  const std::int64_t n = static_cast<std::int64_t>(m.bonds.points());
  phi.resize(n);
  const Bonds& bonds = m.bonds;
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    double intact = 0;
    for (std::uint32_t b = bonds.offset[i]; b < bonds.offset[i + 1]; ++b) {
      if (bonds.intact[b]) intact += m.law.damage_weight[bonds.stencil[b]];
    }
    phi[i] = m.damage_norm[i] > 0 ? 1.0 - intact / m.damage_norm[i] : 1.0;
  }
}

}  // namespace orthopd
