#pragma once
// The energy method of surface correction (docs/model.md section 17): a point near a free
// surface (the plate's edges, a hole, a crack's faces) has fewer bonds than a point inside,
// so under the same strain it stores less strain energy and is softer. Each point gets
// two factors, bulk energy over its own under a uniform test strain along x and along y,
// and each bond a factor from its two ends' that multiplies its micromodulus.
//
// Computed once, on the bonds as built (pre-existing cracks cut), with the scene's own bond
// law (bond_terms, law.hpp): every fibre and matrix offset enters with its constants.

#include <cstddef>
#include <vector>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/law/law.hpp"
#include "orthopd/law/stencil.hpp"
#include "orthopd/support/aligned_vector.hpp"

namespace orthopd {

// The uniform test strain (Madenci and Oterkus use 1e-3): small enough that every bond
// stays in deform's near band and the energy is quadratic in it to 1e-3 relative; the factors
// are ratios, so the strain itself cancels to that order.
inline constexpr double surface_test_strain = 1e-3;

enum class TestAxis { x, y };

// The strain energy density (J/m^3, up to the constant V that every point shares) of point
// i under the displacement u = strain * x (axis x) or strain * y (axis y): the sum over its
// intact bonds of bond_terms's strain energy, in stencil order, times the bond's factor when
// `scale` (one per slot) is given. `rows` is offset_laws(law, stencil).
double test_strain_energy(const Stencil& stencil, const std::vector<OffsetLaw>& rows, const Bonds& bonds, std::size_t i,
                          TestAxis axis, const AlignedVector<double>* scale = nullptr);

// The same for a point with every offset of the family intact: the bulk value. A point
// inside the plate sums the same terms in the same order, so its factor is exactly 1.
double bulk_test_strain_energy(const Stencil& stencil, const std::vector<OffsetLaw>& rows, TestAxis axis);

// Per point: g = bulk / own energy under the test strain along x and along y (1 for a point
// that the strain does not stretch at all: none of its bonds has a component along it).
struct SurfacePointFactors {
  std::vector<double> gx, gy;
};
SurfacePointFactors surface_point_factors(const Stencil& stencil, const BondLaw& law, const Bonds& bonds);

// Per slot (Bonds::slot): the factor of the bond from i to j along unit n,
//   G = (n_x^2 / Gx^2 + n_y^2 / Gy^2)^(-1/2),   Gx = (gx_i + gx_j) / 2,  Gy = (gy_i + gy_j) / 2,
// and G = Gx when Gx = Gy (so an interior bond has exactly 1). The same from both ends.
// Slots without a bond hold 1.
AlignedVector<double> surface_bond_factors(const Stencil& stencil, const Bonds& bonds,
                                           const SurfacePointFactors& factors);

}  // namespace orthopd
