// Regression tier: every scene in scenes/ runs at the paper's resolution and its
// crack-time metrics are compared with tests/golden/<scene>.json, within the tolerance
// written in that file. A golden file records the revision and the scene hash that made
// it. To regenerate on purpose (after a physics change you mean to make):
//   ORTHOPD_REGENERATE_GOLDEN=1 ./build/tests/regression_tests
// (tools/regenerate-golden.sh does that and shows the diff).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "orthopd/model/model.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/solvers/run.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace orthopd;

namespace {

const fs::path source_dir = ORTHOPD_SOURCE_DIR;

std::vector<std::string> scene_names() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(source_dir / "scenes")) {
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The crack-time metrics the golden files hold, taken from the run's own metrics.json
// text, so the test checks what users get.
json metrics_of(const Model& m, const RunResult& r) {
  const json all = json::parse(metrics_json(m, r, true, ""));
  json out;
  for (const char* key : {"t_break", "t_init", "t_init_flaw", "t_edge", "t_fail", "damage_points_at",
                          "damage_points_final", "broken_bonds_final"}) {
    out[key] = all.at(key);
  }
  return out;
}

// Counts may move by this fraction (or by the absolute floor, for small counts) across
// compilers and libm versions; a change of the physics moves them far more.
constexpr double count_relative = 0.02;
constexpr double count_absolute = 5;

void expect_count_near(const json& got, const json& want, const std::string& what) {
  const double g = got.get<double>(), w = want.get<double>();
  EXPECT_LE(std::abs(g - w), std::max(count_absolute, count_relative * std::abs(w)))
      << what << ": got " << g << ", golden " << w;
}

class SceneCrackTimes : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(SceneCrackTimes, MatchGolden) {
  const std::string name = GetParam();
  const Scene scene = load_scene((source_dir / "scenes" / (name + ".toml")).string());
  Model model = build_model(scene);
  RunOptions options;
  options.log = true;
  const RunResult result = run_model(model, options);
  const json got = metrics_of(model, result);
  const fs::path golden_path = source_dir / "tests" / "golden" / (name + ".json");
  const double interval = model.dt * double(model.sample_every);

  if (std::getenv("ORTHOPD_REGENERATE_GOLDEN")) {
    json golden = {{"scene", name},
                   {"scene_hash", scene_hash(scene)},
                   {"revision", revision()},
                   {"regenerate", "ORTHOPD_REGENERATE_GOLDEN=1 ./build/tests/regression_tests"},
                   {"tolerance",
                    {{"time_s", interval},
                     {"time_note", "one sampling interval"},
                     {"count_relative", count_relative},
                     {"count_absolute", count_absolute}}},
                   {"metrics", got}};
    std::ofstream(golden_path) << golden.dump(2) << "\n";
    GTEST_SKIP() << "regenerated " << golden_path;
  }

  ASSERT_TRUE(fs::exists(golden_path)) << "no golden file " << golden_path << "; regenerate on purpose";
  std::ifstream in(golden_path);
  const json golden = json::parse(in);
  EXPECT_EQ(golden["scene_hash"], scene_hash(scene))
      << "scenes/" << name << ".toml changed since the golden file was made (revision " << golden["revision"]
      << "): regenerate it on purpose";
  const json& want = golden["metrics"];
  const double time_tol = golden["tolerance"]["time_s"].get<double>() * (1 + 1e-9);
  for (const char* key : {"t_break", "t_init", "t_init_flaw", "t_edge", "t_fail"}) {
    if (want[key].is_null() || got[key].is_null()) {
      EXPECT_EQ(got[key], want[key]) << key;
    } else {
      EXPECT_NEAR(got[key].get<double>(), want[key].get<double>(), time_tol) << key;
    }
  }
  ASSERT_EQ(got["damage_points_at"].size(), want["damage_points_at"].size());
  for (std::size_t k = 0; k < want["damage_points_at"].size(); ++k) {
    expect_count_near(got["damage_points_at"][k]["damage_points"], want["damage_points_at"][k]["damage_points"],
                      "damage points at t = " + want["damage_points_at"][k]["t"].dump());
  }
  expect_count_near(got["damage_points_final"], want["damage_points_final"], "final damage points");
  expect_count_near(got["broken_bonds_final"], want["broken_bonds_final"], "final broken bonds");
}

INSTANTIATE_TEST_SUITE_P(Paper, SceneCrackTimes, ::testing::ValuesIn(scene_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string id = info.param;
                           std::replace(id.begin(), id.end(), '-', '_');
                           return id;
                         });
