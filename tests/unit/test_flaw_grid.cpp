// Cracks and holes binned on a grid (flaw_grid.hpp): the bonds cut and the points marked
// near a flaw are exactly those found by testing every flaw, and a plate with many cracks
// builds in a time that does not grow with cracks x bonds.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/discretization/crack_cut.hpp"
#include "orthopd/discretization/flaw_grid.hpp"
#include "orthopd/model/model.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {

// crack_cuts' tolerance in build_bonds.
double cut_tolerance(const Scene& s) { return 1e-9 * s.lattice.dx; }

// The bonds of the scene whose intact flag differs from testing every crack.
std::size_t bonds_unlike_every_crack(const Scene& s, PointOrder order) {
  const Lattice lat = build_lattice(s, order);
  const Stencil st = build_stencil(s.lattice.dx, s.lattice.horizon_ratio, s.lattice_rotation_deg());
  const Bonds bonds = build_bonds(s, lat, st, build_law(s, st));
  std::size_t unlike = 0, cut = 0;
  for (std::size_t i = 0; i < bonds.points; ++i) {
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      bool brute = false;
      for (const Crack& c : s.cracks)
        brute = brute || crack_cuts(c, {lat.x[i], lat.y[i]}, {lat.x[j], lat.y[j]}, cut_tolerance(s));
      unlike += bonds.is_intact(i, k) == brute;
      cut += brute;
    });
  }
  EXPECT_GT(cut, 0u);
  EXPECT_EQ(bonds.cut_by_cracks, cut / 2);
  return unlike;
}

// The points whose near_flaw flag differs from testing every hole and crack.
std::size_t points_unlike_every_flaw(const Scene& s) {
  const Model m = build_model(s);
  const double delta = s.horizon();
  std::size_t unlike = 0, near = 0;
  for (std::size_t i = 0; i < m.lattice.size(); ++i) {
    const Vec2 p{m.lattice.x[i], m.lattice.y[i]};
    bool flaw = false;
    for (const Hole& h : s.holes) flaw = flaw || std::hypot(p[0] - h.center[0], p[1] - h.center[1]) - h.radius <= delta;
    for (const Crack& c : s.cracks) flaw = flaw || distance_to_segment(p, c.a, c.b) <= delta;
    unlike += bool(m.near_flaw[i]) != flaw;
    near += flaw;
  }
  EXPECT_GT(near, 0u);
  EXPECT_LT(near, m.lattice.size());
  return unlike;
}

// `short_ones` cracks of one to three dx at random places and angles, then `long_ones` from
// the bottom edge to the top, all drawn from `seed`, on a plate of half-sides hx, hy.
void add_random_cracks(Scene& s, double hx, double hy, int short_ones, int long_ones, std::uint32_t seed) {
  const double dx = s.lattice.dx;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-hx, hx), y(-hy, hy), angle(0, std::numbers::pi), length(dx, 3 * dx);
  auto polar = [&](double cx, double cy, double len, double a) {
    s.cracks.push_back({{cx - 0.5 * len * std::cos(a), cy - 0.5 * len * std::sin(a)},
                        {cx + 0.5 * len * std::cos(a), cy + 0.5 * len * std::sin(a)}});
  };
  for (int c = 0; c < short_ones; ++c) polar(x(rng), y(rng), length(rng), angle(rng));
  for (int c = 0; c < long_ones; ++c) s.cracks.push_back({{x(rng), -hy}, {x(rng), hy}});
}

// A 40 x 30 mm plate (80 x 60 sites) with every kind of crack the grid must not miss.
Scene cracked_plate(std::uint32_t seed) {
  Scene s = scenes::elastic_plate(40e-3, 30e-3, 0.5e-3);
  const double dx = s.lattice.dx, hx = 20e-3, hy = 15e-3;
  add_random_cracks(s, hx, hy, 300, 4, seed);
  s.cracks.push_back({{-hx, -hy}, {hx, hy}});           // the diagonals
  s.cracks.push_back({{hx, -hy}, {-hx, hy + 5 * dx}});  // beyond the plate
  // Along the edges of the grid's cells (4 and 5 sites a side, for bonds and near_flaw),
  // along lattice rows and columns (through points) and half-way between them.
  for (double side : {4 * dx, 5 * dx}) {
    s.cracks.push_back({{-hx + 3 * side, -hy + 2 * side}, {-hx + 3 * side, -hy + 4 * side}});
    s.cracks.push_back({{-hx + side, -hy + 5 * side}, {-hx + 6 * side, -hy + 5 * side}});
  }
  s.cracks.push_back({{-5e-3, -hy + 20.5 * dx}, {5e-3, -hy + 20.5 * dx}});
  s.cracks.push_back({{-hx + 40.5 * dx, 0}, {-hx + 40.5 * dx, 10e-3}});
  s.cracks.push_back({{-hx + 30 * dx, -10e-3}, {-hx + 30 * dx, 0}});
  // Touching the plate's edges: from an edge inwards, along an edge, at a corner.
  s.cracks.push_back({{-hx, 2e-3}, {-hx + 4 * dx, 2e-3}});
  s.cracks.push_back({{-10e-3, hy}, {-4e-3, hy}});
  s.cracks.push_back({{hx, -hy}, {hx - 2 * dx, -hy + 2 * dx}});
  return s;
}

}  // namespace

TEST(FlawGrid, CutsTheBondsThatEveryCrackTestedCuts) {
  for (std::uint32_t seed : {1u, 2u}) {
    EXPECT_EQ(bonds_unlike_every_crack(cracked_plate(seed), PointOrder::column_strips), 0u) << "seed " << seed;
  }
  EXPECT_EQ(bonds_unlike_every_crack(cracked_plate(3), PointOrder::morton), 0u);
}

// The same on lattices turned with the fibers (docs/model.md section 18), whose grid is in the
// lattice's frame: random cracks, long ones, cracks along the turned lattice's own rows and
// columns (through points and half-way between them) and along the plate's edges.
Scene cracked_turned_plate(double theta, LatticeOrientation orientation, std::uint32_t seed) {
  Scene s = scenes::on_turned_lattice(scenes::elastic_plate(30e-3, 20e-3, 0.5e-3), theta, orientation);
  const double dx = s.lattice.dx, hx = 15e-3, hy = 10e-3;
  add_random_cracks(s, hx, hy, 120, 3, seed);
  s.cracks.push_back({{-hx, -hy}, {hx, hy}});
  // Along the lattice's rows and columns, through sites (a whole number of dx from the
  // box's corner, plus dx/2) and half-way between them, 8 dx long.
  const Lattice lat = build_lattice(s);
  for (const double offset : {0.5, 1.0})
    for (const int axis : {0, 1}) {
      const double across =
          (axis == 0 ? lat.v0 : lat.u0) + (std::floor((axis == 0 ? lat.ny : lat.nx) / 2) + offset) * dx;
      const double along = (axis == 0 ? lat.u0 + lat.nx / 2 * dx : lat.v0 + lat.ny / 2 * dx) - 4 * dx;
      const Vec2 a = axis == 0 ? Vec2{along, across} : Vec2{across, along};
      const Vec2 b = axis == 0 ? Vec2{along + 8 * dx, across} : Vec2{across, along + 8 * dx};
      s.cracks.push_back({lat.to_plate(a), lat.to_plate(b)});
    }
  s.cracks.push_back({{-hx, 2e-3}, {-hx + 4 * dx, 2e-3}});
  s.cracks.push_back({{-10e-3, hy}, {-4e-3, hy}});
  return s;
}

TEST(FlawGrid, CutsTheBondsThatEveryCrackTestedCutsOnATurnedLattice) {
  struct Case {
    double theta;
    LatticeOrientation orientation;
  };
  for (const Case c : {Case{30, LatticeOrientation::fibers}, Case{-30, LatticeOrientation::fibers},
                       Case{45, LatticeOrientation::fibers}, Case{10, LatticeOrientation::fibers},
                       Case{0, LatticeOrientation::fibers_diagonal}}) {
    const Scene s = cracked_turned_plate(c.theta, c.orientation, 5);
    ASSERT_NE(s.lattice_rotation_deg(), 0.0);
    EXPECT_EQ(bonds_unlike_every_crack(s, PointOrder::column_strips), 0u)
        << "theta " << c.theta << ", " << to_string(c.orientation);
  }
  EXPECT_EQ(bonds_unlike_every_crack(cracked_turned_plate(30, LatticeOrientation::fibers, 6), PointOrder::morton), 0u);
}

TEST(FlawGrid, MarksThePointsNearAFlawThatEveryFlawTestedMarksOnATurnedLattice) {
  for (const double theta : {30.0, 45.0}) {
    Scene s = cracked_turned_plate(theta, LatticeOrientation::fibers, 7);
    s.holes.push_back({{-8e-3, 5e-3}, 2e-3});
    s.holes.push_back({{15e-3, 0}, 4e-3});  // cut by the right edge
    s.holes.push_back({{0, -6e-3}, 1.1 * s.lattice.dx});
    EXPECT_EQ(points_unlike_every_flaw(s), 0u) << "theta " << theta;
  }
}

// A bond whose end lies within the tolerance behind a crack line is cut by the crack even
// when the crack is far away: crack_cuts finds where the bond's line meets the crack line,
// 60 dx before the bond when the bond is that close to parallel to it.
TEST(FlawGrid, CutsABondFarFromTheCrackAsEveryCrackTestedDoes) {
  Scene s = scenes::elastic_plate(40e-3, 30e-3, 0.5e-3);
  const double dx = s.lattice.dx, tol = cut_tolerance(s);
  const Vec2 L{-20e-3 + 70.5 * dx, -15e-3 + 30.5 * dx}, Q{L[0] + dx, L[1]};  // sites (70, 30), (71, 30)
  const double behind = 0.99 * tol, slope = behind / 60 / dx;  // L: 0.99 tol behind the line, Q: 1.0065 tol
  auto line = [&](double x) { return Vec2{x, L[1] + behind + slope * (x - L[0])}; };
  const Crack far{line(L[0] - 61 * dx), line(L[0] - 59 * dx)};
  ASSERT_TRUE(crack_cuts(far, L, Q, tol));
  ASSERT_GT(distance_to_segment(L, far.a, far.b), 50 * dx);
  s.cracks.push_back(far);
  EXPECT_EQ(bonds_unlike_every_crack(s, PointOrder::column_strips), 0u);
}

TEST(FlawGrid, MarksThePointsNearAFlawThatEveryFlawTestedMarks) {
  Scene s = cracked_plate(4);
  s.holes.push_back({{-8e-3, 5e-3}, 2e-3});
  s.holes.push_back({{20e-3, 0}, 4e-3});  // cut by the right edge
  s.holes.push_back({{0, -6e-3}, 1.1 * s.lattice.dx});
  EXPECT_EQ(points_unlike_every_flaw(s), 0u);
}

TEST(FlawGrid, ListsALongCrackAlongItNotInItsBox) {
  Scene s = scenes::elastic_plate(40e-3, 40e-3, 0.5e-3);  // 80 x 80 sites
  s.cracks.push_back({{-20e-3, -20e-3}, {20e-3, 20e-3}});
  const Lattice lat = build_lattice(s);
  const FlawGrid grid = FlawGrid::of_cracks(s, lat, 3 * s.lattice.dx);  // cells of 4 x 4 sites
  ASSERT_EQ(grid.cell_sites(), 4);
  EXPECT_EQ(grid.near(0, 0).size(), 1u);
  EXPECT_EQ(grid.near(79, 79).size(), 1u);
  EXPECT_TRUE(grid.near(79, 0).empty());
  // The 20 rows of cells along the diagonal, each with the 5 or 6 columns within 2 mm of
  // its part of the crack: not the 400 cells of its box.
  EXPECT_LE(grid.entries(), 20u * 6u);
}

// 10,000 cracks 1 mm long on the 70 x 40 mm plate of the paper's concrete scenes (68,000
// points): testing every bond against every crack took minutes, the grid takes about a
// second.
TEST(FlawGrid, TenThousandCracksBuildInSeconds) {
  Scene s = scenes::elastic_plate(70e-3, 40e-3, 0.2e-3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(-34e-3, 34e-3), y(-19e-3, 19e-3), angle(0, std::numbers::pi);
  for (int c = 0; c < 10000; ++c) {
    const double cx = x(rng), cy = y(rng), a = angle(rng), h = 0.5e-3;
    s.cracks.push_back({{cx - h * std::cos(a), cy - h * std::sin(a)}, {cx + h * std::cos(a), cy + h * std::sin(a)}});
  }
  const auto start = std::chrono::steady_clock::now();
  const Model m = build_model(s);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  build with 10,000 cracks: %.2f s, %zu bonds cut\n", seconds, m.bonds.cut_by_cracks);
  EXPECT_GT(m.bonds.cut_by_cracks, 10000u);
  EXPECT_LT(seconds, 30.0);  // generous for a loaded machine and the sanitizer build
}
