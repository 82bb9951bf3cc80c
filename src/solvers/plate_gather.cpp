#include "solvers/plate_gather.hpp"

#include "orthopd/observers/energy.hpp"
#include "support/stopwatch.hpp"

namespace orthopd {

PlateGather::PlateGather(Model& model, Fields& fields, double& seconds)
    : m_(model),
      f_(fields),
      seconds_(seconds),
      world_(Communicator::world()),
      terms_(model.domain.distributed() ? model.lattice.size() : 0) {}

void PlateGather::operator()(unsigned what) {
  if (!m_.domain.distributed()) return;
  const auto t0 = Clock::now();
  if (what & motion)
    for (FieldArray* a : {&f_.ux, &f_.uy, &f_.vx, &f_.vy}) world_.gather_points(m_.domain, a->data());
  if (what & forces)
    for (FieldArray* a : {&f_.fx, &f_.fy}) world_.gather_points(m_.domain, a->data());
  if (what & bits) world_.gather_tiles(m_.domain, m_.bonds.intact.data(), m_.bonds.family);
  seconds_ += seconds_since(t0);
}

double PlateGather::kinetic_energy() {
  if (!m_.domain.distributed()) return orthopd::kinetic_energy(m_, f_);
  kinetic_energy_terms(m_, f_, m_.domain.point_begin, m_.domain.point_end, terms_);
  const auto t0 = Clock::now();
  world_.gather_points(m_.domain, terms_.data());
  seconds_ += seconds_since(t0);
  return canonical_sum(m_.lattice, terms_);  // kinetic_energy's bits
}

}  // namespace orthopd
