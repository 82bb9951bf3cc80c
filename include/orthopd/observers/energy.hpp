#pragma once
// Energies of the whole plate (J): kinetic, and strain energy stored in intact bonds
// plus the contact potential. Each point's term is summed exactly (exact_sum.hpp), so the
// totals do not depend on the storage order, the thread count or the MPI ranks.

#include <algorithm>
#include <cstdint>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/support/exact_sum.hpp"

namespace orthopd {

double kinetic_energy(const Model& model, const Fields& fields);
// The kinetic energy of the points [begin, end) (a rank's own), not yet rounded: the
// ranks' sums add to the plate's (Communicator::sum), kinetic_energy's bits.
ExactSum kinetic_energy_sum(const Model& model, const Fields& fields, std::size_t begin, std::size_t end);
double strain_energy(const Model& model, const Fields& fields);

// A run takes the energies (series.csv's kinetic and strain energy, the blow-up check) at
// the samples at least this many steps apart: one costs about half a step on the 70k plate
// (the closing kick, the kinetic energy, the strain energy in the force pass and their
// exact sums; docs/performance.md, "Sampling"), so they stay near 5 % of the loop at any dt.
// At the paper's dt (10 steps per metrics.interval) every sample takes them.
constexpr std::int64_t min_steps_between_energy_samples = 10;

// The steps between energy samples: the fewest whole sampling intervals (sample_every steps
// each) that span min_steps_between_energy_samples.
constexpr std::int64_t energy_sample_every(std::int64_t sample_every) {
  const std::int64_t every = std::max<std::int64_t>(sample_every, 1);
  return every * ((min_steps_between_energy_samples + every - 1) / every);
}

}  // namespace orthopd
