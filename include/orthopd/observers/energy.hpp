#pragma once
// Energies of the whole plate (J): kinetic, and strain energy stored in intact bonds
// plus the contact potential. Summed in canonical point order, so the totals do not
// depend on the storage order or the thread count.

#include <algorithm>
#include <cstdint>
#include <span>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/model.hpp"

namespace orthopd {

double kinetic_energy(const Model& model, const Fields& fields);
// The kinetic energy of each of the points [begin, end) into terms: their canonical_sum
// over all points is kinetic_energy, to the last bit.
void kinetic_energy_terms(const Model& model, const Fields& fields, std::size_t begin, std::size_t end,
                          std::span<double> terms);
double strain_energy(const Model& model, const Fields& fields);

// A run takes the energies (series.csv's kinetic and strain energy, the blow-up check) at
// the samples at least this many steps apart: one costs about a third of a step on the 70k plate (the closing
// kick, the kinetic energy, the strain energy in the force pass and their sums;
// docs/performance.md, "Sampling"), so they stay near 3 % of the loop at any dt. At the
// paper's dt (10 steps per metrics.interval) every sample takes them.
constexpr std::int64_t min_steps_between_energy_samples = 10;

// The steps between energy samples: the fewest whole sampling intervals (sample_every steps
// each) that span min_steps_between_energy_samples.
constexpr std::int64_t energy_sample_every(std::int64_t sample_every) {
  const std::int64_t every = std::max<std::int64_t>(sample_every, 1);
  return every * ((min_steps_between_energy_samples + every - 1) / every);
}

// Sum of values[i] over the points in canonical order.
double canonical_sum(const Lattice& lattice, std::span<const double> values);

}  // namespace orthopd
