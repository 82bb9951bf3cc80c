// The energy method of surface correction (docs/model.md section 17): the factors of
// interior points and bonds, the strain energy an edge, hole or crack-face point stores
// under the test strain once corrected, and a scene without the correction carrying none.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "orthopd/discretization/crack_cut.hpp"
#include "orthopd/discretization/surface_correction.hpp"
#include "orthopd/kernels/forces.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {

Scene corrected(Scene s) {
  s.material.surface_correction = SurfaceCorrection::energy;
  return s;
}

// A 20 mm x 20 mm plate (40 x 40 points) with a hole and a crack: edges, corners, a hole's
// face and a crack's two faces.
Scene flawed_plate(Scene s) {
  s.holes.push_back({{5e-3, 5e-3}, 2.2e-3});
  s.cracks.push_back({{-7e-3, -4e-3}, {-2e-3, -4e-3}});
  return corrected(s);
}

bool is_interior(const Model& m, std::int32_t i, double margin) {
  const double hx = 0.5 * m.scene.plate.width, hy = 0.5 * m.scene.plate.height;
  const double x = m.lattice.x[i], y = m.lattice.y[i];
  if (x < -hx + margin || x > hx - margin || y < -hy + margin || y > hy - margin) return false;
  for (const Hole& h : m.scene.holes)
    if (std::hypot(x - h.center[0], y - h.center[1]) - h.radius < margin) return false;
  for (const Crack& c : m.scene.cracks)
    if (distance_to_segment({x, y}, c.a, c.b) < margin) return false;
  return true;
}

double relative(double a, double b) { return (a - b) / b; }

}  // namespace

TEST(SurfaceCorrection, IsOneForAnInteriorPointAndItsBonds) {
  for (const Scene& s : {flawed_plate(scenes::elastic_plate()), flawed_plate(scenes::orthotropic_plate(45))}) {
    const Model m = build_model(s);
    const SurfacePointFactors g = surface_point_factors(m.stencil, m.law, m.bonds);
    int points = 0, bonds = 0;
    for (std::int32_t i = 0; i < std::int32_t(m.lattice.size()); ++i) {
      // A point more than a horizon from every surface has its full family: the bulk
      // sum's terms in the bulk sum's order, so its factors are 1 to the last bit.
      if (!is_interior(m, i, 1.01 * m.stencil.delta)) continue;
      ++points;
      EXPECT_EQ(g.gx[i], 1.0);
      EXPECT_EQ(g.gy[i], 1.0);
      if (!is_interior(m, i, 2.02 * m.stencil.delta)) continue;
      m.bonds.for_each_bond(std::size_t(i), [&](std::size_t k, std::int32_t) {
        ++bonds;
        EXPECT_EQ(m.bonds.stiffness_of(std::size_t(i), k), 1.0);
      });
    }
    EXPECT_GT(points, 400);
    EXPECT_GT(bonds, 2000);
  }
}

TEST(SurfaceCorrection, EveryBondHasTheSameFactorFromBothEnds) {
  const Model m = build_model(flawed_plate(scenes::orthotropic_plate(0)));
  double most = 1;
  for (std::size_t i = 0; i < m.bonds.points; ++i)
    m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      EXPECT_EQ(m.bonds.stiffness_of(i, k), m.bonds.stiffness_of(std::size_t(j), m.stencil.reverse[k]));
      most = std::max(most, m.bonds.stiffness_of(i, k));
    });
  EXPECT_GT(most, 1.5);  // a corner's bonds: a quarter of the family
}

// A point on a straight edge, on a hole's face and on a crack's face, under the test
// strain, once corrected. The energy method takes a bond's factor as the mean of its two
// ends', not the point's own, so the corrected energy of a surface point is not the bulk
// value exactly. Measured on this lattice: along the surface within 2.8 % (11 % to 27 %
// missing uncorrected); across it, the outermost point still misses 22 % to 26 % (50 %
// uncorrected), the points behind it get more than the bulk (up to +14 %), and the layer
// of the five outer columns together is within 2.8 % (15 % to 18 % missing uncorrected):
// the bounds below are those figures, rounded up.
TEST(SurfaceCorrection, AnEdgePointStoresTheBulkStrainEnergy) {
  for (const Scene& s : {flawed_plate(scenes::elastic_plate()), flawed_plate(scenes::orthotropic_plate(0)),
                         flawed_plate(scenes::orthotropic_plate(45))}) {
    SCOPED_TRACE(std::string(to_string(s.material.model)) + ", theta " + std::to_string(s.material.theta_deg));
    const Model m = build_model(s);
    const std::vector<OffsetLaw> rows = offset_laws(m.law, m.stencil);
    auto energies = [&](std::int32_t ix, std::int32_t iy, TestAxis axis) {
      const std::int32_t i = m.lattice.find(ix, iy);
      EXPECT_GE(i, 0);
      const double bulk = bulk_test_strain_energy(m.stencil, rows, axis);
      const double own = test_strain_energy(m.stencil, rows, m.bonds, std::size_t(i), axis);
      const double fixed = test_strain_energy(m.stencil, rows, m.bonds, std::size_t(i), axis, &m.bonds.stiffness_scale);
      return std::pair{relative(own, bulk), relative(fixed, bulk)};
    };
    struct Probe {
      const char* where;
      std::int32_t ix, iy;
      TestAxis along, across;
    };
    const std::int32_t nx = m.lattice.nx, ny = m.lattice.ny;
    // The middle of the left and the bottom edge, the hole's face below its centre, and
    // the point just above the crack's middle (its lower face is the row below).
    const Probe probes[] = {{"left edge", 0, ny / 2, TestAxis::y, TestAxis::x},
                            {"bottom edge", nx / 2, 0, TestAxis::x, TestAxis::y},
                            {"hole face", 29, 25, TestAxis::x, TestAxis::y},
                            {"crack face", 11, 12, TestAxis::x, TestAxis::y}};
    for (const Probe& p : probes) {
      const auto [own_along, fixed_along] = energies(p.ix, p.iy, p.along);
      const auto [own_across, fixed_across] = energies(p.ix, p.iy, p.across);
      std::printf("%-12s along: %+.2f %% -> %+.2f %%, across: %+.2f %% -> %+.2f %% of the bulk\n", p.where,
                  100 * own_along, 100 * fixed_along, 100 * own_across, 100 * fixed_across);
      EXPECT_LT(own_along, -0.1) << p.where;
      EXPECT_LT(std::abs(fixed_along), 0.03) << p.where;
      EXPECT_LT(own_across, -0.45) << p.where;
      EXPECT_LT(std::abs(fixed_across), 0.27) << p.where;
    }
    double own_layer = 0, fixed_layer = 0;
    for (std::int32_t column = 0; column < 5; ++column) {
      const auto [own, fixed] = energies(column, ny / 2, TestAxis::x);
      own_layer += own / 5;
      fixed_layer += fixed / 5;
    }
    std::printf("left edge, five columns across: %+.2f %% -> %+.2f %% of the bulk\n", 100 * own_layer,
                100 * fixed_layer);
    EXPECT_LT(own_layer, -0.14);
    EXPECT_LT(std::abs(fixed_layer), 0.03);
  }
}

TEST(SurfaceCorrection, OffLeavesNoFactorsAndTheDefaultKernel) {
  const Model m = build_model(scenes::elastic_plate());
  EXPECT_TRUE(m.bonds.stiffness_scale.empty());
  EXPECT_FALSE(m.kernel.per_bond_stiffness);
  const Model on = build_model(corrected(scenes::elastic_plate()));
  EXPECT_EQ(on.bonds.stiffness_scale.size(), on.bonds.neighbor.size());
  EXPECT_TRUE(on.kernel.per_bond_stiffness);
  EXPECT_EQ(on.bytes(), m.bytes() + on.bonds.neighbor.size() * sizeof(double));
}

TEST(SurfaceCorrection, SceneKeyIsReadAndWrittenOnlyWhenOn) {
  const std::string dir = ::testing::TempDir() + "surface_key";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/plate.toml";
  std::string text = scenes::minimal_toml;
  std::ofstream(path) << text;
  const Scene off = load_scene(path);
  EXPECT_EQ(off.material.surface_correction, SurfaceCorrection::none);
  EXPECT_EQ(to_toml(off).find("surface_correction"), std::string::npos);
  const Scene on = load_scene(path, {{"material.surface_correction", "\"energy\""}});
  EXPECT_EQ(on.material.surface_correction, SurfaceCorrection::energy);
  EXPECT_NE(to_toml(on).find("surface_correction = \"energy\""), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(SurfaceCorrection, ScalesTheForceOnlyWhereTheFactorIsNotOne) {
  // Under a uniform stretch every bond of a point whose factors are all 1 pulls as without
  // the correction, to the bit; a point on the edge pulls harder.
  const Model off = build_model(scenes::elastic_plate());
  Model on = build_model(corrected(scenes::elastic_plate()));
  Fields f_off(off.lattice.size());
  for (std::size_t i = 0; i < f_off.size(); ++i) {
    f_off.ux[i] = 1e-4 * off.lattice.x[i];
    f_off.uy[i] = 3e-4 * off.lattice.y[i];
  }
  Fields f_on = f_off;
  Model off_copy = off;
  compute_forces(off_copy.kernel, off_copy.stencil, off_copy.law, off_copy.bonds, f_off);
  compute_forces(on.kernel, on.stencil, on.law, on.bonds, f_on);
  int same = 0, stronger = 0;
  for (std::size_t i = 0; i < on.bonds.points; ++i) {
    bool all_one = true;
    on.bonds.for_each_bond(
        i, [&](std::size_t k, std::int32_t) { all_one = all_one && on.bonds.stiffness_of(i, k) == 1.0; });
    if (all_one) {
      EXPECT_EQ(f_on.fx[i], f_off.fx[i]);
      EXPECT_EQ(f_on.fy[i], f_off.fy[i]);
      ++same;
    }
  }
  const std::int32_t edge = on.lattice.find(0, on.lattice.ny / 2);
  EXPECT_GT(std::abs(f_on.fx[edge]), 1.2 * std::abs(f_off.fx[edge]));
  stronger += std::abs(f_on.fx[edge]) > std::abs(f_off.fx[edge]);
  EXPECT_GT(same, 100);
  EXPECT_EQ(stronger, 1);
}
