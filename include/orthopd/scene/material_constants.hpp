#pragma once
// The closed-form constants of a material: its micromodulus without the kernel and the
// critical stretch of a fracture energy. The scene reader needs them to turn a scene's G0
// into s0, and the bond law (law.hpp) builds on them, so they sit with the scene.

#include "orthopd/scene/scene.hpp"

namespace orthopd {

// The micromodulus without kernel of the material's model (docs/model.md section 4):
// c_ij = c0 g(xi) for the improved models, c0 for the classical one.
double micromodulus_c0(const Material& material, double h, double delta);

// Critical stretch from a fracture energy G0 for the given micromodulus without kernel
// (docs/model.md section 6): G0 = h c0 s0^2 delta^4 / 4 (classical, Eq. 11) or / 24
// (improved kernel).
double crit_stretch_from_energy(double G0, double c0, double h, double delta, bool improved);

}  // namespace orthopd
