#include "orthopd/damage.hpp"

#include "orthopd/forces.hpp"

namespace orthopd {

void compute_damage(const Model& m, std::vector<double>& phi) {
  compute_damage(m.kernel.isa, m.bonds, m.law, m.damage_norm, phi);
}

}  // namespace orthopd
