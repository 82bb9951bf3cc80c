#include "orthopd/discretization/surface_correction.hpp"

#include <cmath>

namespace orthopd {

namespace {

// The bond's strain energy term under the test strain: the relative displacement of a
// bond xi is strain * xi_x along x (axis x) or strain * xi_y along y (axis y).
double test_bond_energy(const Stencil& st, const OffsetLaw& row, std::size_t k, TestAxis axis) {
  const double du_x = axis == TestAxis::x ? surface_test_strain * st.xi_x[k] : 0.0;
  const double du_y = axis == TestAxis::y ? surface_test_strain * st.xi_y[k] : 0.0;
  const DeformedBond<double> d = deform(st.reference(k), du_x, du_y);
  return bond_terms<false, true>(row, d, true).strain_energy;
}

double factor_of(double bulk, double own) { return own > 0 ? bulk / own : 1.0; }

}  // namespace

double test_strain_energy(const Stencil& st, const std::vector<OffsetLaw>& rows, const Bonds& bonds, std::size_t i,
                          TestAxis axis, const AlignedVector<double>* scale) {
  double sum = 0;
  bonds.for_each_bond(i, [&](std::size_t k, std::int32_t) {
    if (!bonds.is_intact(i, k)) return;
    const double e = test_bond_energy(st, rows[k], k, axis);
    sum += scale ? e * (*scale)[bonds.slot(i, k)] : e;
  });
  return sum;
}

double bulk_test_strain_energy(const Stencil& st, const std::vector<OffsetLaw>& rows, TestAxis axis) {
  double sum = 0;
  for (std::size_t k = 0; k < st.size(); ++k) sum += test_bond_energy(st, rows[k], k, axis);
  return sum;
}

SurfacePointFactors surface_point_factors(const Stencil& st, const BondLaw& law, const Bonds& bonds) {
  const std::vector<OffsetLaw> rows = offset_laws(law, st);
  const double bulk_x = bulk_test_strain_energy(st, rows, TestAxis::x);
  const double bulk_y = bulk_test_strain_energy(st, rows, TestAxis::y);
  SurfacePointFactors g;
  g.gx.resize(bonds.points);
  g.gy.resize(bonds.points);
  const std::int64_t n = std::int64_t(bonds.points);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    g.gx[i] = factor_of(bulk_x, test_strain_energy(st, rows, bonds, std::size_t(i), TestAxis::x));
    g.gy[i] = factor_of(bulk_y, test_strain_energy(st, rows, bonds, std::size_t(i), TestAxis::y));
  }
  return g;
}

AlignedVector<double> surface_bond_factors(const Stencil& st, const Bonds& bonds, const SurfacePointFactors& g) {
  AlignedVector<double> scale(bonds.neighbor.size(), 1.0);
  const std::int64_t n = std::int64_t(bonds.points);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const std::size_t i = std::size_t(ii);
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      // (g_i + g_j) / 2 and the squared direction of the integer offset are the same bits from j.
      const double Gx = 0.5 * (g.gx[i] + g.gx[j]), Gy = 0.5 * (g.gy[i] + g.gy[j]);
      const auto [nx2, ny2] = squared_direction(st, k);
      scale[bonds.slot(i, k)] = Gx == Gy ? Gx : 1.0 / std::sqrt(nx2 / (Gx * Gx) + ny2 / (Gy * Gy));
    });
  }
  return scale;
}

}  // namespace orthopd
