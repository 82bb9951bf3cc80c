// The lattice turned with the fibers (lattice.orientation = "fibers" or "fibers-diagonal",
// docs/model.md section 18): which sites are points, where they and their neighbours are,
// which bonds are fibers, storage orders, grips; a scene and its mirror image giving the
// mirrored run; and the orientations that leave the lattice unturned giving the bits of
// the axis-aligned lattice, run folder and all.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/discretization/lattice.hpp"
#include "orthopd/discretization/loading.hpp"
#include "orthopd/law/law.hpp"
#include "orthopd/law/stencil.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/output/hdf5_file.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/bitwise.hpp"
#include "../common/test_files.hpp"
#include "../common/test_scenes.hpp"

namespace fs = std::filesystem;
using namespace orthopd;
using test_files::fresh_dir;

namespace {

constexpr double pi = std::numbers::pi;
constexpr auto fibers = LatticeOrientation::fibers;
constexpr auto diagonal = LatticeOrientation::fibers_diagonal;

// A 20 x 12 mm plate at dx = 0.5 mm (40 x 24 cells) with a hole inside and one that
// touches the bottom edge, fibers at theta on a lattice turned as `orientation` asks.
Scene holed_plate(double theta, LatticeOrientation orientation = fibers) {
  Scene s = scenes::on_turned_lattice(scenes::elastic_plate(20e-3, 12e-3, 0.5e-3), theta, orientation);
  s.holes.push_back({{-4e-3, 1.5e-3}, 2.2e-3});
  s.holes.push_back({{6e-3, -4e-3}, 2e-3});
  return s;
}

struct Turn {
  double theta;
  LatticeOrientation orientation;
  double rotation;  // deg, worked out by hand from docs/model.md section 18
  // The lattice offset along the fibers: the fiber bonds are its multiples within the horizon.
  int fa, fb;
};

// 30 deg and its mirror, 60 deg (turned by -30, fibers along the lattice's j axis), 45 deg
// (turned by -45) and the diagonal discretisation of 0 deg (turned by 45, fibers along (1, -1)).
const Turn turns[] = {{30, fibers, 30, 1, 0},
                      {-30, fibers, -30, 1, 0},
                      {60, fibers, -30, 0, 1},
                      {45, fibers, -45, 0, 1},
                      {0, diagonal, 45, 1, -1}};

std::string name_of(const Turn& t) {
  std::ostringstream s;
  s << "theta = " << t.theta << ", " << to_string(t.orientation);
  return s.str();
}

bool in_plate(const Scene& s, const Vec2& p) {
  return std::abs(p[0]) < 0.5 * s.plate.width && std::abs(p[1]) < 0.5 * s.plate.height &&
         std::none_of(s.holes.begin(), s.holes.end(), [&](const Hole& h) { return inside(h, p); });
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Site (i, j)'s position, from the rotation in degrees (not from the lattice's cos_r, sin_r).
Vec2 site_position(const Lattice& lat, double rotation_deg, std::int32_t i, std::int32_t j) {
  const double r = rotation_deg * pi / 180, u = lat.u0 + (i + 0.5) * lat.dx, v = lat.v0 + (j + 0.5) * lat.dx;
  return {std::cos(r) * u - std::sin(r) * v, std::sin(r) * u + std::cos(r) * v};
}

}  // namespace

// --- construction ---------------------------------------------------------------------

TEST(TurnedLattice, PointsAreExactlyTheSitesInsideThePlateAndOutsideTheHoles) {
  for (const Turn& t : turns) {
    SCOPED_TRACE(name_of(t));
    const Scene s = holed_plate(t.theta, t.orientation);
    const Lattice lat = build_lattice(s);
    ASSERT_TRUE(lat.turned());
    EXPECT_EQ(lat.rotation_deg, t.rotation);
    const double tol = 1e-12 * lat.dx;
    // Every point: inside the plate, outside the holes, at its site's position, found
    // from its site and from its position.
    for (std::size_t p = 0; p < lat.size(); ++p) {
      const Vec2 at{lat.x[p], lat.y[p]};
      ASSERT_TRUE(in_plate(s, at)) << "point " << p << " at " << at[0] << ", " << at[1];
      const Vec2 want = site_position(lat, t.rotation, lat.ix[p], lat.iy[p]);
      ASSERT_NEAR(at[0], want[0], tol);
      ASSERT_NEAR(at[1], want[1], tol);
      ASSERT_EQ(lat.find(lat.ix[p], lat.iy[p]), std::int32_t(p));
      const auto cell = lat.cell_of(at);
      ASSERT_EQ(cell[0], lat.ix[p]);
      ASSERT_EQ(cell[1], lat.iy[p]);
    }
    // Every site of the box, and of a ring of sites around it: a point exactly when it
    // lies in the plate, so the box misses none of the plate.
    std::size_t in = 0;
    for (std::int32_t j = -1; j <= lat.ny; ++j)
      for (std::int32_t i = -1; i <= lat.nx; ++i) {
        const bool want = in_plate(s, site_position(lat, t.rotation, i, j));
        ASSERT_EQ(lat.find(i, j) >= 0, want) << "site " << i << ", " << j;
        in += want;
      }
    EXPECT_EQ(in, lat.size());
    // The canonical order is row-major over the sites.
    for (std::size_t c = 1; c < lat.size(); ++c)
      ASSERT_LT(lat.site(lat.ix[lat.canonical[c - 1]], lat.iy[lat.canonical[c - 1]]),
                lat.site(lat.ix[lat.canonical[c]], lat.iy[lat.canonical[c]]));
  }
}

// A turned lattice has about one point per dx^2 of the plate (less the holes), within the
// cells its jagged outline cuts: its perimeter over dx. Measured: 958 points against an
// area of 960.0 dx^2 at 30, -30 and 60 deg (845 against 848.9 with the holes), 940 (828) at
// 45 deg and on the diagonal turn: within 21 points, against a margin of 128 (181).
TEST(TurnedLattice, HasAPointPerCellOfThePlateWithinItsPerimeter) {
  for (const Turn& t : turns)
    for (const bool holes : {false, true}) {
      SCOPED_TRACE(name_of(t) + (holes ? ", holes" : ""));
      Scene s = holed_plate(t.theta, t.orientation);
      if (!holes) s.holes.clear();
      const Lattice lat = build_lattice(s);
      const double dx = s.lattice.dx;
      double area = s.plate.width * s.plate.height, perimeter = 2 * (s.plate.width + s.plate.height);
      for (const Hole& h : s.holes) {
        area -= pi * h.radius * h.radius;
        perimeter += 2 * pi * h.radius;
      }
      std::printf("  %s%s: %zu points, area / dx^2 = %.1f, box %d x %d\n", name_of(t).c_str(), holes ? ", holes" : "",
                  lat.size(), area / (dx * dx), lat.nx, lat.ny);
      EXPECT_NEAR(double(lat.size()), area / (dx * dx), perimeter / dx);
      // The box is the plate's bounding box in the lattice's frame, to a site.
      const double r = t.rotation * pi / 180, c = std::abs(std::cos(r)), sn = std::abs(std::sin(r));
      EXPECT_NEAR(lat.nx * dx, s.plate.width * c + s.plate.height * sn, dx);
      EXPECT_NEAR(lat.ny * dx, s.plate.width * sn + s.plate.height * c, dx);
      EXPECT_LE(double(lat.nx) * lat.ny, s.lattice_box_sites()) << "the size check's bound";
    }
  // The axis-aligned lattice: every cell.
  EXPECT_EQ(build_lattice(scenes::orthotropic_plate(0.0)).size(), 40u * 40u);
}

TEST(TurnedLattice, FrameAndPlateCoordinatesRoundTrip) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coord(-12e-3, 12e-3);
  for (const Turn& t : turns) {
    SCOPED_TRACE(name_of(t));
    const Lattice lat = build_lattice(holed_plate(t.theta, t.orientation));
    const double r = t.rotation * pi / 180;
    for (int n = 0; n < 1000; ++n) {
      const Vec2 p{coord(rng), coord(rng)};
      const Vec2 q = lat.to_frame(p), back = lat.to_plate(q);
      EXPECT_NEAR(back[0], p[0], 1e-17);  // m: a few ulp of 12 mm (1.7e-18)
      EXPECT_NEAR(back[1], p[1], 1e-17);
      // to_frame turns by -rotation.
      EXPECT_NEAR(q[0], std::cos(r) * p[0] + std::sin(r) * p[1], 1e-17);
      EXPECT_NEAR(q[1], -std::sin(r) * p[0] + std::cos(r) * p[1], 1e-17);
    }
  }
}

TEST(TurnedLattice, NeighbourAlongAnOffsetIsAtItsPlateFrameBondVector) {
  for (const Turn& t : turns) {
    SCOPED_TRACE(name_of(t));
    const Model m = build_model(holed_plate(t.theta, t.orientation));
    const Lattice& lat = m.lattice;
    const Stencil& st = m.stencil;
    EXPECT_EQ(st.cos_r, lat.cos_r);
    EXPECT_EQ(st.sin_r, lat.sin_r);
    double worst = 0;
    std::size_t bonds = 0;
    for (std::size_t i = 0; i < lat.size(); ++i)
      for (std::size_t k = 0; k < st.size(); ++k) {
        const std::int32_t j = lat.find(lat.ix[i] + st.a[k], lat.iy[i] + st.b[k]);
        ASSERT_EQ(m.bonds.exists(i, k), j >= 0);
        if (j < 0) continue;
        ASSERT_EQ(m.bonds.neighbor[m.bonds.slot(i, k)], j);
        worst =
            std::max({worst, std::abs(lat.x[j] - lat.x[i] - st.xi_x[k]), std::abs(lat.y[j] - lat.y[i] - st.xi_y[k])});
        ++bonds;
      }
    // Round-off of the positions (an ulp of 10 mm is 1.7e-18 m): measured at most 6.1e-18 m,
    // at 45 deg; a neighbour one site off would be dx = 5e-4 m away.
    EXPECT_LT(worst, 1e-15 * m.scene.plate.width) << "worst " << worst;
    EXPECT_EQ(bonds, 2 * m.bonds.pairs());
    for (std::size_t k = 0; k < st.size(); ++k) {
      // Turned by the lattice's angle, of the offset's length.
      const double r = t.rotation * pi / 180, u = st.a[k] * st.dx, v = st.b[k] * st.dx;
      EXPECT_NEAR(st.xi_x[k], std::cos(r) * u - std::sin(r) * v, 1e-15 * st.dx);
      EXPECT_NEAR(st.xi_y[k], std::sin(r) * u + std::cos(r) * v, 1e-15 * st.dx);
      EXPECT_NEAR(st.length[k], std::hypot(st.a[k], st.b[k]) * st.dx, 1e-15 * st.dx);
      EXPECT_EQ(st.xi_x[st.reverse[k]], -st.xi_x[k]);
      EXPECT_EQ(st.xi_y[st.reverse[k]], -st.xi_y[k]);
    }
  }
}

TEST(TurnedLattice, FiberBondsAreTheOffsetsAlongTheFibers) {
  for (const Turn& t : turns) {
    SCOPED_TRACE(name_of(t));
    const Scene s = holed_plate(t.theta, t.orientation);
    const Stencil st = build_stencil(s.lattice.dx, s.lattice.horizon_ratio, s.lattice_rotation_deg());
    const BondLaw law = build_law(s, st);
    std::size_t along = 0;
    for (std::size_t k = 0; k < st.size(); ++k) {
      // (a, b) = n (fa, fb) for a whole n.
      const bool fiber = st.a[k] * t.fb == st.b[k] * t.fa;
      EXPECT_EQ(bool(law.is_fiber[k]), fiber) << "offset (" << st.a[k] << ", " << st.b[k] << ")";
      along += fiber;
    }
    // +-1..+-3 along an axis, +-(1, 1) and +-(2, 2) along a diagonal (3.015 dx).
    EXPECT_EQ(along, t.fa * t.fb == 0 ? 6u : 4u);
    EXPECT_EQ(law.fiber_offsets, along);
  }
}

TEST(TurnedLattice, StorageOrdersGiveTheSamePointsBondsAndWeibullStrengths) {
  Scene s = holed_plate(30);
  s.material.weibull = Weibull{5.0, 17};
  s.cracks.push_back({{1e-3, -3e-3}, {4e-3, 2e-3}});
  const Model ref = build_model(s, PointOrder::row_major);
  ASSERT_FALSE(ref.bonds.break_q.empty());
  struct Order {
    PointOrder order;
    std::int32_t strip_width;
    const char* name;
  };
  for (const Order o :
       {Order{PointOrder::morton, 0, "Morton"}, Order{PointOrder::column_strips, 8, "strips of 8"},
        Order{PointOrder::column_strips, 12, "strips of 12"}, Order{PointOrder::column_strips, 0, "default strips"}}) {
    SCOPED_TRACE(o.name);
    const Model m = build_model(s, o.order, best_isa(), o.strip_width);
    ASSERT_EQ(m.lattice.size(), ref.lattice.size());
    EXPECT_EQ(m.bonds.cut_by_cracks, ref.bonds.cut_by_cracks);
    EXPECT_GT(m.bonds.cut_by_cracks, 0u);
    std::size_t moved = 0;
    for (std::size_t c = 0; c < ref.lattice.size(); ++c) {
      const std::int32_t i = m.lattice.canonical[c], r = ref.lattice.canonical[c];
      moved += i != r;
      ASSERT_EQ(m.lattice.ix[i], ref.lattice.ix[r]);
      ASSERT_EQ(m.lattice.iy[i], ref.lattice.iy[r]);
      ASSERT_EQ(m.lattice.x[i], ref.lattice.x[r]);
      ASSERT_EQ(m.lattice.y[i], ref.lattice.y[r]);
      for (std::size_t k = 0; k < m.stencil.size(); ++k) {
        ASSERT_EQ(m.bonds.exists(i, k), ref.bonds.exists(r, k));
        if (!m.bonds.exists(i, k)) continue;
        ASSERT_EQ(m.bonds.is_intact(i, k), ref.bonds.is_intact(r, k));
        // The strengths come from the ends' lattice coordinates, not their storage.
        ASSERT_EQ(m.bonds.break_q[m.bonds.slot(i, k)], ref.bonds.break_q[ref.bonds.slot(r, k)]);
      }
    }
    if (o.order == PointOrder::morton) {
      EXPECT_GT(moved, ref.lattice.size() / 2) << "another storage order";
    }
  }
}

TEST(TurnedLattice, GripsHoldThePointsWithinGripDepthOfTheGrippedEdges) {
  for (const Turn& t : turns)
    for (const Grips grips : {Grips::top_bottom, Grips::left_right})
      for (const double depth : {0.0, 0.4e-3, 1.3e-3}) {
        SCOPED_TRACE(name_of(t) + ", " + to_string(grips) + ", depth " + std::to_string(depth));
        Scene s = holed_plate(t.theta, t.orientation);
        s.holes.clear();
        s.loading.grips = grips;
        if (depth > 0) s.loading.grip_depth = depth;
        const Lattice lat = build_lattice(s);
        const GripLoading g = build_grips(s, lat);
        const int axis = grips == Grips::left_right ? 0 : 1;
        const double half = 0.5 * (axis == 0 ? s.plate.width : s.plate.height), d = s.grip_depth();
        std::vector<std::int32_t> low, high;
        for (std::int32_t i : lat.canonical) {
          const double c = axis == 0 ? lat.x[i] : lat.y[i];
          if (c <= -half + d) low.push_back(i);
          if (c >= half - d) high.push_back(i);
        }
        ASSERT_FALSE(low.empty());
        ASSERT_FALSE(high.empty());
        EXPECT_EQ(g.negative, low);
        EXPECT_EQ(g.positive, high);
        // About a layer d deep along the gripped edge (the other side's length over dx per dx of depth).
        const double edge = axis == 0 ? s.plate.height : s.plate.width, per_layer = edge / s.lattice.dx;
        EXPECT_NEAR(double(low.size()), per_layer * d / s.lattice.dx, per_layer) << "grip points";
        EXPECT_NEAR(double(high.size()), per_layer * d / s.lattice.dx, per_layer);
      }
}

// The loader accepts a grip depth from dx/2, the depth of the first row of points on the
// axis-aligned lattice. On a lattice turned by 45 deg the points nearest an edge lie up to
// dx/sqrt(2) from it: here 0.343 mm, so a 0.3 mm grip held no point and the plate was not
// loaded at all (the run "complete", every crack time "never"). The model refuses it.
TEST(TurnedLattice, AGripDepthThatHoldsNoPointIsRefused) {
  Scene s = holed_plate(45);
  s.holes.clear();
  s.source_path = "scene.toml";
  s.loading.grip_depth = 0.3e-3;
  const Lattice lat = build_lattice(s);
  double nearest = 1;
  for (std::size_t i = 0; i < lat.size(); ++i) nearest = std::min(nearest, lat.y[i] + 0.5 * s.plate.height);
  ASSERT_GT(nearest, 0.3e-3);
  ASSERT_LE(nearest, 0.5e-3 / std::numbers::sqrt2);
  ASSERT_TRUE(build_grips(s, lat).negative.empty());
  try {
    build_model(s);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "scene.toml: loading.grip_depth = 0.0003 m holds no point along the bottom edge (the lattice is turned "
              "by -45 deg): the points nearest it are 0.000343146 m from it; use a larger loading.grip_depth");
  }
  // A depth beyond them holds a row of points along each edge: 20 mm / (dx sqrt(2)) of them.
  s.loading.grip_depth = 0.35e-3;
  const Model m = build_model(s);
  EXPECT_EQ(m.grips.negative.size(), 28u);
  EXPECT_EQ(m.grips.positive.size(), 28u);
}

// What a run on a turned lattice says of it: derived.json's lattice_rotation_deg and the
// attribute of fields.h5's /points (its ix, iy count along the turned axes); neither on the
// axis-aligned lattice, so the files of every earlier scene stay as they were.
TEST(TurnedLattice, TheRunFolderRecordsTheTurn) {
  for (const Turn& t : {turns[0], turns[2], turns[4]}) {
    SCOPED_TRACE(name_of(t));
    Scene s = holed_plate(t.theta, t.orientation);
    s.time.end = 2e-7;
    s.output.displacement = true;
    s.output.snapshot_at = {0.0};
    Model m = build_model(s);
    EXPECT_EQ(nlohmann::json::parse(derived_json(m))["lattice_rotation_deg"], t.rotation);
    const fs::path dir = fresh_dir("turn-recorded");
    RunOptions opt;
    opt.log = false;
    opt.out_dir = dir.string();
    run_model(m, opt);
    const Hdf5File h5((dir / "fields.h5").string(), Hdf5File::Mode::read);
    EXPECT_EQ(h5.attribute_double("/points", "lattice_rotation_deg"), t.rotation);
    EXPECT_EQ(nlohmann::json::parse(read_text(dir / "derived.json"))["lattice_rotation_deg"], t.rotation);
    fs::remove_all(dir);
  }
  EXPECT_FALSE(nlohmann::json::parse(derived_json(build_model(holed_plate(45, LatticeOrientation::axes))))
                   .contains("lattice_rotation_deg"));
}

// --- mirror symmetry --------------------------------------------------------------------

namespace {

// A 20 x 12 mm plate (40 x 24 cells) pulled apart from a strain-rate start (no wave from the
// grips), that breaks from a hole and a crack within 8 us: the fibers at theta and the crack
// at crack_deg, on the lattice the orientation asks for. Mirrored about x = 0: fibers at
// -theta, the crack at -crack_deg, the hole and the crack's centre at -x.
Scene breaking_plate(double theta, double crack_deg, bool mirrored, LatticeOrientation o = fibers) {
  Scene s = scenes::on_turned_lattice(scenes::elastic_plate(20e-3, 12e-3, 0.5e-3), theta, o);
  const double m = mirrored ? -1.0 : 1.0, a = crack_deg * pi / 180, h = 2.5e-3;
  s.material.theta_deg = m * theta;
  s.material.s_m0 = 0.003;
  s.material.s_a0 = 0.0045;
  s.loading.mode = LoadMode::strain_rate;
  s.loading.velocity = 10.0;
  s.contact.enabled = true;
  s.holes.push_back({{m * 4e-3, 1e-3}, 1.5e-3});
  const Vec2 c{m * -3e-3, -1e-3}, t{m * h * std::cos(a), h * std::sin(a)};
  s.cracks.push_back({{c[0] - t[0], c[1] - t[1]}, {c[0] + t[0], c[1] + t[1]}});
  s.time.dt = 5e-8;
  s.time.end = 8e-6;
  s.metrics.damage_at = {3e-6, 6e-6};
  return s;
}

RunResult run_quietly(const Scene& s) {
  Model m = build_model(s);
  RunOptions opt;
  opt.log = false;
  return run_model(m, opt);
}

std::string summary(const RunResult& r) {
  auto t = [](const std::optional<double>& x) { return x ? std::to_string(*x * 1e6) : std::string("never"); };
  std::ostringstream o;
  o << "t_break " << t(r.times.t_break) << " us at (" << r.times.break_where[0] << ", " << r.times.break_where[1]
    << "), t_init " << t(r.times.t_init) << ", t_init_flaw " << t(r.times.t_init_flaw) << ", t_edge "
    << t(r.times.t_edge) << ", t_fail " << t(r.times.t_fail) << "; damage points " << r.damage_at[0].count << ", "
    << r.damage_at[1].count << ", final " << r.damage_points_final << "; broken bonds " << r.broken_bonds_final
    << "; crack path " << r.path.direction_deg << " deg, alignment " << r.path.alignment;
  return o.str();
}

// The mirror of the lattice site (i, j): the mirrored lattice is turned the other way
// (Scene::lattice_rotation_deg is odd in theta), and its box is the mirror of this one's.
std::int32_t mirrored_point(const Lattice& mirror, const Lattice& lat, std::size_t p) {
  return mirror.find(lat.nx - 1 - lat.ix[p], lat.iy[p]);
}

}  // namespace

// The model of the mirrored scene is the mirror image of the scene's: every point at (-x, y)
// (to an ulp of the positions: they are computed, not copied), every bond along (-a, b) for
// (a, b), the same bonds cut by the crack, the same fibers, grips and points near a flaw.
TEST(TurnedLattice, AMirroredSceneBuildsTheMirroredModel) {
  struct Case {
    double theta, crack;
    LatticeOrientation o;
  };
  for (const Case c : {Case{30, 45, fibers}, Case{15, 45, fibers}, Case{60, 20, fibers}, Case{45, 30, fibers},
                       Case{10, 45, diagonal}, Case{45, 30, LatticeOrientation::axes}}) {
    SCOPED_TRACE("theta = " + std::to_string(c.theta) + ", crack at " + std::to_string(c.crack) + ", " +
                 to_string(c.o));
    const Model a = build_model(breaking_plate(c.theta, c.crack, false, c.o));
    const Model b = build_model(breaking_plate(c.theta, c.crack, true, c.o));
    ASSERT_EQ(b.lattice.rotation_deg, -a.lattice.rotation_deg);
    ASSERT_EQ(a.lattice.nx, b.lattice.nx);
    ASSERT_EQ(a.lattice.ny, b.lattice.ny);
    ASSERT_EQ(a.lattice.size(), b.lattice.size());
    ASSERT_GT(a.bonds.cut_by_cracks, 0u);
    EXPECT_EQ(a.bonds.cut_by_cracks, b.bonds.cut_by_cracks);
    EXPECT_NEAR(a.dt_crit, b.dt_crit, 1e-14 * a.dt_crit);  // a sum over the family, in another order
    const Stencil& st = a.stencil;
    std::vector<std::size_t> mirrored_offset(st.size());
    for (std::size_t k = 0; k < st.size(); ++k)
      for (std::size_t q = 0; q < st.size(); ++q)
        if (b.stencil.a[q] == -st.a[k] && b.stencil.b[q] == st.b[k]) mirrored_offset[k] = q;
    for (std::size_t k = 0; k < st.size(); ++k) {
      const std::size_t q = mirrored_offset[k];
      EXPECT_EQ(b.stencil.xi_x[q], -st.xi_x[k]);
      EXPECT_EQ(b.stencil.xi_y[q], st.xi_y[k]);
      EXPECT_EQ(b.law.is_fiber[q], a.law.is_fiber[k]);
      EXPECT_EQ(b.law.force_coef[q], a.law.force_coef[k]);
    }
    const double ulp = 1e-17;  // m, a few ulp of 10 mm
    std::vector<std::int32_t> image(a.lattice.size());
    for (std::size_t p = 0; p < a.lattice.size(); ++p) {
      const std::int32_t m = mirrored_point(b.lattice, a.lattice, p);
      ASSERT_GE(m, 0) << "no mirror image of site " << a.lattice.ix[p] << ", " << a.lattice.iy[p];
      image[p] = m;
      ASSERT_NEAR(b.lattice.x[m], -a.lattice.x[p], ulp);
      ASSERT_NEAR(b.lattice.y[m], a.lattice.y[p], ulp);
      EXPECT_EQ(b.near_flaw[m], a.near_flaw[p]);
      EXPECT_EQ(b.near_edge[m], a.near_edge[p]);
    }
    for (std::size_t p = 0; p < a.lattice.size(); ++p)
      for (std::size_t k = 0; k < st.size(); ++k) {
        const std::size_t m = std::size_t(image[p]), q = mirrored_offset[k];
        ASSERT_EQ(b.bonds.exists(m, q), a.bonds.exists(p, k));
        if (!a.bonds.exists(p, k)) continue;
        ASSERT_EQ(b.bonds.neighbor[b.bonds.slot(m, q)], image[std::size_t(a.bonds.neighbor[a.bonds.slot(p, k)])]);
        ASSERT_EQ(b.bonds.is_intact(m, q), a.bonds.is_intact(p, k)) << "cut by the crack in one scene only";
      }
    auto mirrored = [&](std::vector<std::int32_t> points) {
      for (std::int32_t& i : points) i = image[std::size_t(i)];
      std::sort(points.begin(), points.end());
      return points;
    };
    auto sorted = [](std::vector<std::int32_t> v) {
      std::sort(v.begin(), v.end());
      return v;
    };
    EXPECT_EQ(mirrored(a.grips.negative), sorted(b.grips.negative));
    EXPECT_EQ(mirrored(a.grips.positive), sorted(b.grips.positive));
  }
}

// The words: a scene and its mirror image give the same crack times and damage
// counts and the mirrored crack path. The mirrored run is not the same bits mirrored: each
// point sums its bonds in stencil order, which the mirror reverses along a, so forces differ
// in the last bit, and a chaotic crack may amplify that (measured: fibers at 15 deg with
// this crack give 67 and 66 damage points at 3 us). On these scenes every crack time and
// count is the same: theta 30 deg turned (the lead's concrete-30 check, on 930 points; the
// crack path 6.737 vs 173.263 deg, t_fail 7.6 us), and 45 deg on the axis-aligned lattice
// (13.099 vs 166.901 deg, t_fail 5.7 us); the sums behind the path only to round-off (they
// run over the points in lattice order, which the mirror reverses along each row).
TEST(TurnedLattice, AMirroredSceneGivesTheSameCrackTimesAndTheMirroredPath) {
  struct Case {
    double theta, crack;
    LatticeOrientation o;
  };
  for (const Case c : {Case{30, 45, fibers}, Case{45, 30, LatticeOrientation::axes}}) {
    SCOPED_TRACE("theta = " + std::to_string(c.theta) + ", crack at " + std::to_string(c.crack) + ", " +
                 to_string(c.o));
    const RunResult a = run_quietly(breaking_plate(c.theta, c.crack, false, c.o));
    const RunResult b = run_quietly(breaking_plate(c.theta, c.crack, true, c.o));
    std::printf("  %s\n  mirrored: %s\n", summary(a).c_str(), summary(b).c_str());
    // Every metric happened, so that each comparison means something.
    ASSERT_TRUE(a.times.t_break && a.times.t_init && a.times.t_init_flaw && a.times.t_edge && a.times.t_fail);
    ASSERT_GT(a.damage_at[0].count, 10);
    EXPECT_EQ(a.times.t_break, b.times.t_break);
    EXPECT_EQ(a.times.t_init, b.times.t_init);
    EXPECT_EQ(a.times.t_init_flaw, b.times.t_init_flaw);
    EXPECT_EQ(a.times.t_edge, b.times.t_edge);
    EXPECT_EQ(a.times.t_fail, b.times.t_fail);
    ASSERT_EQ(a.damage_at.size(), b.damage_at.size());
    for (std::size_t k = 0; k < a.damage_at.size(); ++k) EXPECT_EQ(a.damage_at[k].count, b.damage_at[k].count);
    EXPECT_EQ(a.damage_points_initial, b.damage_points_initial);
    EXPECT_EQ(a.damage_points_final, b.damage_points_final);
    EXPECT_EQ(a.broken_bonds_final, b.broken_bonds_final);
    EXPECT_EQ(a.path.broken_by_stretch, b.path.broken_by_stretch);
    // The first bond broken (a single one on these scenes) at the mirrored place.
    EXPECT_NEAR(b.times.break_where[0], -a.times.break_where[0], 1e-17);
    EXPECT_NEAR(b.times.break_where[1], a.times.break_where[1], 1e-17);
    EXPECT_NEAR(b.path.direction_deg, 180.0 - a.path.direction_deg, 1e-9);
    EXPECT_NEAR(b.path.alignment, a.path.alignment, 1e-12);
    EXPECT_NEAR(b.path.damage_x_rms, a.path.damage_x_rms, 1e-12 * a.path.damage_x_rms);
    EXPECT_NEAR(b.path.damage_y_rms, a.path.damage_y_rms, 1e-12 * a.path.damage_y_rms);
  }
}

// What the comparisons above catch: the fibers mirrored but not the crack. Measured: the
// first bond breaks at the other end of the hole, t_fail 7.8 instead of 7.6 us, 29 damage
// points at 3 us instead of 45, the crack path at 168.06 instead of 173.26 deg.
TEST(TurnedLattice, AHalfMirroredSceneGivesAnotherRun) {
  const RunResult a = run_quietly(breaking_plate(30, 45, false));
  Scene half = breaking_plate(30, 45, false);
  half.material.theta_deg = -30;
  const RunResult b = run_quietly(half);
  std::printf("  %s\n  half mirrored: %s\n", summary(a).c_str(), summary(b).c_str());
  EXPECT_GT(std::abs(b.times.break_where[0] + a.times.break_where[0]), 1e-3);
  EXPECT_NE(a.times.t_fail, b.times.t_fail);
  EXPECT_NE(a.damage_at[0].count, b.damage_at[0].count);
  EXPECT_GT(std::abs(b.path.direction_deg - (180.0 - a.path.direction_deg)), 1.0);
}

// --- orientations that leave the lattice unturned ---------------------------------------

namespace {

// The files of a run folder, relative to it, sorted.
std::vector<std::string> files_of(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

// metrics.json without what may differ between the two scenes' runs: the timings, and the
// scene hash, which tells the scenes apart by design (the resolved scene records the key).
nlohmann::json physics_of(const std::string& metrics_json) {
  nlohmann::json j = nlohmann::json::parse(metrics_json);
  for (const char* k : {"wall_s", "loop_s", "bond_updates_per_s", "phases_s", "peak_resident_bytes", "scene_hash"}) {
    EXPECT_TRUE(j.contains(k)) << k;
    j.erase(k);
  }
  return j;
}

// Every dataset of fields.h5 and the root's attributes, bit for bit (doubles by their bytes:
// the series' energies are NaN between energy samples); the scene's own attributes but lattice.orientation.
void expect_same_fields(const fs::path& a, const fs::path& b) {
  const Hdf5File x(a.string(), Hdf5File::Mode::read), y(b.string(), Hdf5File::Mode::read);
  for (const char* attr : {"format", "status", "scene", "revision"})
    EXPECT_EQ(x.attribute_string("/", attr), y.attribute_string("/", attr)) << attr;
  for (const char* attr : {"complete", "snapshots", "points"})
    EXPECT_EQ(x.attribute_integer("/", attr), y.attribute_integer("/", attr)) << attr;
  EXPECT_EQ(x.attribute_double("/", "dt"), y.attribute_double("/", "dt"));
  EXPECT_EQ(physics_of(x.attribute_string("/", "metrics_json")), physics_of(y.attribute_string("/", "metrics_json")));
  EXPECT_FALSE(x.has_attribute("/points", "lattice_rotation_deg"));
  EXPECT_FALSE(y.has_attribute("/points", "lattice_rotation_deg"));
  for (const char* attr : {"nx", "ny"})
    EXPECT_EQ(x.attribute_integer("/points", attr), y.attribute_integer("/points", attr)) << attr;
  std::vector<std::string> datasets{"/snapshot_times", "/snapshot_steps"};
  for (const char* group : {"/points", "/series"})
    for (const std::string& c : x.children(group)) datasets.push_back(std::string(group) + "/" + c);
  ASSERT_EQ(x.children("/points"), y.children("/points"));
  ASSERT_EQ(x.children("/series"), y.children("/series"));
  ASSERT_EQ(x.children("/snapshots"), y.children("/snapshots"));
  ASSERT_FALSE(x.children("/snapshots").empty());
  for (const std::string& g : x.children("/snapshots")) {
    ASSERT_EQ(x.children("/snapshots/" + g), y.children("/snapshots/" + g));
    for (const std::string& field : x.children("/snapshots/" + g)) datasets.push_back("/snapshots/" + g + "/" + field);
  }
  for (const std::string& d : datasets) {
    // Integer datasets read as integers, the others as doubles.
    const bool integer = d.find("/ix") != std::string::npos || d.find("/iy") != std::string::npos ||
                         d.find("steps") != std::string::npos || d.find("intact_bonds") != std::string::npos ||
                         d.find("vertex") != std::string::npos || d.find("family_offsets") != std::string::npos;
    if (integer) EXPECT_EQ(x.read_integers(d), y.read_integers(d)) << d;
    else EXPECT_TRUE(test_support::same_bits(x.read_doubles(d), y.read_doubles(d))) << d;
  }
}

// The resolved scene's text without its lattice.orientation line.
std::string without_orientation(std::string toml) {
  const auto at = toml.find("\norientation = ");
  if (at != std::string::npos) toml.erase(at, toml.find('\n', at + 1) - at);
  return toml;
}

// The model and the whole run folder of `turned` are those of `axes`, bit for bit: every
// file of the folder the same bytes but the resolved scene (which records the key) and
// the scene hash in metrics.json and fields.h5.
void expect_same_run(const Scene& turned, const Scene& axes, const std::string& name) {
  SCOPED_TRACE(name);
  ASSERT_NE(turned.lattice.orientation, LatticeOrientation::axes);
  ASSERT_EQ(turned.lattice_rotation_deg(), 0.0);
  Model a = build_model(turned), b = build_model(axes);
  ASSERT_FALSE(a.lattice.turned());
  EXPECT_EQ(a.lattice.x, b.lattice.x);
  EXPECT_EQ(a.lattice.y, b.lattice.y);
  EXPECT_EQ(a.stencil.xi_x, b.stencil.xi_x);
  EXPECT_EQ(a.stencil.xi_y, b.stencil.xi_y);
  EXPECT_EQ(a.law.is_fiber, b.law.is_fiber);
  EXPECT_EQ(a.law.force_coef, b.law.force_coef);
  EXPECT_EQ(a.bonds.intact, b.bonds.intact);
  EXPECT_EQ(a.bonds.break_q, b.bonds.break_q);
  EXPECT_EQ(a.dt, b.dt);

  const fs::path dir_a = fresh_dir("unturned-" + name), dir_b = fresh_dir("axes-" + name);
  RunOptions opt;
  opt.log = false;
  opt.out_dir = dir_a.string();
  const RunResult ra = run_model(a, opt);
  opt.out_dir = dir_b.string();
  const RunResult rb = run_model(b, opt);
  ASSERT_GT(ra.broken_bonds_final, 100u) << "the plate should break";
  ASSERT_TRUE(ra.times.t_init.has_value());

  const std::vector<std::string> files = files_of(dir_a);
  ASSERT_EQ(files, files_of(dir_b));
  std::size_t images = 0;
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    const std::string x = read_text(dir_a / f), y = read_text(dir_b / f);
    if (f == "metrics.json") {
      EXPECT_EQ(physics_of(x), physics_of(y));
      EXPECT_NE(nlohmann::json::parse(x)["scene_hash"], nlohmann::json::parse(y)["scene_hash"]);
    } else if (f == "scene.toml") {
      EXPECT_NE(x, y);
      EXPECT_EQ(without_orientation(x), y);
    } else if (f == "fields.h5") {
      expect_same_fields(dir_a / f, dir_b / f);
    } else {
      EXPECT_EQ(x, y);  // series.csv, derived.json, fields.xmf, images, the folder's marker
      images += f.rfind("images/", 0) == 0;
    }
  }
  EXPECT_EQ(images, turned.output.image_at.size());
  EXPECT_TRUE(std::find(files.begin(), files.end(), "series.csv") != files.end());
  fs::remove_all(dir_a);
  fs::remove_all(dir_b);
}

// The breaking plate with heterogeneous strengths to 2.5 us (50 steps: it breaks from 1.5 us
// on), every field at two snapshots, and two images.
Scene unturned_plate(double theta, LatticeOrientation o) {
  Scene s = breaking_plate(theta, 45, false, o);
  s.material.weibull = Weibull{8.0, 3};
  s.time.end = 2.5e-6;
  s.metrics.damage_at = {2e-6, 2.5e-6};
  s.output.displacement = s.output.damage = s.output.velocity = s.output.intact_bonds = true;
  s.output.snapshot_at = {0.0, 2.5e-6};
  s.output.images = true;
  s.output.image_at = {1e-6, 2.5e-6};
  s.output.image_scale = 2;
  return s;
}

}  // namespace

// The issue's words: "Rotating the lattice by 90 deg with fibers at 90 deg gives the same
// bits as the unrotated lattice with fibers at 90 deg". OrthoPD turns the lattice by theta
// less the nearest multiple of 90 (the square lattice turned by 90 is itself), so "fibers"
// at any multiple of 90 is the axis-aligned lattice, and so is "fibers-diagonal" at 45.
TEST(TurnedLattice, OrientationsThatLeaveTheLatticeUnturnedGiveTheAxisAlignedBits) {
  for (const double theta : {90.0, 0.0, 180.0, -90.0})
    expect_same_run(unturned_plate(theta, fibers), unturned_plate(theta, LatticeOrientation::axes),
                    "fibers-" + std::to_string(int(theta)));
  expect_same_run(unturned_plate(45.0, diagonal), unturned_plate(45.0, LatticeOrientation::axes), "diagonal-45");
}
