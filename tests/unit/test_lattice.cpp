// Lattice: column strips, Morton order, hole removal, canonical order.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <tuple>

#include "orthopd/discretization/lattice.hpp"
#include "orthopd/discretization/morton.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

TEST(Morton, InterleavesBits) {
  EXPECT_EQ(morton_code(0, 0), 0u);
  EXPECT_EQ(morton_code(1, 0), 1u);
  EXPECT_EQ(morton_code(0, 1), 2u);
  EXPECT_EQ(morton_code(1, 1), 3u);
  EXPECT_EQ(morton_code(2, 0), 4u);
  EXPECT_EQ(morton_code(3, 5), 0b100111u);  // x = 011, y = 101 -> y2x2 y1x1 y0x0 = 10 01 11
}

TEST(Lattice, PointsAreInMortonOrder) {
  const Lattice lat = build_lattice(scenes::elastic_plate(10e-3, 6e-3, 0.5e-3), PointOrder::morton);
  ASSERT_EQ(lat.size(), 20u * 12u);
  for (std::size_t p = 1; p < lat.size(); ++p) {
    EXPECT_LT(morton_code(lat.ix[p - 1], lat.iy[p - 1]), morton_code(lat.ix[p], lat.iy[p]));
  }
  // Cell centres, plate centred on the origin.
  const auto first = std::find(lat.canonical.begin(), lat.canonical.end(), lat.find(0, 0));
  ASSERT_NE(first, lat.canonical.end());
  EXPECT_DOUBLE_EQ(lat.x[lat.find(0, 0)], -5e-3 + 0.25e-3);
  EXPECT_DOUBLE_EQ(lat.y[lat.find(0, 0)], -3e-3 + 0.25e-3);
}

TEST(Lattice, ColumnStripsAreEqualAndStoredRowByRow) {
  const Scene s = scenes::elastic_plate(20e-3, 3e-3, 0.5e-3);  // 40 x 6 sites
  struct Case {
    std::int32_t max_width, width;
  };
  // 40 columns: one strip; 3 strips of 16 (whole tiles, 16 + 16 + 8); 4 of 10 (the
  // nearest multiple of 8, 16, is over the maximum of 12).
  for (const Case c : {Case{0, 40}, Case{64, 40}, Case{16, 16}, Case{12, 10}}) {
    SCOPED_TRACE("max_strip_width = " + std::to_string(c.max_width));
    const Lattice lat = build_lattice(s, PointOrder::column_strips, c.max_width);
    ASSERT_EQ(lat.size(), 240u);
    EXPECT_EQ(lat.strip_width, c.width);
    for (std::size_t p = 1; p < lat.size(); ++p) {
      const auto key = [&](std::size_t q) { return std::tuple(lat.strip(lat.ix[q]), lat.iy[q], lat.ix[q]); };
      EXPECT_LT(key(p - 1), key(p));
    }
  }
  // Row-major order is one strip.
  const Lattice rows = build_lattice(s, PointOrder::row_major), one = build_lattice(s, PointOrder::column_strips);
  EXPECT_EQ(rows.ix, one.ix);
  EXPECT_EQ(rows.iy, one.iy);
}

TEST(Lattice, CanonicalOrderIsRowMajorWhateverTheStorage) {
  const Scene s = scenes::elastic_plate(10e-3, 6e-3, 0.5e-3);
  const Lattice morton = build_lattice(s, PointOrder::morton);
  const Lattice rows = build_lattice(s, PointOrder::row_major);
  const Lattice strips = build_lattice(s, PointOrder::column_strips, 8);
  ASSERT_EQ(morton.size(), rows.size());
  ASSERT_EQ(strips.size(), rows.size());
  for (std::size_t c = 0; c < morton.size(); ++c) {
    EXPECT_EQ(morton.ix[morton.canonical[c]], rows.ix[rows.canonical[c]]);
    EXPECT_EQ(morton.iy[morton.canonical[c]], rows.iy[rows.canonical[c]]);
    EXPECT_EQ(strips.ix[strips.canonical[c]], rows.ix[rows.canonical[c]]);
    EXPECT_EQ(strips.iy[strips.canonical[c]], rows.iy[rows.canonical[c]]);
  }
}

TEST(Lattice, HoleRemovesThePointsInsideIt) {
  // The paper's concrete plate: 350 x 200 sites, 68,024 points outside the 10 mm hole.
  Scene s = scenes::elastic_plate(70e-3, 40e-3, 0.2e-3);
  s.holes.push_back({{0.0, 0.0}, 5e-3});
  const Lattice lat = build_lattice(s);
  EXPECT_EQ(lat.nx * lat.ny, 70000);
  EXPECT_EQ(lat.size(), 68024u);
  for (std::size_t p = 0; p < lat.size(); ++p) {
    EXPECT_GE(lat.x[p] * lat.x[p] + lat.y[p] * lat.y[p], 25e-6);
  }
  EXPECT_EQ(lat.find(175, 100), -1);  // the site just right and above the centre
}

TEST(Lattice, PointOnTheHoleBoundaryIsKept) {
  const Hole hole{{0.0, 0.0}, 1.0};
  EXPECT_FALSE(inside(hole, {1.0, 0.0}));
  EXPECT_TRUE(inside(hole, {0.999999, 0.0}));
}
