#pragma once
// Energies of the whole plate (J): kinetic, and strain energy stored in intact bonds
// plus the contact potential. Summed in canonical point order, so the totals do not
// depend on the storage order or the thread count.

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

// Sum of values[i] over the points in canonical order.
double canonical_sum(const Lattice& lattice, std::span<const double> values);

}  // namespace orthopd
