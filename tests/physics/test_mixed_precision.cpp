// The mixed-precision kernel (numerics.precision = "mixed", docs/model.md section 19)
// against the double one on the same fields: its forces and energies are double's to single
// precision, at rest and in a rigid motion exactly zero, and a small stretch loses no digits
// to cancellation (it is computed from the displacement difference, not from l/L - 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "orthopd/kernels/forces.hpp"
#include "orthopd/model/model.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {

Scene plate(Precision precision) {
  Scene s = scenes::elastic_plate(20e-3, 20e-3, 0.5e-3);
  s.holes.push_back({{4e-3, 3e-3}, 2.2e-3});
  s.numerics.precision = precision;
  return s;
}

struct Forces {
  std::vector<double> fx, fy, energy;
  std::int64_t broke;
};

template <class Displacement>
Forces forces_of(Precision precision, Isa isa, Displacement&& u) {
  Model m = build_model(plate(precision), PointOrder::column_strips, isa);
  Fields f(m.lattice.size());
  for (std::size_t i = 0; i < f.size(); ++i) u(m.lattice.x[i], m.lattice.y[i], f.ux[i], f.uy[i]);
  std::vector<double> e(f.size());
  const std::int64_t broke = compute_forces(m.kernel, m.stencil, m.law, m.bonds, f, e.data());
  return {{f.fx.begin(), f.fx.end()}, {f.fy.begin(), f.fy.end()}, e, broke};
}

// The largest difference over the largest magnitude of a.
double relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(a[i]));
  }
  return diff / scale;
}

Isa widest() { return available_isas().back(); }

}  // namespace

TEST(MixedPrecision, MatchesDoubleToSinglePrecisionUnderAStretch) {
  // A strain of 1e-4 (about where concrete's bonds break) and a shear: the forces within
  // 1e-5 of double's, yet not the same bits (the single path runs). Moved by 1 mm as well,
  // the displacements' rounding (2^-24 |u|) is 2e-4 of a bond's eta here (|u| / (s L) =
  // 1e-3 / (1e-4 x 1.5 mm)): the bound docs/model.md section 19 states.
  for (const double shift : {0.0, 1e-3}) {
    auto u = [&](double x, double y, double& ux, double& uy) {
      ux = shift + 1e-4 * x + 3e-5 * y;
      uy = -2e-5 * y + 1e-5 * std::sin(300 * x);
    };
    for (const Isa isa : {Isa::scalar, widest()}) {
      const Forces d = forces_of(Precision::double_precision, isa, u), m = forces_of(Precision::mixed, isa, u);
      const double ex = relative_difference(d.fx, m.fx), ey = relative_difference(d.fy, m.fy);
      const double ee = relative_difference(d.energy, m.energy);
      std::printf("%s, shift %g m: mixed against double: forces %.2e, %.2e, energy %.2e (relative to the largest)\n",
                  to_string(isa), shift, ex, ey, ee);
      const double bound = shift == 0 ? 1e-5 : 4 * std::ldexp(shift / (1e-4 * 1.5e-3), -24);
      EXPECT_LT(std::max(ex, ey), bound);
      EXPECT_GT(std::max(ex, ey), 0.0);
      EXPECT_LT(ee, bound);
      EXPECT_EQ(m.broke, d.broke);
    }
  }
}

TEST(MixedPrecision, KeepsTheDigitsOfATinyStretch) {
  // A strain of 1e-7: l/L - 1 in single precision would keep one digit of it; the kernel's
  // p = eta . (2 xi + eta) / L^2 keeps all.
  auto u = [](double x, double y, double& ux, double& uy) {
    ux = 1e-7 * x;
    uy = 0.5e-7 * y;
  };
  const Forces d = forces_of(Precision::double_precision, widest(), u);
  const Forces m = forces_of(Precision::mixed, widest(), u);
  EXPECT_LT(relative_difference(d.fx, m.fx), 1e-5);
  EXPECT_LT(relative_difference(d.fy, m.fy), 1e-5);
  EXPECT_LT(relative_difference(d.energy, m.energy), 1e-5);
}

TEST(MixedPrecision, GivesExactlyZeroAtRestAndInATranslation) {
  for (const double shift : {0.0, 2.5e-3}) {
    const Forces m = forces_of(Precision::mixed, widest(), [&](double, double, double& ux, double& uy) {
      ux = shift;
      uy = -shift;
    });
    EXPECT_EQ(*std::max_element(m.fx.begin(), m.fx.end()), 0.0);
    EXPECT_EQ(*std::min_element(m.fx.begin(), m.fx.end()), 0.0);
    EXPECT_EQ(*std::max_element(m.fy.begin(), m.fy.end()), 0.0);
    EXPECT_EQ(*std::min_element(m.fy.begin(), m.fy.end()), 0.0);
    EXPECT_EQ(*std::max_element(m.energy.begin(), m.energy.end()), 0.0);
  }
}
