// The scene's [output] table: defaults (nothing written), the checks and their messages,
// the round trip, and that output options stay out of the scene hash.
#include <gtest/gtest.h>

#include <string>

#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/test_scenes.hpp"

namespace orthopd {
namespace {

// The minimal scene with dt given.
const std::string kBase = scenes::minimal_toml + "dt = 1e-8\n";

Scene with_output(const std::string& output) { return parse_scene(kBase + "\n[output]\n" + output, "out.toml"); }

std::string error_of(const std::string& output) {
  try {
    with_output(output);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_HAS(haystack, needle)                               \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "message: " << (haystack) << "\nexpected to contain: " << (needle)

}  // namespace

TEST(OutputSpec, NothingIsWrittenByDefault) {
  const Scene s = parse_scene(kBase, "out.toml");
  EXPECT_FALSE(s.output.any());
  EXPECT_FALSE(s.output.any_field());
  EXPECT_FALSE(s.output.images);
  EXPECT_TRUE(s.output.image_at.empty());
  EXPECT_EQ(s.output.image_scale, 16);  // 600 px / 20 sites = 30, at most 16
  EXPECT_FALSE(with_output("").output.any());
}

TEST(OutputSpec, FieldsAndTimesAreRead) {
  const Scene s =
      with_output("fields = [\"damage\", \"displacement\"]\nsnapshot_at = [1e-6, 2e-5]\nsnapshot_interval = 5e-6\n");
  EXPECT_TRUE(s.output.displacement);
  EXPECT_TRUE(s.output.damage);
  EXPECT_FALSE(s.output.velocity);
  EXPECT_EQ(s.output.snapshot_at, (std::vector<double>{1e-6, 2e-5}));
  ASSERT_TRUE(s.output.snapshot_interval);
  EXPECT_EQ(*s.output.snapshot_interval, 5e-6);
  EXPECT_TRUE(s.output.wants_fields());
  EXPECT_FALSE(s.output.wants_images());
}

TEST(OutputSpec, ImagesDefaultToOnWhenTimesAreGiven) {
  const Scene s = with_output("image_at = [1e-5]\nimage_scale = 3\n");
  EXPECT_TRUE(s.output.images);
  EXPECT_TRUE(s.output.wants_images());
  EXPECT_EQ(s.output.image_scale, 3);
  const Scene off = with_output("image_at = [1e-5]\nimages = false\n");
  EXPECT_FALSE(off.output.wants_images());
  EXPECT_FALSE(off.output.any());
}

TEST(OutputSpec, BadValuesNameTheKeyAndTheRange) {
  EXPECT_HAS(error_of("field = [\"damage\"]\n"), "unknown key 'output.field' (did you mean 'fields'?)");
  EXPECT_HAS(error_of("fields = [\"damge\"]\nsnapshot_at = [0.0]\n"),
             "output.fields[0] = \"damge\" is out of range: must be one of 'displacement', 'damage', 'velocity', "
             "'intact_bonds' "
             "(did you mean 'damage'?)");
  EXPECT_HAS(error_of("fields = [\"damage\", \"damage\"]\nsnapshot_at = [0.0]\n"),
             "output.fields[1] = \"damage\" is listed twice");
  EXPECT_HAS(error_of("fields = \"damage\"\n"), "output.fields = \"damage\" has the wrong type: expected an array");
  EXPECT_HAS(error_of("fields = [\"damage\"]\nsnapshot_at = [3e-5]\n"),
             "output.snapshot_at[0] = 3e-05 s is out of range: must be in [0, 2e-05] (time.end)");
  EXPECT_HAS(error_of("fields = [\"damage\"]\nsnapshot_interval = 0\n"),
             "output.snapshot_interval = 0 s is out of range: must be in (0, 2e-05] (time.end)");
  EXPECT_HAS(error_of("fields = [\"damage\"]\nsnapshot_interval = 1e-9\n"),
             "output.snapshot_interval = 1e-09 s is out of range: must be >= time.dt = 1e-08 s");
  EXPECT_HAS(error_of("fields = [\"damage\"]\n"), "output.fields needs snapshot times");
  EXPECT_HAS(error_of("snapshot_at = [1e-6]\n"), "output.snapshot_at needs output.fields");
  EXPECT_HAS(error_of("images = true\n"), "output.images = true needs output.image_at");
  EXPECT_HAS(error_of("image_at = [1e-6]\nimage_scale = 0\n"),
             "output.image_scale = 0 is out of range: must be in [1, 16] (pixels per lattice spacing)");
  EXPECT_HAS(error_of("image_at = [1e-6]\nimage_scale = 2.0\n"),
             "output.image_scale = 2 has the wrong type: expected an integer, got a float");
  EXPECT_HAS(error_of("images = 1\nimage_at = [1e-6]\n"), "output.images = 1 has the wrong type");
  // Every message starts with the file and says where the value came from.
  EXPECT_EQ(error_of("images = true\n").rfind("out.toml: ", 0), 0u);
  EXPECT_HAS(error_of("images = true\n"), "(line ");
}

TEST(OutputSpec, ImagesWiderThanTheLimitAreRefused) {
  std::string wide = kBase;
  wide.replace(wide.find("width = 4e-3"), 12, "width = 0.2");  // 1000 sites
  try {
    parse_scene(wide + "\n[output]\nimage_at = [0.0]\nimage_scale = 9\n", "wide.toml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "gives a plate 9000 pixels wide: must be <= 8192 pixels (1000 lattice sites)");
  }
}

TEST(OutputSpec, OverridesReachTheOutputTable) {
  const Scene s =
      parse_scene(kBase, "out.toml", {{"output.fields", "[\"velocity\"]"}, {"output.snapshot_interval", "1e-6"}});
  EXPECT_TRUE(s.output.velocity);
  try {
    parse_scene(kBase, "out.toml", {{"output.image_at", "[1.0]"}});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "output.image_at[0] = 1 s is out of range");
    EXPECT_HAS(e.what(), "(--set output.image_at)");
  }
}

TEST(OutputSpec, RoundTripsThroughTheResolvedScene) {
  const Scene s = with_output(
      "fields = [\"velocity\", \"damage\"]\nsnapshot_interval = 5e-6\nimage_at = [1e-5, 0.0]\nimage_scale = 2\n");
  const std::string text = to_toml(s);
  EXPECT_HAS(text, "\n[output]\nfields = [\"damage\", \"velocity\"]\nsnapshot_at = []\nsnapshot_interval = 5e-06\n"
                   "images = true\nimage_at = [1e-05, 0.0]\nimage_scale = 2\n");
  const Scene back = parse_scene(text, "out.toml");
  EXPECT_EQ(to_toml(back), text);
  // A resolved scene without output asks for nothing again.
  EXPECT_FALSE(parse_scene(to_toml(parse_scene(kBase, "out.toml")), "out.toml").output.any());
}

TEST(OutputSpec, OutputOptionsDoNotChangeTheSceneHash) {
  const Scene plain = parse_scene(kBase, "out.toml");
  const Scene asked = with_output("fields = [\"damage\"]\nsnapshot_at = [0.0]\nimage_at = [1e-6]\n");
  EXPECT_EQ(scene_hash(plain), scene_hash(asked));
  EXPECT_NE(to_toml(plain), to_toml(asked));
  EXPECT_EQ(physics_toml(plain), physics_toml(asked));
  EXPECT_EQ(physics_toml(asked).find("[output]"), std::string::npos);
  // ... while a physics key does.
  EXPECT_NE(scene_hash(plain), scene_hash(parse_scene(kBase, "out.toml", {{"loading.velocity", "31"}})));
}

}  // namespace orthopd
