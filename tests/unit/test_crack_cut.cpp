// Bond cutting by pre-existing cracks: the rule in crack_cut.hpp.
#include <gtest/gtest.h>

#include <cmath>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/discretization/crack_cut.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {
const double tol = 1e-12;
const Crack vertical{{0.0, -1.0}, {0.0, 1.0}};  // left face is x < 0
}  // namespace

TEST(CrackCut, BondAcrossTheCrackIsCut) {
  EXPECT_TRUE(crack_cuts(vertical, {-0.5, 0.0}, {0.5, 0.2}, tol));
  EXPECT_TRUE(crack_cuts(vertical, {0.5, 0.2}, {-0.5, 0.0}, tol));
}

TEST(CrackCut, BondOnOneSideIsNotCut) {
  EXPECT_FALSE(crack_cuts(vertical, {0.1, 0.0}, {0.5, 0.2}, tol));
  EXPECT_FALSE(crack_cuts(vertical, {-0.1, 0.0}, {-0.5, 0.2}, tol));
}

TEST(CrackCut, BondPassingBeyondTheTipIsNotCut) {
  EXPECT_FALSE(crack_cuts(vertical, {-0.5, 1.2}, {0.5, 1.2}, tol));
  EXPECT_FALSE(crack_cuts(vertical, {-0.5, 0.9}, {0.5, 1.5}, tol));  // crosses the line at y = 1.2
}

TEST(CrackCut, BondThroughTheTipIsCut) {
  EXPECT_TRUE(crack_cuts(vertical, {-0.5, 1.0}, {0.5, 1.0}, tol));
  EXPECT_TRUE(crack_cuts(vertical, {-0.5, 0.5}, {0.5, 1.5}, tol));  // meets the line at y = 1
}

TEST(CrackCut, PointOnTheCrackBelongsToTheLeftFace) {
  // The left face of a -> b (upwards) is x < 0: a point on the crack keeps its bonds to
  // the left and loses those to the right.
  EXPECT_FALSE(crack_cuts(vertical, {0.0, 0.0}, {-0.5, 0.3}, tol));
  EXPECT_TRUE(crack_cuts(vertical, {0.0, 0.0}, {0.5, 0.3}, tol));
  EXPECT_TRUE(crack_cuts(vertical, {0.5, 0.3}, {0.0, 0.0}, tol));
  // Round-off on the point's position does not change the answer.
  EXPECT_FALSE(crack_cuts(vertical, {-1e-14, 0.0}, {-0.5, 0.3}, tol));
  EXPECT_FALSE(crack_cuts(vertical, {1e-14, 0.0}, {-0.5, 0.3}, tol));
  EXPECT_TRUE(crack_cuts(vertical, {-1e-14, 0.0}, {0.5, 0.3}, tol));
}

TEST(CrackCut, BondAlongTheCrackIsNotCut) { EXPECT_FALSE(crack_cuts(vertical, {0.0, -0.5}, {0.0, 0.5}, tol)); }

TEST(CrackCut, CrackThroughLatticePointsCutsSymmetrically) {
  // The paper's 45 deg cracks pass exactly through lattice points (dx = 0.2 mm).
  Scene s = scenes::elastic_plate(70e-3, 40e-3, 0.2e-3);
  const double half = 5e-3 / std::sqrt(2.0);
  s.cracks.push_back({{20e-3 - half, -half}, {20e-3 + half, half}});
  const Lattice lat = build_lattice(s);
  const Stencil st = build_stencil(s.lattice.dx, s.lattice.horizon_ratio);
  const BondLaw law = build_law(s, st);
  const Bonds bonds = build_bonds(s, lat, st, law);
  ASSERT_GT(bonds.cut_by_cracks, 0u);
  // Both halves of every pair agree.
  for (std::size_t i = 0; i < bonds.points; ++i) {
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      const std::size_t back = st.reverse[k];
      ASSERT_TRUE(bonds.exists(j, back));
      EXPECT_EQ(bonds.is_intact(i, k), bonds.is_intact(j, back));
      EXPECT_EQ(bonds.neighbor[bonds.slot(j, back)], static_cast<std::int32_t>(i));
    });
  }
  // The lattice point at the crack centre side (19.9, -0.1) mm lies on the crack: it keeps
  // its bond to the left face (up-left neighbour) and loses the one to the right face.
  const std::int32_t on = lat.find(274, 99);
  ASSERT_GE(on, 0);
  EXPECT_NEAR(lat.x[on], 19.9e-3, 1e-12);
  EXPECT_NEAR(lat.y[on], -0.1e-3, 1e-12);
  auto intact_to = [&](int da, int db) {
    for (std::size_t k = 0; k < st.size(); ++k) {
      if (st.a[k] == da && st.b[k] == db) return bonds.exists(on, k) ? int(bonds.is_intact(on, k)) : -1;
    }
    return -1;
  };
  EXPECT_EQ(intact_to(-1, 0), 1);  // (19.7, -0.1): left of the crack, kept
  EXPECT_EQ(intact_to(1, 0), 0);   // (20.1, -0.1): right of the crack, cut
  EXPECT_EQ(intact_to(1, 1), 1);   // along the crack: kept
}

TEST(CrackCut, DistanceToSegment) {
  EXPECT_DOUBLE_EQ(distance_to_segment({1.0, 0.0}, {0.0, -1.0}, {0.0, 1.0}), 1.0);
  EXPECT_DOUBLE_EQ(distance_to_segment({0.0, 3.0}, {0.0, -1.0}, {0.0, 1.0}), 2.0);
}
