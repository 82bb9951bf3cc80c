#include "solvers/plate_gather.hpp"

#include "orthopd/observers/energy.hpp"
#include "support/stopwatch.hpp"

namespace orthopd {

PlateGather::PlateGather(Model& model, Fields& fields, double& seconds)
    : m_(model), f_(fields), seconds_(seconds), world_(Communicator::world()) {}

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

void PlateGather::damage(std::vector<double>& phi) {
  if (!m_.domain.distributed() || phi.empty()) return;
  const auto t0 = Clock::now();
  world_.gather_points(m_.domain, phi.data());
  seconds_ += seconds_since(t0);
}

void PlateGather::plate_image(std::vector<std::uint8_t>& pixels) {
  if (!m_.domain.distributed()) return;
  const auto t0 = Clock::now();
  world_.max_to_root(pixels);
  seconds_ += seconds_since(t0);
}

double PlateGather::kinetic_energy() {
  ExactSum sum = kinetic_energy_sum(m_, f_, m_.domain.point_begin, m_.domain.point_end);
  if (m_.domain.distributed()) {
    const auto t0 = Clock::now();
    world_.sum(&sum, 1);
    seconds_ += seconds_since(t0);
  }
  return sum.value();
}

}  // namespace orthopd
