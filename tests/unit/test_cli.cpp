// The command line: exit codes, messages and the run folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"

namespace fs = std::filesystem;

namespace {

const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";

using test_cli::Outcome;
using test_cli::run_cli;
using test_files::fresh_dir;

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(Cli, RunWritesACompleteRunFolder) {
  const fs::path out = fresh_dir("run");
  const Outcome r = run_cli("run " + fixture + " --out " + out.string() + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* name : {"scene.toml", "derived.json", "series.csv", "metrics.json"}) {
    EXPECT_TRUE(fs::exists(out / name)) << name;
    EXPECT_FALSE(fs::exists(out / (std::string(name) + ".part"))) << name;
  }
  const nlohmann::json m = read_json(out / "metrics.json");
  EXPECT_EQ(m["complete"], true);
  EXPECT_EQ(m["scene"], "small-crack");
  EXPECT_TRUE(m["t_break"].is_number());
  EXPECT_TRUE(m["t_init"].is_number());
  EXPECT_EQ(m["damage_points_at"].size(), 2u);
  EXPECT_GT(m["bond_updates_per_s"].get<double>(), 0.0);
  EXPECT_NE(r.output.find("bond updates/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("forces"), std::string::npos) << r.output;
  // The resolved scene runs again and gives the same metrics.
  const fs::path again = fresh_dir("again");
  ASSERT_EQ(run_cli("run " + (out / "scene.toml").string() + " --out " + again.string()).code, 0);
  const nlohmann::json m2 = read_json(again / "metrics.json");
  for (const char* key : {"t_break", "t_init", "t_init_flaw", "t_edge", "t_fail", "damage_points_at",
                          "broken_bonds_final", "scene_hash"}) {
    EXPECT_EQ(m[key], m2[key]) << key;
  }
  fs::remove_all(out);
  fs::remove_all(again);
}

TEST(Cli, InfoPrintsDerivedValues) {
  const Outcome r = run_cli("info " + fixture);
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json d = nlohmann::json::parse(r.output);
  EXPECT_EQ(d["points"], 40 * 24);
  EXPECT_GT(d["dt_crit_s"].get<double>(), 2e-8);
  EXPECT_GT(d["c0_N_per_m6"].get<double>(), 0.0);
  EXPECT_GT(d["memory_bytes"].get<double>(), 0.0);
}

TEST(Cli, PointOrdersGiveTheSameResults) {
  // Column strips are the default; row-major and Morton order are chosen on the command
  // line, derived.json says which ran, and the metrics do not change.
  struct Choice {
    std::string flags, layout, order;
  };
  const Choice choices[] = {{"", "per-point", "column strips"},
                            {"--point-order row-major", "per-point", "column strips"},
                            {"--point-order morton", "per-point", "morton"}};
  nlohmann::json first;
  for (const Choice& c : choices) {
    SCOPED_TRACE(c.flags);
    const fs::path out = fresh_dir("layout");
    const Outcome r = run_cli("run " + fixture + " --out " + out.string() + " --no-images " + c.flags);
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json k = read_json(out / "derived.json")["kernel"], m = read_json(out / "metrics.json");
    if (k["isa"] != "scalar") EXPECT_EQ(k["bond_layout"], c.layout);  // "reference" on a CPU without SSE2
    EXPECT_EQ(k["point_order"], c.order);
    if (first.is_null()) first = m;
    for (const char* key :
         {"t_break", "t_init", "t_init_flaw", "t_edge", "t_fail", "damage_points_at", "broken_bonds_final"}) {
      EXPECT_EQ(m[key], first[key]) << key;
    }
    fs::remove_all(out);
  }
}

TEST(Cli, RetiredBondLayoutOptionIsRefused) {
  // The pair layout is gone and per point is the one layout: a script that still names
  // one is told so, not run with a quietly ignored option.
  const Outcome r = run_cli("info " + fixture + " --bond-layout per-point");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("--bond-layout"), std::string::npos) << r.output;
}

TEST(Cli, MissingSceneFileIsBadInput) {
  const Outcome r = run_cli("run no-such-scene.toml");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no-such-scene.toml"), std::string::npos) << r.output;
}

TEST(Cli, VersionNamesTheVersionAndTheRevision) {
  const Outcome r = run_cli("--version");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("orthopd ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("(revision "), std::string::npos) << r.output;
}

TEST(Cli, AnUnknownCommandIsNamedWithTheCommandsThereAre) {
  const Outcome r = run_cli("bogus");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown command 'bogus': the commands are run, ensemble, info and stability"),
            std::string::npos)
      << r.output;
}

TEST(Cli, RunWithoutASceneSaysWhatItNeeds) {
  const Outcome r = run_cli("run");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("orthopd run needs a scene file (orthopd run SCENE) or the folder of a run to continue"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("is required"), std::string::npos) << r.output;
}

TEST(Cli, UnwritableOutputFolderIsAnIoError) {
  // A folder below a regular file cannot be created, even by root.
  const fs::path out = fresh_dir("unwritable");
  fs::create_directories(out);
  std::ofstream(out / "file") << "x";
  const Outcome r = run_cli("run " + fixture + " --out " + (out / "file" / "run").string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("output folder"), std::string::npos) << r.output;
  fs::remove_all(out);
}

TEST(Cli, DtAboveDtCritIsRefused) {
  const Outcome r = run_cli("info " + fixture + " --set time.dt=1e-6 --set metrics.interval=1e-6");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("dt_crit"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("small-crack.toml"), std::string::npos) << r.output;
}

TEST(Cli, MalformedOverrideIsBadInput) {
  const Outcome r = run_cli("info " + fixture + " --set time.dt");
  EXPECT_EQ(r.code, 2) << r.output;
  const Outcome unknown = run_cli("info " + fixture + " --set time.dtt=1e-8");
  EXPECT_EQ(unknown.code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("did you mean"), std::string::npos) << unknown.output;
}

TEST(Cli, OutputIsWrittenOnlyWhenAskedAndTheFlagsTurnItOff) {
  const fs::path out = fresh_dir("output");
  const std::string asked = " --set 'output.fields=[\"damage\"]' --set output.snapshot_at=[2e-6]"
                            " --set 'output.image_at=[0.0, 4e-6]'";
  Outcome r = run_cli("run " + fixture + " --out " + out.string() + asked);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "fields.h5"));
  EXPECT_TRUE(fs::exists(out / "fields.xmf"));
  EXPECT_TRUE(fs::exists(out / "images" / "damage-000.000us.png"));
  EXPECT_TRUE(fs::exists(out / "images" / "damage-004.000us.png"));
  EXPECT_NE(r.output.find("output"), std::string::npos) << r.output;  // the phase table
  // Same run, both kinds turned off: nothing of it is left, and scene.toml says so.
  r = run_cli("run " + fixture + " --out " + out.string() + asked + " --no-images --no-fields");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "fields.h5"));
  EXPECT_FALSE(fs::exists(out / "fields.xmf"));
  EXPECT_FALSE(fs::exists(out / "images"));
  std::ifstream in(out / "scene.toml");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("[output]\nfields = []\nsnapshot_at = []\nimages = false\n"), std::string::npos)
      << text.str();
  fs::remove_all(out);
}

TEST(Cli, UnstableDtRunsWithAWarningOnlyWhenAllowed) {
  const std::string dt = " --set time.dt=3.8e-7 --set metrics.interval=3.8e-7";  // 1.99 dt_crit
  Outcome r = run_cli("info " + fixture + dt + " --set time.allow_unstable_dt=true");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json d = nlohmann::json::parse(r.output);
  ASSERT_TRUE(d.contains("warnings")) << r.output;
  EXPECT_NE(d["warnings"][0].get<std::string>().find("above the stable step dt_crit"), std::string::npos);
  EXPECT_FALSE(nlohmann::json::parse(run_cli("info " + fixture).output).contains("warnings"));
}

TEST(Cli, BlowUpIsANumericalFailureWithPartialResults) {
  // Twice dt_crit with bonds that cannot break: nothing goes NaN for a while, the energy
  // detector stops the run.
  const fs::path out = fresh_dir("blow-up");
  const Outcome r = run_cli("run " + fixture + " --out " + out.string() +
                            " --set time.dt=3.8e-7 --set metrics.interval=3.8e-7 --set time.allow_unstable_dt=true"
                            " --set material.s0=1000 --set 'metrics.damage_at=[]' --set time.end=15.2e-6");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("warning: time.dt = 3.8e-07 s is 1.987 dt_crit"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("numerical failure: blow-up at step "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("likely cause: dt = 1.987 dt_crit is above the stable step"), std::string::npos) << r.output;
  const nlohmann::json m = read_json(out / "metrics.json");
  EXPECT_EQ(m["complete"], false);
  EXPECT_EQ(m["status"], "partial");
  // Of 40 (t_end = 15.2 us), at an energy sample: every 10 steps (energy.hpp).
  EXPECT_LT(m["steps"].get<int>(), 40);
  EXPECT_EQ(m["steps"].get<int>() % 10, 0);
  EXPECT_TRUE(fs::exists(out / "series.csv"));
  EXPECT_TRUE(read_json(out / "derived.json").contains("warnings"));
  fs::remove_all(out);
}
