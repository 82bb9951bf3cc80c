// Scene loader: defaults, derived values, strict validation messages, overrides and
// the to_toml round trip (docs/scene-format.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "orthopd/output/provenance.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/test_scenes.hpp"

namespace orthopd {
namespace {

const std::string kOrigin = "scenes/test-scene.toml";

const std::string kIso = scenes::minimal_toml;

// Every feature: orthotropic, holes, both crack forms, Weibull, every optional key.
const std::string kOrtho = R"(
name = "ortho-all"
description = "every key, \"quoted\" text"

[plate]
width = 70e-3
height = 40e-3
thickness = 2e-3

[[holes]]
center = [-10e-3, 5e-3]
radius = 5e-3

[[holes]]
center = [20e-3, -10e-3]
radius = 2.5e-3

[[cracks]]
center = [0.0, 0.0]
length = 10e-3
angle = 45.0

[[cracks]]
a = [-35e-3, 0.0]
b = [-30e-3, 0.0]

[lattice]
dx = 0.2e-3
horizon_ratio = 3.015

[material]
model = "improved-orthotropic"
rho = 1800.0
E1 = 17.2e9
E2 = 8.6e9
theta = 45.0
s_m0 = 0.02
s_a0 = 0.03
nu = 0.3333333333333333

[material.weibull]
m = 10.0
seed = 42

[loading]
grips = "left-right"
mode = "strain-rate"
velocity = 12.5
ramp = 0.0
clamp_transverse = true

[time]
end = 20e-6
dt = 1e-8
dt_fraction = 0.5
allow_unstable_dt = true

[contact]
enabled = false

[metrics]
interval = 2e-7
damage_at = [11.3e-6, 15e-6]
)";

Scene parse(const std::string& text, const std::vector<Override>& overrides = {}) {
  return parse_scene(text, kOrigin, overrides);
}

// The InputError message, or "" when the scene was accepted.
std::string error_of(const std::string& text, const std::vector<Override>& overrides = {}) {
  try {
    parse(text, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

#define EXPECT_HAS(haystack, needle)                               \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "message: " << (haystack) << "\nexpected to contain: " << (needle)

// Bit-exact, so that -0.0 and 0.0 or a last-digit difference would show.
#define EXPECT_SAME_DOUBLE(a, b)                                                              \
  EXPECT_EQ(std::bit_cast<std::uint64_t>(double(a)), std::bit_cast<std::uint64_t>(double(b))) \
      << #a << " = " << (a) << " vs " << (b)

void expect_same_scene(const Scene& x, const Scene& y) {
  EXPECT_EQ(x.name, y.name);
  EXPECT_EQ(x.description, y.description);
  EXPECT_EQ(x.source_path, y.source_path);
  EXPECT_SAME_DOUBLE(x.plate.width, y.plate.width);
  EXPECT_SAME_DOUBLE(x.plate.height, y.plate.height);
  EXPECT_SAME_DOUBLE(x.plate.thickness, y.plate.thickness);
  ASSERT_EQ(x.holes.size(), y.holes.size());
  for (std::size_t i = 0; i < x.holes.size(); ++i) {
    EXPECT_SAME_DOUBLE(x.holes[i].center[0], y.holes[i].center[0]);
    EXPECT_SAME_DOUBLE(x.holes[i].center[1], y.holes[i].center[1]);
    EXPECT_SAME_DOUBLE(x.holes[i].radius, y.holes[i].radius);
  }
  ASSERT_EQ(x.cracks.size(), y.cracks.size());
  for (std::size_t i = 0; i < x.cracks.size(); ++i) {
    for (int k = 0; k < 2; ++k) {
      EXPECT_SAME_DOUBLE(x.cracks[i].a[k], y.cracks[i].a[k]);
      EXPECT_SAME_DOUBLE(x.cracks[i].b[k], y.cracks[i].b[k]);
    }
  }
  EXPECT_SAME_DOUBLE(x.lattice.dx, y.lattice.dx);
  EXPECT_SAME_DOUBLE(x.lattice.horizon_ratio, y.lattice.horizon_ratio);
  EXPECT_EQ(x.lattice.orientation, y.lattice.orientation);
  const Material &a = x.material, &b = y.material;
  EXPECT_EQ(a.model, b.model);
  EXPECT_SAME_DOUBLE(a.E1, b.E1);
  EXPECT_SAME_DOUBLE(a.E2, b.E2);
  EXPECT_SAME_DOUBLE(a.theta_deg, b.theta_deg);
  EXPECT_SAME_DOUBLE(a.rho, b.rho);
  EXPECT_SAME_DOUBLE(a.s_m0, b.s_m0);
  EXPECT_SAME_DOUBLE(a.s_a0, b.s_a0);
  ASSERT_EQ(a.G0.has_value(), b.G0.has_value());
  if (a.G0) {
    EXPECT_SAME_DOUBLE(*a.G0, *b.G0);
  }
  ASSERT_EQ(a.weibull.has_value(), b.weibull.has_value());
  if (a.weibull) {
    EXPECT_SAME_DOUBLE(a.weibull->m, b.weibull->m);
    EXPECT_EQ(a.weibull->seed, b.weibull->seed);
  }
  ASSERT_EQ(x.quasi_static.has_value(), y.quasi_static.has_value());
  if (x.quasi_static) {
    const QuasiStatic &q = *x.quasi_static, &r = *y.quasi_static;
    EXPECT_EQ(q.clamp, r.clamp);
    EXPECT_SAME_DOUBLE(q.load_step, r.load_step);
    EXPECT_SAME_DOUBLE(q.load_max, r.load_max);
    EXPECT_EQ(q.solver, r.solver);
    EXPECT_SAME_DOUBLE(q.tolerance, r.tolerance);
    EXPECT_EQ(q.max_iterations, r.max_iterations);
  }
  EXPECT_EQ(x.loading.grips, y.loading.grips);
  EXPECT_EQ(x.loading.mode, y.loading.mode);
  EXPECT_SAME_DOUBLE(x.loading.velocity, y.loading.velocity);
  EXPECT_SAME_DOUBLE(x.loading.ramp, y.loading.ramp);
  EXPECT_EQ(x.loading.clamp_transverse, y.loading.clamp_transverse);
  ASSERT_EQ(x.time.dt.has_value(), y.time.dt.has_value());
  if (x.time.dt) {
    EXPECT_SAME_DOUBLE(*x.time.dt, *y.time.dt);
  }
  EXPECT_SAME_DOUBLE(x.time.dt_fraction, y.time.dt_fraction);
  EXPECT_SAME_DOUBLE(x.time.end, y.time.end);
  EXPECT_EQ(x.time.allow_unstable_dt, y.time.allow_unstable_dt);
  EXPECT_EQ(x.contact.enabled, y.contact.enabled);
  EXPECT_SAME_DOUBLE(x.metrics.interval, y.metrics.interval);
  ASSERT_EQ(x.metrics.damage_at.size(), y.metrics.damage_at.size());
  for (std::size_t i = 0; i < x.metrics.damage_at.size(); ++i)
    EXPECT_SAME_DOUBLE(x.metrics.damage_at[i], y.metrics.damage_at[i]);
  const OutputSpec &o = x.output, &p = y.output;
  EXPECT_EQ(o.displacement, p.displacement);
  EXPECT_EQ(o.damage, p.damage);
  EXPECT_EQ(o.velocity, p.velocity);
  ASSERT_EQ(o.snapshot_at.size(), p.snapshot_at.size());
  for (std::size_t i = 0; i < o.snapshot_at.size(); ++i) EXPECT_SAME_DOUBLE(o.snapshot_at[i], p.snapshot_at[i]);
  ASSERT_EQ(o.snapshot_interval.has_value(), p.snapshot_interval.has_value());
  if (o.snapshot_interval) {
    EXPECT_SAME_DOUBLE(*o.snapshot_interval, *p.snapshot_interval);
  }
  EXPECT_EQ(o.images, p.images);
  ASSERT_EQ(o.image_at.size(), p.image_at.size());
  for (std::size_t i = 0; i < o.image_at.size(); ++i) EXPECT_SAME_DOUBLE(o.image_at[i], p.image_at[i]);
  EXPECT_EQ(o.image_scale, p.image_scale);
}

// --- accepted scenes ------------------------------------------------------------------

TEST(SceneLoader, MinimalIsotropicSceneGetsTheDocumentedDefaults) {
  const Scene s = parse(kIso);
  EXPECT_EQ(s.name, "test-scene");  // file stem
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.source_path, kOrigin);
  EXPECT_EQ(s.plate.width, 4e-3);
  EXPECT_EQ(s.plate.thickness, 1e-3);
  EXPECT_TRUE(s.holes.empty());
  EXPECT_TRUE(s.cracks.empty());
  EXPECT_EQ(s.material.model, MaterialModel::improved_isotropic);
  EXPECT_EQ(s.material.rho, 1800.0);  // integer accepted for a float
  EXPECT_EQ(s.loading.mode, LoadMode::edge_velocity);
  EXPECT_EQ(s.loading.velocity, 30.0);
  EXPECT_EQ(s.loading.ramp, 0.0);
  EXPECT_FALSE(s.loading.clamp_transverse);
  EXPECT_FALSE(s.time.dt.has_value());
  EXPECT_EQ(s.time.dt_fraction, 0.8);
  EXPECT_FALSE(s.time.allow_unstable_dt);
  EXPECT_TRUE(s.contact.enabled);
  EXPECT_EQ(s.metrics.interval, 1e-7);
  EXPECT_TRUE(s.metrics.damage_at.empty());
  EXPECT_FALSE(s.material.weibull.has_value());
}

TEST(SceneLoader, IsotropicModelsStoreEIntoBothModuliAndS0IntoBothStretches) {
  for (const char* model : {"improved-isotropic", "classical-isotropic"}) {
    const Scene s = parse(replaced(kIso, "improved-isotropic", model));
    EXPECT_EQ(s.material.E1, 8.6e9);
    EXPECT_EQ(s.material.E2, 8.6e9);
    EXPECT_EQ(s.material.s_m0, 0.02);
    EXPECT_EQ(s.material.s_a0, 0.02);
    EXPECT_EQ(s.material.theta_deg, 0.0);
    EXPECT_FALSE(s.material.G0.has_value());
    EXPECT_FALSE(s.has_fibers());
  }
}

TEST(SceneLoader, OrthotropicSceneWithHolesCracksAndWeibull) {
  const Scene s = parse(kOrtho);
  EXPECT_EQ(s.name, "ortho-all");
  EXPECT_EQ(s.description, "every key, \"quoted\" text");
  EXPECT_TRUE(s.has_fibers());
  EXPECT_EQ(s.material.E1, 17.2e9);
  EXPECT_EQ(s.material.E2, 8.6e9);
  EXPECT_EQ(s.material.theta_deg, 45.0);
  EXPECT_EQ(s.material.s_m0, 0.02);
  EXPECT_EQ(s.material.s_a0, 0.03);
  ASSERT_TRUE(s.material.weibull.has_value());
  EXPECT_EQ(s.material.weibull->m, 10.0);
  EXPECT_EQ(s.material.weibull->seed, 42u);
  ASSERT_EQ(s.holes.size(), 2u);
  EXPECT_EQ(s.holes[1].center[0], 20e-3);
  EXPECT_EQ(s.holes[1].radius, 2.5e-3);
  ASSERT_EQ(s.cracks.size(), 2u);
  const double h = 5e-3 / std::numbers::sqrt2;
  EXPECT_NEAR(s.cracks[0].a[0], -h, 1e-15);
  EXPECT_NEAR(s.cracks[0].a[1], -h, 1e-15);
  EXPECT_NEAR(s.cracks[0].b[0], h, 1e-15);
  EXPECT_NEAR(s.cracks[0].b[1], h, 1e-15);
  EXPECT_EQ(s.cracks[1].a[0], -35e-3);  // a crack may start on the edge
  EXPECT_EQ(s.loading.grips, Grips::left_right);
  EXPECT_EQ(s.loading.mode, LoadMode::strain_rate);
  EXPECT_TRUE(s.loading.clamp_transverse);
  EXPECT_EQ(*s.time.dt, 1e-8);
  EXPECT_FALSE(s.contact.enabled);
  EXPECT_EQ(s.metrics.damage_at, (std::vector<double>{11.3e-6, 15e-6}));
  EXPECT_DOUBLE_EQ(s.horizon(), 3.015 * 0.2e-3);
}

TEST(SceneLoader, G0GivesTheCriticalStretchOfEachModel) {
  const std::string with_g0 = replaced(kIso, "s0 = 0.02", "G0 = 50.0");
  const double E = 8.6e9, h = 1e-3, delta = 3.015 * 2e-4, pi = std::numbers::pi;

  const Scene improved = parse(with_g0);
  const double c0 = 315 * E / (8 * pi * h * std::pow(delta, 3));
  EXPECT_DOUBLE_EQ(improved.material.s_m0, std::sqrt(24 * 50.0 / (h * c0 * std::pow(delta, 4))));
  EXPECT_EQ(improved.material.s_a0, improved.material.s_m0);
  EXPECT_EQ(improved.material.G0, 50.0);

  const Scene classical = parse(replaced(with_g0, "improved-isotropic", "classical-isotropic"));
  const double c = 9 * E / (pi * h * std::pow(delta, 3));
  EXPECT_DOUBLE_EQ(classical.material.s_m0, std::sqrt(4 * 50.0 / (h * c * std::pow(delta, 4))));
  // The textbook 2-D form of the same thing.
  EXPECT_NEAR(classical.material.s_m0, std::sqrt(4 * pi * 50.0 / (9 * E * delta)), 1e-12);
}

// The scene with lattice.orientation set (after horizon_ratio, in [lattice]).
std::string with_orientation(const std::string& text, const std::string& orientation) {
  return replaced(text, "horizon_ratio = 3.015", "horizon_ratio = 3.015\norientation = \"" + orientation + "\"");
}

TEST(SceneLoader, ThetaAcceptsEveryLatticeBondDirection) {
  // On the axis-aligned lattice (asked for, or resolved so because a bond lies along theta).
  const std::string ortho = replaced(kOrtho, "theta = 45.0", "theta = THETA");
  const double atan_half = std::atan(0.5) * 180 / std::numbers::pi;  // offset (2, 1)
  std::ostringstream exact;
  exact.precision(17);
  exact << atan_half;
  for (const std::string& theta :
       std::vector<std::string>{"0.0", "90", "45", "-45", "135", "180", "-90", exact.str(), "153.43494882292202"}) {
    EXPECT_EQ(error_of(with_orientation(replaced(ortho, "THETA", theta), "axes")), "") << "theta = " << theta;
    // Without the key such a theta keeps the axis-aligned lattice (and the bits it gave before the key existed).
    EXPECT_EQ(parse(replaced(ortho, "THETA", theta)).lattice.orientation, LatticeOrientation::axes)
        << "theta = " << theta;
  }
  // (3, 1) is only inside a horizon of radius >= sqrt(10).
  const std::string t18 = with_orientation(replaced(ortho, "THETA", "18.43494882292201"), "axes");
  EXPECT_HAS(error_of(t18), "no bond of the axis-aligned lattice");
  EXPECT_EQ(error_of(replaced(t18, "horizon_ratio = 3.015", "horizon_ratio = 4")), "");
}

TEST(SceneLoader, ThetaWithoutABondListsTheAvailableAnglesOnTheAxisAlignedLattice) {
  const std::string ortho4 = replaced(with_orientation(replaced(kOrtho, "theta = 45.0", "theta = 30"), "axes"),
                                      "horizon_ratio = 3.015", "horizon_ratio = 4");
  const std::string msg = error_of(ortho4);
  EXPECT_HAS(msg, kOrigin + ": material.theta = 30 deg is out of range");
  EXPECT_HAS(msg, "no bond of the axis-aligned lattice (lattice.orientation = \"axes\") within the horizon");
  EXPECT_HAS(msg, "available (rounded): 0, 18.43, 26.57, 33.69, 45, 56.31,");
  EXPECT_HAS(msg, "nearest: 26.56505117707799 (bond offset (2, 1))");
  // The way out, last.
  EXPECT_HAS(msg, "; or turn the lattice with the fibers: lattice.orientation = \"fibers\" (line 37)");
  // The nearest angle is printed so that it can be pasted back in.
  EXPECT_EQ(error_of(replaced(ortho4, "theta = 30", "theta = 26.56505117707799")), "");
}

// lattice.orientation (docs/model.md section 18) and Scene::lattice_rotation_deg: the
// lattice turned by theta less the nearest multiple of 90 ("fibers"), by theta - 45
// reduced so ("fibers-diagonal"), in [-45, 45] and odd in theta.
TEST(SceneLoader, ThetaWithoutALatticeBondTurnsTheLatticeWithTheFibers) {
  const std::string ortho = replaced(kOrtho, "theta = 45.0", "theta = THETA");
  struct Case {
    const char* theta;
    double rotation;
  };
  for (const Case c : {Case{"30", 30}, Case{"-30", -30}, Case{"60", -30}, Case{"-60", 30}, Case{"120", 30},
                       Case{"150", -30}, Case{"-150", 30}, Case{"15", 15}, Case{"75", -15}, Case{"10", 10}}) {
    SCOPED_TRACE(std::string("theta = ") + c.theta);
    const Scene s = parse(replaced(ortho, "THETA", c.theta));
    EXPECT_EQ(s.lattice.orientation, LatticeOrientation::fibers);
    EXPECT_SAME_DOUBLE(s.lattice_rotation_deg(), c.rotation);
    // Asked for, the same scene.
    const Scene asked = parse(with_orientation(replaced(ortho, "THETA", c.theta), "fibers"));
    EXPECT_EQ(asked.lattice.orientation, LatticeOrientation::fibers);
    EXPECT_SAME_DOUBLE(asked.lattice_rotation_deg(), c.rotation);
  }
}

TEST(SceneLoader, LatticeRotationOfEachOrientation) {
  const std::string ortho = replaced(kOrtho, "theta = 45.0", "theta = THETA");
  struct Case {
    const char* theta;
    const char* orientation;
    double rotation;
  };
  // "fibers" at 45: -45 (std::round takes 0.5 away from zero); at -45: +45, so still odd.
  // A multiple of 90 with "fibers" is the axis-aligned lattice (the square lattice turned
  // by 90 is itself); 45 with "fibers-diagonal" too (its diagonal bonds lie along 45).
  for (const Case c :
       {Case{"45", "fibers", -45}, Case{"-45", "fibers", 45}, Case{"90", "fibers", 0}, Case{"0.0", "fibers", 0},
        Case{"180", "fibers", 0}, Case{"-90", "fibers", 0}, Case{"45", "fibers-diagonal", 0},
        Case{"0.0", "fibers-diagonal", 45}, Case{"30", "fibers-diagonal", -15}, Case{"-30", "fibers-diagonal", 15},
        Case{"90", "fibers-diagonal", -45}, Case{"45", "axes", 0}, Case{"90", "axes", 0}}) {
    SCOPED_TRACE(std::string("theta = ") + c.theta + ", " + c.orientation);
    const Scene s = parse(with_orientation(replaced(ortho, "THETA", c.theta), c.orientation));
    EXPECT_STREQ(to_string(s.lattice.orientation), c.orientation);
    EXPECT_SAME_DOUBLE(s.lattice_rotation_deg(), c.rotation);
  }
}

TEST(SceneLoader, OrientationCanBeSetFromTheCommandLine) {
  const std::string t30 = replaced(kOrtho, "theta = 45.0", "theta = 30");
  EXPECT_EQ(parse(t30, {{"lattice.orientation", "fibers-diagonal"}}).lattice.orientation,
            LatticeOrientation::fibers_diagonal);
  EXPECT_HAS(error_of(t30, {{"lattice.orientation", "axes"}}),
             "; or turn the lattice with the fibers: lattice.orientation = \"fibers\"");
}

TEST(SceneLoader, TurnedLatticesAreRefusedWhereTheyCannotWork) {
  // An isotropic model has no fibers to turn along, whichever way is asked.
  for (const char* o : {"fibers", "fibers-diagonal"})
    EXPECT_EQ(error_of(with_orientation(kIso, o)),
              kOrigin + ": lattice.orientation = \"" + o +
                  "\" turns the lattice along material.theta, and an isotropic model has no fibers: use \"axes\" or "
                  "leave the key out (line 9)");
  EXPECT_EQ(error_of(with_orientation(kIso, "axes")), "");
  // A quasi-static scene's supports and load line are lattice columns and rows: refused
  // when the key asks for a turned lattice and when theta alone resolves to one.
  const std::string beam = R"(
[plate]
width = 0.12
height = 0.03

[lattice]
dx = 0.01
horizon_ratio = 3.015

[material]
model = "improved-orthotropic"
rho = 2400.0
E1 = 38e9
E2 = 19e9
theta = 30.0
s_m0 = 1.0
s_a0 = 1.0

[quasi_static]
clamp = "left"
load_step = 1e3
load_max = 1e4
)";
  const std::string why =
      "a quasi-static scene needs the axis-aligned lattice (its supports and load line are lattice columns and rows), "
      "but lattice.orientation is \"fibers\"";
  EXPECT_EQ(error_of(beam),
            kOrigin + ": " + why + " (no bond of the axis-aligned lattice lies along material.theta) (line 10)");
  EXPECT_EQ(error_of(with_orientation(beam, "fibers")), kOrigin + ": " + why + " (line 9)");
  EXPECT_HAS(error_of(with_orientation(replaced(beam, "theta = 30.0", "theta = 0.0"), "fibers-diagonal")),
             "but lattice.orientation is \"fibers-diagonal\" (line 9)");
  EXPECT_EQ(error_of(replaced(beam, "theta = 30.0", "theta = 0.0")), "");
}

TEST(SceneLoader, CrackMayEndOnThePlateEdge) {
  const std::string vertical =
      replaced(kIso, "[time]", "[[cracks]]\ncenter = [0.0, 5e-4]\nlength = 1e-3\nangle = 90\n\n[time]");
  const Scene s = parse(vertical);
  ASSERT_EQ(s.cracks.size(), 1u);
  EXPECT_DOUBLE_EQ(s.cracks[0].b[1], 1e-3);
}

TEST(SceneLoader, MessagesGiveTheFileAndTheLine) {
  const std::string text = replaced(kIso, "E = 8.6e9", "E = -8.6e9");
  EXPECT_EQ(error_of(text), kOrigin + ": material.E = -8.6e+09 Pa is out of range: must be > 0 (line 13)");
}

TEST(SceneLoader, KeysOfAnotherModelAreRefusedWithTheRightReplacement) {
  EXPECT_HAS(error_of(replaced(kIso, "E = 8.6e9", "E = 8.6e9\ntheta = 0.0")),
             "material.theta is only used by model 'improved-orthotropic'");
  EXPECT_HAS(error_of(replaced(kIso, "s0 = 0.02", "s_m0 = 0.02")), "use material.s0 (or material.G0)");
  EXPECT_HAS(error_of(replaced(kOrtho, "E1 = 17.2e9", "E1 = 17.2e9\nE = 8.6e9")),
             "use material.E1 (fiber) and material.E2 (matrix)");
  EXPECT_HAS(error_of(replaced(kOrtho, "s_m0 = 0.02", "s_m0 = 0.02\ns0 = 0.02")), "use material.s_m0");
  // A typo is matched against the chosen model's keys first.
  EXPECT_HAS(error_of(replaced(kOrtho, "s_m0", "s_mo")), "(did you mean 's_m0'?)");
}

TEST(SceneLoader, MissingFileIsAnInputErrorNamingThePath) {
  const std::string path = "no/such/dir/scene.toml";
  try {
    load_scene(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), path);
  }
}

TEST(SceneLoader, LoadsAFileAndNamesItAfterTheStem) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "orthopd-scene-loader";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "plate-a.toml").string();
  std::ofstream(path) << kIso;
  const Scene s = load_scene(path, {{"time.dt", "1e-8"}});
  EXPECT_EQ(s.name, "plate-a");
  EXPECT_EQ(s.source_path, path);
  EXPECT_EQ(*s.time.dt, 1e-8);
  std::filesystem::remove_all(dir);
}

// Each file in tests/bad_scenes starts with "# expect: <text>"; loading it must fail with
// an InputError that names the file and contains that text.
TEST(SceneBadCorpus, EveryBrokenSceneIsRejectedWithItsMessage) {
  const std::filesystem::path dir = std::filesystem::path(ORTHOPD_SOURCE_DIR) / "tests" / "bad_scenes";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 20u);
  for (const auto& file : files) {
    SCOPED_TRACE(file.filename().string());
    std::ifstream in(file);
    std::string first;
    std::getline(in, first);
    const std::string tag = "# expect: ";
    ASSERT_EQ(first.rfind(tag, 0), 0u) << "first line must be '# expect: ...'";
    const std::string expect = first.substr(tag.size());
    ASSERT_FALSE(expect.empty());
    try {
      load_scene(file.string());
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_HAS(e.what(), file.string() + ": ");
      EXPECT_HAS(e.what(), expect);
    }
  }
}

// --- overrides ------------------------------------------------------------------------

TEST(SceneOverride, ParseOverrideSplitsAtTheFirstEquals) {
  const Override o = parse_override("metrics.damage_at=[1e-5, 2e-5]");
  EXPECT_EQ(o.key, "metrics.damage_at");
  EXPECT_EQ(o.value, "[1e-5, 2e-5]");
  const Override q = parse_override("description=a=b");
  EXPECT_EQ(q.key, "description");
  EXPECT_EQ(q.value, "a=b");
  EXPECT_THROW(parse_override("time.dt"), InputError);
  EXPECT_THROW(parse_override("=5"), InputError);
}

TEST(SceneOverride, ValuesAreTomlOrElseAPlainString) {
  const Scene s =
      parse(kIso, {parse_override("time.dt=5e-9"), parse_override("contact.enabled=false"),
                   parse_override("metrics.damage_at=[1e-5,1.13e-5]"), parse_override("loading.mode=strain-rate"),
                   parse_override("material.model=\"classical-isotropic\""), parse_override("description=two words")});
  EXPECT_EQ(*s.time.dt, 5e-9);
  EXPECT_FALSE(s.contact.enabled);
  EXPECT_EQ(s.metrics.damage_at, (std::vector<double>{1e-5, 1.13e-5}));
  EXPECT_EQ(s.loading.mode, LoadMode::strain_rate);
  EXPECT_EQ(s.material.model, MaterialModel::classical_isotropic);
  EXPECT_EQ(s.description, "two words");
}

TEST(SceneOverride, TheLastOverrideOfAKeyWins) {
  const Scene s = parse(kIso, {{"loading.velocity", "1"}, {"loading.velocity", "2.5"}});
  EXPECT_EQ(s.loading.velocity, 2.5);
}

TEST(SceneOverride, SettingAKeyInAMissingTableCreatesTheTable) {
  const Scene s = parse(kIso, {{"material.weibull.m", "10"}, {"material.weibull.seed", "3"}});
  ASSERT_TRUE(s.material.weibull.has_value());
  EXPECT_EQ(s.material.weibull->m, 10.0);
  EXPECT_EQ(s.material.weibull->seed, 3u);
  // The seed has no default: a Weibull field must be reproducible from the scene alone.
  const std::string msg = error_of(kIso, {{"material.weibull.m", "10"}});
  EXPECT_HAS(msg, kOrigin + ": missing required key 'material.weibull.seed' (--set material.weibull.m)");
}

TEST(SceneOverride, ErrorsNameTheOverrideInsteadOfALine) {
  EXPECT_EQ(error_of(kIso, {{"material.E", "-8.6e9"}}),
            kOrigin + ": material.E = -8.6e+09 Pa is out of range: must be > 0 (--set material.E)");
  EXPECT_EQ(error_of(kIso, {{"lattice.horizon_ration", "3"}}),
            kOrigin + ": unknown key 'lattice.horizon_ration' (did you mean 'horizon_ratio'?) "
                      "(--set lattice.horizon_ration)");
  // A rule naming another key says where that key was set.
  EXPECT_EQ(error_of(kIso, {{"time.dt", "1e-6"}}),
            kOrigin + ": metrics.interval = 1e-07 s (default) is out of range: must be >= time.dt = 1e-06 s "
                      "(--set time.dt)");
  EXPECT_HAS(error_of(kIso, {{"plate.width", "wide"}}),
             "plate.width = \"wide\" has the wrong type: expected a number, got a string (--set plate.width)");
}

TEST(SceneOverride, ArrayOfTablesEntriesAreAddressedByIndex) {
  const Scene s = parse(kOrtho, {{"holes[1].radius", "3e-3"}, {"cracks[1]", "{a = [0.0, 0.0], b = [1e-3, 0.0]}"}});
  EXPECT_EQ(s.holes[1].radius, 3e-3);
  EXPECT_EQ(s.cracks[1].b[0], 1e-3);
  EXPECT_HAS(error_of(kOrtho, {{"holes[1].radius", "-1"}}), "holes[1].radius = -1 m is out of range");
}

TEST(SceneOverride, BadOverridePathsAreInputErrors) {
  EXPECT_HAS(error_of(kIso, {{"plate.width.x", "1"}}), kOrigin + ": --set plate.width.x: 'plate.width' is not a table");
  EXPECT_HAS(error_of(kOrtho, {{"holes[5].radius", "1"}}), "--set holes[5].radius: 'holes' has 2 entries");
  EXPECT_HAS(error_of(kIso, {{"holes[0].radius", "1"}}), "'holes' does not exist");
  EXPECT_HAS(error_of(kIso, {{"plate..width", "1"}}), "--set plate..width: bad key");
  EXPECT_HAS(error_of(kIso, {{"holes[x].radius", "1"}}), "bad index");
  EXPECT_HAS(error_of(kIso, {{"holes[123456789012345678901].radius", "1"}}), "bad index");
}

// --- writing --------------------------------------------------------------------------

TEST(SceneRoundTrip, OrthotropicSceneWithFlawsAndWeibull) {
  const Scene s = parse(kOrtho);
  const std::string text = to_toml(s);
  SCOPED_TRACE(text);
  expect_same_scene(parse(text), s);
  EXPECT_EQ(to_toml(parse(text)), text);  // a fixed point
  EXPECT_HAS(text, "[[cracks]]\na = [");  // cracks are written as end points
}

TEST(SceneRoundTrip, TheResolvedSceneWritesATurnedLatticesOrientation) {
  const std::string t30 = replaced(kOrtho, "theta = 45.0", "theta = 30");
  for (const std::string& text : {t30, with_orientation(t30, "fibers"), with_orientation(kOrtho, "fibers-diagonal"),
                                  with_orientation(kOrtho, "fibers")}) {
    const Scene s = parse(text);
    ASSERT_NE(s.lattice.orientation, LatticeOrientation::axes);
    const std::string resolved = to_toml(s);
    SCOPED_TRACE(resolved);
    EXPECT_HAS(resolved, std::string("\norientation = \"") + to_string(s.lattice.orientation) + "\"\n");
    const Scene back = parse(resolved);
    expect_same_scene(back, s);
    EXPECT_EQ(back.lattice_rotation_deg(), s.lattice_rotation_deg());
    EXPECT_EQ(to_toml(back), resolved);
    EXPECT_EQ(nlohmann::json::parse(to_json(s))["lattice"]["orientation"], to_string(s.lattice.orientation));
  }
  // Resolved from theta or asked for: the same resolved scene, so the same hash.
  EXPECT_EQ(scene_hash(parse(t30)), scene_hash(parse(with_orientation(t30, "fibers"))));
}

TEST(SceneRoundTrip, AnAxisAlignedSceneDoesNotWriteTheOrientation) {
  // So every scene of before the key keeps its resolved text and hash, the key asked for or not.
  for (const std::string& text : {kOrtho, with_orientation(kOrtho, "axes"), kIso, with_orientation(kIso, "axes")}) {
    const Scene s = parse(text);
    EXPECT_EQ(s.lattice.orientation, LatticeOrientation::axes);
    EXPECT_EQ(to_toml(s).find("orientation"), std::string::npos) << to_toml(s);
    EXPECT_FALSE(nlohmann::json::parse(to_json(s))["lattice"].contains("orientation"));
  }
  EXPECT_EQ(scene_hash(parse(kOrtho)), scene_hash(parse(with_orientation(kOrtho, "axes"))));
  // theta = 0 with "fibers" is the axis-aligned lattice (rotation 0) but another input:
  // its resolved scene records the key.
  const std::string t0 = replaced(kOrtho, "theta = 45.0", "theta = 0.0");
  EXPECT_NE(scene_hash(parse(t0)), scene_hash(parse(with_orientation(t0, "fibers"))));
}

TEST(SceneRoundTrip, IsotropicScenesKeepG0OrS0) {
  const Scene with_s0 = parse(kIso);
  const std::string t0 = to_toml(with_s0);
  expect_same_scene(parse(t0), with_s0);
  EXPECT_HAS(t0, "\ns0 = 0.02\n");
  EXPECT_HAS(t0, "\nname = \"test-scene\"\n");

  const Scene with_g0 =
      parse(replaced(replaced(kIso, "s0 = 0.02", "G0 = 50.0"), "improved-isotropic", "classical-isotropic"));
  const std::string t1 = to_toml(with_g0);
  expect_same_scene(parse(t1), with_g0);
  EXPECT_HAS(t1, "\nG0 = 50.0\n");
  EXPECT_EQ(t1.find("\ns0 ="), std::string::npos);
}

TEST(SceneRoundTrip, DoublesComeBackBitForBit) {
  Scene s = parse(kOrtho);
  s.loading.velocity = 0.1 + 0.2;
  s.loading.mode = LoadMode::edge_velocity;  // a ramp needs the edge-velocity mode
  s.loading.ramp = 1.0 / 3.0;
  s.material.rho = std::nextafter(1800.0, 2000.0);
  s.material.E1 = 1.7976931348623157e308;
  s.plate.thickness = 2.2250738585072014e-308;  // smallest normal
  s.time.dt_fraction = std::nextafter(1.0, 0.0);
  s.material.s_m0 = -0.0;  // not valid input, but the writer must keep the sign
  s.metrics.damage_at.clear();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, s.time.end);
  for (int i = 0; i < 200; ++i) s.metrics.damage_at.push_back(u(rng));
  s.metrics.damage_at.push_back(s.time.end);
  s.metrics.damage_at.push_back(0.0);

  const std::string text = to_toml(s);
  const std::string fixed = replaced(text, "s_m0 = -0.0", "s_m0 = 0.02");  // back to a valid scene
  Scene back = parse(fixed);
  back.material.s_m0 = -0.0;
  expect_same_scene(back, s);
  EXPECT_HAS(text, "velocity = 0.30000000000000004\n");  // shortest round-trip form
  EXPECT_HAS(text, "ramp = 0.3333333333333333\n");
  EXPECT_HAS(text, "rho = 1800.0000000000002\n");
  EXPECT_HAS(text, "s_m0 = -0.0\n");
}

TEST(SceneRoundTrip, EveryShippedSceneLoadsAndComesBack) {
  const std::filesystem::path dir = std::filesystem::path(ORTHOPD_SOURCE_DIR) / "scenes";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no scenes folder";
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().filename().string());
    const Scene s = load_scene(e.path().string());
    expect_same_scene(parse_scene(to_toml(s), e.path().string()), s);
  }
}

// The quasi-static scenes (scenes/quasi-static/): defaults filled in, no [loading],
// [time], [metrics] or [output] written, and the written scene loads again as it is.
TEST(SceneRoundTrip, QuasiStaticScenesComeBackWithoutDynamicTables) {
  const std::filesystem::path dir = std::filesystem::path(ORTHOPD_SOURCE_DIR) / "scenes" / "quasi-static";
  int seen = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().filename().string());
    ++seen;
    const Scene s = load_scene(e.path().string());
    ASSERT_TRUE(s.quasi_static.has_value());
    EXPECT_EQ(s.quasi_static->solver, StaticSolver::conjugate_gradient);  // the default
    EXPECT_EQ(s.quasi_static->tolerance, 1e-6);
    EXPECT_EQ(s.quasi_static->increments(), 10);
    const std::string text = to_toml(s);
    for (const char* table : {"[loading]", "[time]", "[metrics]", "[output]"})
      EXPECT_EQ(text.find(table), std::string::npos) << table;
    EXPECT_HAS(text, "[quasi_static]\nclamp = \"left\"\nload_step = 1000.0\nload_max = 10000.0\n"
                     "solver = \"conjugate-gradient\"\ntolerance = 1e-06\nmax_iterations = 1000000\n");
    expect_same_scene(parse_scene(text, e.path().string()), s);
    EXPECT_EQ(to_toml(parse_scene(text, e.path().string())), text);
  }
  EXPECT_EQ(seen, 2);
}

TEST(SceneRoundTrip, JsonCarriesTheSameContent) {
  const Scene s = parse(kOrtho);
  const auto j = nlohmann::json::parse(to_json(s));
  EXPECT_EQ(j["name"], "ortho-all");
  EXPECT_EQ(j["plate"]["width"].get<double>(), s.plate.width);
  EXPECT_EQ(j["holes"].size(), 2u);
  EXPECT_EQ(j["holes"][1]["center"][0].get<double>(), 20e-3);
  EXPECT_EQ(j["cracks"][0]["b"][1].get<double>(), s.cracks[0].b[1]);
  EXPECT_EQ(j["lattice"]["horizon_ratio"].get<double>(), 3.015);
  EXPECT_EQ(j["material"]["model"], "improved-orthotropic");
  EXPECT_EQ(j["material"]["theta"].get<double>(), 45.0);
  EXPECT_EQ(j["material"]["weibull"]["seed"].get<std::uint64_t>(), 42u);
  EXPECT_EQ(j["loading"]["grips"], "left-right");
  EXPECT_EQ(j["loading"]["mode"], "strain-rate");
  EXPECT_EQ(j["time"]["dt"].get<double>(), 1e-8);
  EXPECT_EQ(j["contact"]["enabled"], false);
  EXPECT_EQ(j["metrics"]["damage_at"].size(), 2u);
  EXPECT_FALSE(j["material"].contains("E"));
  EXPECT_FALSE(nlohmann::json::parse(to_json(parse(kIso)))["time"].contains("dt"));
}

TEST(SceneRoundTrip, EnumNamesAreTheTomlSpellings) {
  EXPECT_STREQ(to_string(MaterialModel::classical_isotropic), "classical-isotropic");
  EXPECT_STREQ(to_string(MaterialModel::improved_isotropic), "improved-isotropic");
  EXPECT_STREQ(to_string(MaterialModel::improved_orthotropic), "improved-orthotropic");
  EXPECT_STREQ(to_string(Grips::top_bottom), "top-bottom");
  EXPECT_STREQ(to_string(Grips::left_right), "left-right");
  EXPECT_STREQ(to_string(LoadMode::edge_velocity), "edge-velocity");
  EXPECT_STREQ(to_string(LoadMode::strain_rate), "strain-rate");
  EXPECT_STREQ(to_string(LatticeOrientation::axes), "axes");
  EXPECT_STREQ(to_string(LatticeOrientation::fibers), "fibers");
  EXPECT_STREQ(to_string(LatticeOrientation::fibers_diagonal), "fibers-diagonal");
}

}  // namespace
}  // namespace orthopd
