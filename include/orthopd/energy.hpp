#pragma once
// Energies of the whole plate (J): kinetic, and strain energy stored in intact bonds
// plus the contact potential. Summed in canonical point order, so the totals do not
// depend on the storage order or the thread count.

#include <span>

#include "orthopd/fields.hpp"
#include "orthopd/model.hpp"

namespace orthopd {

double kinetic_energy(const Model& model, const Fields& fields);
double strain_energy(const Model& model, const Fields& fields);

// Sum of values[i] over the points in canonical order.
double canonical_sum(const Lattice& lattice, std::span<const double> values);

}  // namespace orthopd
