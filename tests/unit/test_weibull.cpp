// Weibull heterogeneity: the sample mean and variance match theory, and a point's draw
// depends on seed and lattice site only.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/discretization/weibull.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

TEST(Weibull, MeanAndVarianceForShape10) {
  const double m = 10.0;
  const int side = 400;  // 160,000 draws
  double sum = 0, sum2 = 0;
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const double w = weibull_factor(m, 1, i, j);
      sum += w;
      sum2 += w * w;
    }
  const double n = double(side) * side, mean = sum / n, var = sum2 / n - mean * mean;
  const double g1 = std::tgamma(1 + 1 / m), g2 = std::tgamma(1 + 2 / m);
  const double theory_var = g2 / (g1 * g1) - 1.0;  // scale 1/g1 makes the mean 1
  // Within 4 standard errors of the mean and of the variance.
  EXPECT_NEAR(mean, 1.0, 4 * std::sqrt(theory_var / n));
  EXPECT_NEAR(var, theory_var, 4 * theory_var * std::sqrt(2.0 / n) * 1.5);
}

TEST(Weibull, UniformDrawIsInTheOpenInterval) {
  for (int i = 0; i < 1000; ++i) {
    const double u = site_uniform(9, i, -i);
    EXPECT_GT(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
  EXPECT_NE(site_uniform(1, 3, 4), site_uniform(2, 3, 4));
  EXPECT_NE(site_uniform(1, 3, 4), site_uniform(1, 4, 3));
}

namespace {
// A small plate with a heterogeneous critical stretch (m = 10, seed 5).
Scene weibull_plate() {
  Scene s = scenes::elastic_plate(8e-3, 6e-3, 0.5e-3);
  s.material.s_m0 = s.material.s_a0 = 0.02;
  s.material.weibull = Weibull{10.0, 5};
  return s;
}
}  // namespace

TEST(Weibull, BondCriticalStretchDoesNotDependOnStorageOrder) {
  const Scene s = weibull_plate();
  const Stencil st = build_stencil(s.lattice.dx, s.lattice.horizon_ratio);
  const BondLaw law = build_law(s, st);
  auto by_site = [&](PointOrder order) {
    const Lattice lat = build_lattice(s, order);
    const Bonds bonds = build_bonds(s, lat, st, law);
    std::map<std::tuple<int, int, int>, double> out;  // (site i, site j, offset) -> (1 + s0)^2
    for (std::size_t i = 0; i < lat.size(); ++i)
      bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
        out[{lat.site(lat.ix[i], lat.iy[i]), lat.site(lat.ix[j], lat.iy[j]), int(k)}] = bonds.break_q[bonds.slot(i, k)];
      });
    return out;
  };
  const auto morton = by_site(PointOrder::morton), rows = by_site(PointOrder::row_major);
  ASSERT_EQ(morton.size(), rows.size());
  EXPECT_EQ(morton, rows);
  // Symmetric in the pair: s0 (w_i + w_j)/2.
  for (const auto& [key, break_q] : morton) {
    const auto& [si, sj, k] = key;
    EXPECT_EQ(break_q, morton.at({sj, si, st.reverse[k]}));
  }
}

TEST(Weibull, BondsStoreTheBreakingThresholdOfTheirDrawnStretch) {
  const Scene s = weibull_plate();
  const Stencil st = build_stencil(s.lattice.dx, s.lattice.horizon_ratio);
  const BondLaw law = build_law(s, st);
  const Lattice lat = build_lattice(s, PointOrder::row_major);
  const Bonds bonds = build_bonds(s, lat, st, law);
  const Weibull& wb = *s.material.weibull;
  auto factor = [&](std::int32_t i) { return weibull_factor(wb.m, wb.seed, lat.ix[i], lat.iy[i]); };
  std::size_t checked = 0;
  for (std::size_t i = 0; i < lat.size(); ++i)
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      const double s0 = law.crit_stretch[k] * (0.5 * (factor(std::int32_t(i)) + factor(j)));
      EXPECT_EQ(bonds.break_q[bonds.slot(i, k)], (1.0 + s0) * (1.0 + s0));
      ++checked;
    });
  EXPECT_EQ(checked, bonds.directed());
}

TEST(Weibull, HomogeneousSceneStoresNoPerBondStretch) {
  const Scene s = scenes::elastic_plate(8e-3, 6e-3, 0.5e-3);
  const Stencil st = build_stencil(s.lattice.dx, s.lattice.horizon_ratio);
  const Bonds bonds = build_bonds(s, build_lattice(s), st, build_law(s, st));
  EXPECT_TRUE(bonds.break_q.empty());
}
