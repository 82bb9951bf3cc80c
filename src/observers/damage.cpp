#include "orthopd/observers/damage.hpp"

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/kernels/forces.hpp"

namespace orthopd {

void compute_damage(const Model& m, std::vector<double>& phi) {
  compute_damage(m.kernel.isa, m.bonds, m.law, m.damage_norm, phi, m.domain.tiles);
  Communicator::world().exchange(m.domain, {phi.data()});
}

}  // namespace orthopd
