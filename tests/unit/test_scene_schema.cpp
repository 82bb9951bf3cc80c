// The table of scene keys (scene_schema.hpp): the reader reads every key it lists, the
// resolved scene writes only keys it lists, the scene hash of every shipped scene is the
// one its golden file records, and docs/scene-format.md's key reference is rendered from it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/scene/scene_schema.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"

namespace fs = std::filesystem;
using namespace orthopd;

namespace {

const fs::path source_dir = ORTHOPD_SOURCE_DIR;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string error_of(const fs::path& scene, const std::vector<Override>& overrides) {
  try {
    load_scene(scene.string(), overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

// A shipped scene that has the table of `key` (and its model).
fs::path scene_for(const KeySpec& k) {
  if (k.key.starts_with("quasi_static")) return source_dir / "scenes/quasi-static/beam-improved.toml";
  if (k.model == ForModel::orthotropic) return source_dir / "scenes/plate-crack-0.toml";
  return source_dir / "scenes/concrete-iso.toml";  // isotropic, with holes and cracks
}

// The key as --set addresses it: the first entry of an array of tables.
std::string set_path(std::string_view key) {
  std::string out(key);
  for (auto at = out.find("[]"); at != std::string::npos; at = out.find("[]")) out.replace(at, 2, "[0]");
  return out;
}

}  // namespace

// A key in the schema that the reader did not read would be accepted and ignored: each
// one, given a value of no type it takes, must be refused, and not as an unknown key.
TEST(SceneSchema, TheReaderReadsEveryKeyOfTheSchema) {
  int checked = 0;
  for (const KeySpec& k : scene_keys()) {
    if (k.is_table()) continue;
    const std::string key = set_path(k.key);
    SCOPED_TRACE(key);
    const std::string msg = error_of(scene_for(k), {{key, "{ x = 1 }"}});
    EXPECT_NE(msg, "accepted");
    EXPECT_EQ(msg.find("unknown"), std::string::npos) << msg;
    EXPECT_NE(msg.find(key.substr(key.rfind('.') + 1)), std::string::npos) << msg;
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

// Every key of a resolved scene is a key of the schema, with the schema's type.
TEST(SceneSchema, TheResolvedSceneWritesOnlySchemaKeys) {
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& t,
                                                                            const std::string& path) {
    for (const auto& [name, v] : t.items()) {
      const std::string key = path.empty() ? name : path + "." + name;
      SCOPED_TRACE(key);
      const KeySpec* spec = find_key(key);
      ASSERT_NE(spec, nullptr);
      EXPECT_NE(spec->resolved, nullptr);
      if (v.is_object()) {
        EXPECT_EQ(spec->type, KeyType::table);
        walk(v, key);
      } else if (spec->type == KeyType::table_array) {
        for (const auto& e : v) walk(e, key + "[]");
      } else {
        EXPECT_FALSE(spec->is_table());
      }
    }
  };
  for (const char* scene : {"scenes/concrete-iso.toml", "scenes/plate-crack-45.toml", "scenes/concrete-0-m10.toml",
                            "scenes/quasi-static/beam-classical.toml", "tests/fixtures/small-crack.toml"}) {
    SCOPED_TRACE(scene);
    walk(nlohmann::json::parse(to_json(load_scene((source_dir / scene).string()))), "");
  }
}

// The scene hash is FNV-1a of physics_toml: the writer's text must not change for any
// shipped scene, or every golden file and checkpoint would stop matching its scene.
TEST(SceneSchema, ShippedScenesKeepTheSceneHashOfTheirGoldenFiles) {
  int seen = 0;
  for (const auto& e : fs::directory_iterator(source_dir / "tests/golden")) {
    if (e.path().extension() != ".json") continue;
    const fs::path scene = source_dir / "scenes" / (e.path().stem().string() + ".toml");
    if (!fs::exists(scene)) continue;
    SCOPED_TRACE(scene.filename().string());
    const auto golden = nlohmann::json::parse(read_text(e.path()));
    EXPECT_EQ(scene_hash(load_scene(scene.string())), golden.at("scene_hash").get<std::string>());
    ++seen;
  }
  EXPECT_GE(seen, 16);
}

// An override is checked against the schema before it is applied: a misspelled key is
// named as such, even in a table the scene then refuses (a quasi-static scene has no [time]).
TEST(SceneSchema, AMisspelledOverrideIsNamedBeforeTheSceneIsRead) {
  const fs::path beam = source_dir / "scenes/quasi-static/beam-improved.toml";
  EXPECT_EQ(error_of(beam, {{"time.dtt", "1e-8"}}),
            beam.string() + ": unknown key 'time.dtt' (did you mean 'dt'?) (--set time.dtt)");
  EXPECT_EQ(error_of(beam, {{"material.E2", "1e9"}}).find("unknown"), std::string::npos);  // a key of the schema
  EXPECT_EQ(error_of(beam, {{"materil.E", "1e9"}}),
            beam.string() + ": unknown table 'materil' (did you mean 'material'?) (--set materil.E)");
}

// docs/scene-format.md's key reference is generated from the schema; on a mismatch this
// prints the text and the command that regenerates it.
TEST(SceneKeyReference, CommittedPageIsCurrent) {
  const std::string page = read_text(source_dir / "docs/scene-format.md");
  const auto begin = page.find(key_reference_begin);
  const auto end = page.find(key_reference_end);
  ASSERT_NE(begin, std::string::npos) << "docs/scene-format.md has no " << key_reference_begin;
  ASSERT_NE(end, std::string::npos) << "docs/scene-format.md has no " << key_reference_end;
  const std::string committed = page.substr(begin, page.find('\n', end) + 1 - begin);
  const std::string rendered = render_key_reference();
  EXPECT_EQ(committed, rendered)
      << "docs/scene-format.md's key reference is out of date; regenerate it with\n"
         "  cmake --build build --target scene_keys_doc && build/tests/scene_keys_doc docs/scene-format.md\n"
         "The reference from the schema:\n"
      << rendered;
}

// The reference states each key's default as the reader applies it.
TEST(SceneKeyReference, DefaultsAreTheOnesTheReaderApplies) {
  const Scene s = load_scene((source_dir / "tests/fixtures/small-crack.toml").string());
  const auto j = nlohmann::json::parse(to_json(s));
  for (const KeySpec& k : scene_keys()) {
    if (k.need != Need::defaulted || k.key.find("[]") != std::string_view::npos) continue;
    const std::string key(k.key);
    const auto dot = key.find('.');
    if (dot == std::string::npos || !j.contains(key.substr(0, dot))) continue;
    SCOPED_TRACE(key);
    const auto& table = j[key.substr(0, dot)];
    const std::string name = key.substr(dot + 1);
    if (!table.contains(name)) continue;
    // A key the fixture leaves out reads as its default: the written value is the default's.
    const auto given = read_text(source_dir / "tests/fixtures/small-crack.toml");
    if (given.find("\n" + name + " =") != std::string::npos) continue;
    EXPECT_EQ(table[name], nlohmann::json::parse(std::string(k.fallback))) << k.fallback;
  }
}
