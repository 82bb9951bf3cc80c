// Refusals that name the real cause: output that is off (images = false, --no-images,
// --no-fields) is not checked against the rest of the scene; numbers and counts in
// messages read as they are (no "0.001508" for 0.0015075, no 13-digit counts); derived
// values carry their units; docs/scene-format.md states the ranges the loader checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "orthopd/model/model.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/solvers/quasi_static.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"
#include "../common/test_scenes.hpp"

namespace fs = std::filesystem;

namespace orthopd {
namespace {

const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";

// The minimal scene (20 x 10 sites, time.end = 2e-5 s) with dt given.
const std::string kBase = scenes::minimal_toml + "dt = 1e-8\n";

std::string error_of(const std::string& toml, const OutputSwitches& switches = {}) {
  try {
    parse_scene(toml, "refusal.toml", {}, switches);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// kBase with the plate `sites` lattice sites wide (dx = 2e-4 m).
std::string wide(double sites) {
  std::string text = kBase;
  std::ostringstream width;
  width << "width = " << sites * 2e-4;
  text.replace(text.find("width = 4e-3"), 12, width.str());
  return text;
}

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

#define EXPECT_HAS(haystack, needle)                               \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "text: " << (haystack) << "\nexpected to contain: " << (needle)
#define EXPECT_LACKS(haystack, needle)                             \
  EXPECT_EQ(std::string(haystack).find(needle), std::string::npos) \
      << "text: " << (haystack) << "\nexpected not to contain: " << (needle)

}  // namespace

// --- output that is off ---------------------------------------------------------------

TEST(Refusals, ImagesOffAreNotCheckedAgainstTheScene) {
  // 1000 sites at 9 pixels each: 9000 pixels, above the 8192 limit; an image after time.end.
  const std::string images = "\n[output]\nimage_at = [3e-5]\nimage_scale = 9\n";
  EXPECT_HAS(error_of(wide(1000) + images), "output.image_at[0] = 3e-05 s is out of range");
  EXPECT_HAS(error_of(wide(1000) + "\n[output]\nimage_at = [0.0]\nimage_scale = 9\n"), "9000 pixels wide");
  for (const OutputSwitches& switches : {OutputSwitches{}, OutputSwitches{true, false}}) {
    const std::string toml = wide(1000) + images + (switches.no_images ? "" : "images = false\n");
    const Scene s = parse_scene(toml, "refusal.toml", {}, switches);
    EXPECT_FALSE(s.output.images);
    EXPECT_FALSE(s.output.any());
    EXPECT_EQ(s.output.image_at, std::vector<double>{3e-5});  // kept, as docs/scene-format.md says
    EXPECT_EQ(s.output.image_scale, 9);
    // The resolved scene (scene.toml) says images are off, and loads again as it is.
    const std::string resolved = to_toml(s);
    EXPECT_HAS(resolved, "images = false\nimage_at = [3e-05]\nimage_scale = 9\n");
    EXPECT_EQ(to_toml(parse_scene(resolved, "scene.toml")), resolved);
  }
  // Each key's own range still holds.
  EXPECT_HAS(error_of(kBase + "\n[output]\nimages = false\nimage_at = [-1e-6]\n"),
             "output.image_at[0] = -1e-06 s is out of range: must be >= 0");
  EXPECT_HAS(error_of(kBase + "\n[output]\nimage_at = [0.0]\nimage_scale = 17\n", {true, false}),
             "output.image_scale = 17 is out of range: must be in [1, 16]");
  EXPECT_HAS(error_of(kBase + "\n[output]\nimages = \"no\"\n", {true, false}),
             "output.images = \"no\" has the wrong type");
}

TEST(Refusals, FieldsOffAreNotCheckedAgainstTheScene) {
  const std::string fields =
      kBase + "\n[output]\nfields = [\"damage\"]\nsnapshot_at = [3e-5]\nsnapshot_interval = 1e-9\n";
  EXPECT_HAS(error_of(fields), "output.snapshot_at[0] = 3e-05 s is out of range");
  const Scene s = parse_scene(fields, "refusal.toml", {}, {false, true});
  EXPECT_FALSE(s.output.any_field());
  EXPECT_TRUE(s.output.snapshot_at.empty());
  EXPECT_FALSE(s.output.snapshot_interval);
  EXPECT_HAS(to_toml(s), "\n[output]\nfields = []\nsnapshot_at = []\nimages = false\n");
  // Fields without times (or times without fields) are no error when no field is written.
  EXPECT_NO_THROW(parse_scene(kBase + "\n[output]\nfields = [\"damage\"]\n", "refusal.toml", {}, {false, true}));
  EXPECT_NO_THROW(parse_scene(kBase + "\n[output]\nsnapshot_at = [0.0]\n", "refusal.toml", {}, {false, true}));
  // ... but a time is still a time.
  EXPECT_HAS(error_of(kBase + "\n[output]\nfields = [\"damage\"]\nsnapshot_interval = 0\n", {false, true}),
             "output.snapshot_interval = 0 s is out of range: must be > 0");
}

// A plate of 1e10 lattice sites with images asked for is refused for its size, before
// anything is allocated, with or without --no-images, never for the width of its images.
// A plate that fits but is too wide in pixels is refused for that only when images are on.
TEST(Refusals, NoImagesRefusesAHugePlateForItsSizeNotForItsImageWidth) {
  const fs::path out = test_files::fresh_dir("huge-no-images");
  const std::vector<std::string> huge = {"--set", "plate.width=10.0", "--set", "plate.height=10.0",
                                         "--set", "lattice.dx=1e-4",  "--set", "output.image_at=[1e-6]"};
  std::vector<std::string> args = {"run", fixture, "--out", out.string()};
  args.insert(args.end(), huge.begin(), huge.end());
  for (const bool no_images : {false, true}) {
    if (no_images) args.push_back("--no-images");
    const test_cli::Outcome r = test_cli::run_cli(args);
    EXPECT_EQ(r.code, exit_bad_input) << r.output;
    EXPECT_HAS(r.output, "gives 1e+05 x 1e+05 lattice sites: OrthoPD indexes points with 32-bit integers");
    EXPECT_LACKS(r.output, "pixels");
  }
  EXPECT_FALSE(fs::exists(out));
  // 10,000 x 10 sites: 10,000 pixels at image_scale 1, above the 8192 a PNG row may have.
  const std::vector<std::string> wide_plate = {
      "info",  fixture,     "--set", "plate.width=5.0",        "--set", "plate.height=5e-3",
      "--set", "cracks=[]", "--set", "output.image_at=[1e-6]", "--set", "output.image_scale=1"};
  const test_cli::Outcome with_images = test_cli::run_cli(wide_plate);
  EXPECT_EQ(with_images.code, exit_bad_input) << with_images.output;
  EXPECT_HAS(with_images.output, "gives a plate 10000 pixels wide");
  std::vector<std::string> without = wide_plate;
  without[0] = "run";
  without.insert(without.end(),
                 {"--no-images", "--out", out.string(), "--set", "time.end=1e-7", "--set", "metrics.damage_at=[]"});
  const test_cli::Outcome no_images = test_cli::run_cli(without);
  EXPECT_EQ(no_images.code, exit_ok) << no_images.output;
  fs::remove_all(out);
}

// --no-images and --no-fields on a scene whose image and snapshot times lie after time.end:
// it runs, writes neither, and its scene.toml says so and runs again.
TEST(Refusals, NoImagesAndNoFieldsRunAsceneWhoseOutputTimesLieAfterTheEnd) {
  const fs::path out = test_files::fresh_dir("no-output");
  const test_cli::Outcome r = test_cli::run_cli({"run", fixture, "--out", out.string(), "--threads", "2", "--no-images",
                                                 "--no-fields", "--set", "output.image_at=[1e-3]", "--set",
                                                 "output.fields=[\"damage\"]", "--set", "output.snapshot_at=[1e-3]"});
  ASSERT_EQ(r.code, exit_ok) << r.output;
  EXPECT_FALSE(fs::exists(out / "fields.h5"));
  EXPECT_FALSE(fs::exists(out / "images"));
  const std::string scene = text_of(out / "scene.toml");
  EXPECT_HAS(scene, "\n[output]\nfields = []\nsnapshot_at = []\nimages = false\nimage_at = [0.001]\n");
  EXPECT_NO_THROW(load_scene((out / "scene.toml").string()));
  fs::remove_all(out);
}

// --- numbers and counts in messages ---------------------------------------------------

TEST(Refusals, GripOverlapStatesTheHorizonInFull) {
  const Scene s = load_scene(fixture, {{"plate.height", "2e-3"}, {"cracks", "[]"}});
  try {
    build_model(s);
    FAIL() << "built a plate whose grips overlap";
  } catch (const InputError& e) {
    // delta = 3.015 * 0.5 mm = 1.5075 mm, all of it.
    EXPECT_HAS(e.what(), "the two grips (the points within delta = 0.0015075 m of opposite edges) overlap");
  }
}

TEST(Refusals, HugeCountsInMessagesHaveThreeDigitsAndAnExponent) {
  EXPECT_HAS(error_of(wide(1e12) + "\n[output]\nimage_at = [0.0]\n"),
             "lattice.dx = 2e-04 m is out of range: gives 1e+12 x 10 lattice sites: OrthoPD indexes points with "
             "32-bit integers, at most 2147483647 points");
  EXPECT_HAS(error_of(wide(1000) + "\n[output]\nimage_at = [0.0]\nimage_scale = 9\n"),
             "gives a plate 9000 pixels wide: must be <= 8192 pixels (1000 lattice sites)");
  // More sites than a 64-bit integer holds: the counts stay counts.
  EXPECT_HAS(error_of(wide(2e19) + "\n[output]\nimage_at = [0.0]\n"), "gives 2e+19 x 10 lattice sites");
}

// A hole in a plate of 2e19 x 10 sites is refused for the plate's size, not taken for "every
// point removed" from a count that overflowed.
TEST(Refusals, AHoleInAPlateBeyondSixtyFourBitCountsIsNotTakenForAnEmptyPlate) {
  const std::string e = error_of(wide(2e19) + "\n[[holes]]\ncenter = [0.0, 0.0]\nradius = 4e-4\n");
  EXPECT_HAS(e, "gives 2e+19 x 10 lattice sites: OrthoPD indexes points with 32-bit integers");
  EXPECT_LACKS(e, "remove every");
}

// --- derived values -------------------------------------------------------------------

TEST(Refusals, DerivedValuesCarryTheirUnits) {
  const nlohmann::json d = nlohmann::json::parse(derived_json(build_model(load_scene(fixture))));
  for (const char* unitless : {"c0", "c_m", "c_a", "fiber_sum_S"}) EXPECT_FALSE(d.contains(unitless)) << unitless;
  // improved-isotropic: c0 = 315 E / (8 pi h delta^3) (docs/scene-format.md), in N/m^6.
  const double E = 8.6e9, h = 1e-3, delta = 3.015 * 0.5e-3;
  EXPECT_NEAR(d["c0_N_per_m6"].get<double>() / (315 * E / (8 * std::numbers::pi * h * std::pow(delta, 3))), 1.0, 1e-12);
  EXPECT_EQ(d["c_a_N_per_m6"].get<double>(), 0.0);  // no fibers
  EXPECT_EQ(d["fiber_sum_S_m4"].get<double>(), 0.0);
  // The quasi-static scenes' derived values name the micromodulus the same way.
  const Model beam =
      build_model(load_scene(std::string(ORTHOPD_SOURCE_DIR) + "/scenes/quasi-static/beam-classical.toml"));
  const nlohmann::json q = nlohmann::json::parse(static_derived_json(beam, build_static_setup(beam)));
  EXPECT_FALSE(q.contains("c0"));
  EXPECT_GT(q["c0_N_per_m6"].get<double>(), 0.0);
  EXPECT_TRUE(d.contains("horizon_m"));
  EXPECT_TRUE(d.contains("dt_crit_s"));
}

// --- the documented ranges ------------------------------------------------------------

// The critical stretch: the loader takes (0, 1000] (above 1 for elastic studies, whose bonds
// practically never break), and docs/scene-format.md says the same for every stretch key.
TEST(Refusals, SceneFormatStatesTheStretchRangeTheLoaderChecks) {
  std::string toml = kBase;
  toml.replace(toml.find("s0 = 0.02"), 9, "s0 = 1000");
  EXPECT_EQ(error_of(toml), "");
  toml.replace(toml.find("s0 = 1000"), 9, "s0 = 1001");
  const std::string refused = error_of(toml);
  const std::string range = "(0, 1000]";
  EXPECT_HAS(refused, "material.s0 = 1001 is out of range: must be in " + range);

  const std::string doc = text_of(fs::path(ORTHOPD_SOURCE_DIR) / "docs" / "scene-format.md");
  ASSERT_FALSE(doc.empty()) << "docs/scene-format.md";
  std::istringstream lines(doc);
  int stated = 0;
  for (std::string line; std::getline(lines, line);) {
    for (const char* key : {"s0 = ", "# s_m0 = ", "# s_a0 = "}) {
      if (line.rfind(key, 0) != 0) continue;
      ++stated;
      EXPECT_HAS(line, "in " + range);
    }
  }
  // ... and for the s0 derived from G0: the paragraph "With `G0`, ...", its line breaks as spaces.
  const std::size_t from = doc.find("With `G0`, the isotropic models derive the critical stretch");
  ASSERT_NE(from, std::string::npos);
  std::string paragraph = doc.substr(from, doc.find("\n\n", from) - from);
  std::replace(paragraph.begin(), paragraph.end(), '\n', ' ');
  EXPECT_HAS(paragraph, "the result must be in " + range);
  EXPECT_EQ(stated, 3);
}

}  // namespace orthopd
