// The grip layers: which points each grip holds (docs/model.md section 11).

#include <gtest/gtest.h>

#include <string>

#include "orthopd/discretization/loading.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/output/provenance.hpp"
#include "orthopd/scene/scene_loader.hpp"

using namespace orthopd;

namespace {
const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";

// The fixture is 40 x 24 sites at dx = 0.5 mm, gripped top and bottom.
constexpr std::size_t sites_per_row = 40;
}  // namespace

TEST(Grips, EachGripHoldsTheRowsWithinTheHorizonByDefault) {
  const Scene s = load_scene(fixture);
  const GripLoading g = build_grips(s, build_lattice(s));
  // Rows sit dx/2, 3dx/2, 5dx/2 in from the edge: three lie within delta = 3.015 dx.
  EXPECT_EQ(g.negative.size(), 3 * sites_per_row);
  EXPECT_EQ(g.positive.size(), 3 * sites_per_row);
}

TEST(Grips, GripDepthChoosesHowManyRowsEachGripHolds) {
  for (const auto& [depth, rows] : {std::pair{"0.3e-3", 1u}, {"0.8e-3", 2u}, {"2.4e-3", 5u}}) {
    const Scene s = load_scene(fixture, {{"loading.grip_depth", depth}});
    const GripLoading g = build_grips(s, build_lattice(s));
    EXPECT_EQ(g.negative.size(), rows * sites_per_row) << "grip_depth = " << depth;
    EXPECT_EQ(g.positive.size(), rows * sites_per_row) << "grip_depth = " << depth;
  }
}

TEST(Grips, AGripDepthEqualToTheHorizonIsTheDefaultSceneButNotItsHash) {
  const Scene plain = load_scene(fixture);
  const Scene same = load_scene(fixture, {{"loading.grip_depth", "1.5075e-3"}});
  EXPECT_EQ(build_grips(plain, build_lattice(plain)).negative, build_grips(same, build_lattice(same)).negative);
  // A scene without the key keeps the hash it had before the key existed; one that gives it is
  // a different input, even when the value is the default.
  EXPECT_NE(scene_hash(plain), scene_hash(same));
}
