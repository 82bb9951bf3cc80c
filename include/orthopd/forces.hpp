#pragma once
// The force kernel: for every point, the sum over its bonds of the bond law (law.hpp),
// breaking every intact bond whose stretch exceeds its critical stretch on the way.
// This scalar loop is the reference every faster kernel is tested against.

#include <cstdint>

#include "orthopd/bonds.hpp"
#include "orthopd/fields.hpp"
#include "orthopd/law.hpp"
#include "orthopd/stencil.hpp"

namespace orthopd {

// What a scene needs from the kernel, chosen once per run.
struct KernelOptions {
  bool contact = false;         // short-range repulsive force
  bool per_bond_stretch = false;  // Weibull critical stretch per bond
};

KernelOptions kernel_options_for(const Bonds& bonds, bool contact_enabled);

// Writes f from u; returns the number of bonds (directed) that broke in this call.
std::int64_t compute_forces(const KernelOptions& options, const Stencil& stencil,
                            const BondLaw& law, Bonds& bonds, Fields& fields);

}  // namespace orthopd
