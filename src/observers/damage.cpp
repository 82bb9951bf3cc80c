#include "orthopd/observers/damage.hpp"

#include "orthopd/kernels/forces.hpp"

namespace orthopd {

void compute_damage(const Model& m, std::vector<double>& phi) {
  compute_damage(m.kernel.isa, m.bonds, m.law, m.damage_norm, phi);
}

}  // namespace orthopd
