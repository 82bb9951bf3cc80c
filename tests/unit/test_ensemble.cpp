// orthopd ensemble (ensemble.hpp) on the small fixture made a Weibull scene: each seed's
// metrics.json as `orthopd run --set material.weibull.seed=K` writes it, to the last bit; the
// summary independent of the threads; a rerun keeping the finished seeds and running the
// others; a stop leaving no summary; the refusals; the progress lines on a terminal only.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"

namespace fs = std::filesystem;
using test_cli::Outcome;
using test_cli::run_cli;
using test_files::fresh_dir;

namespace {

const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";
const std::string weibull = "material.weibull.m=5";  // the fixture has no [material.weibull] table

Outcome ensemble(const fs::path& out, int seeds, int threads = 1, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"ensemble", fixture,      "--seeds",   std::to_string(seeds),
                                   "--out",    out.string(), "--threads", std::to_string(threads),
                                   "--set",    weibull};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_cli(args);
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// metrics.json without what the wall clock decides.
nlohmann::json results_of(const fs::path& metrics) {
  nlohmann::json j = nlohmann::json::parse(text_of(metrics));
  for (const char* clock : {"wall_s", "loop_s", "bond_updates_per_s", "phases_s", "peak_resident_bytes"})
    j.erase(clock);
  return j;
}

// When and where a file was written: a rewrite changes one or the other.
std::pair<long long, long long> written(const fs::path& p) {
  struct stat st {};
  ::stat(p.c_str(), &st);
  return {static_cast<long long>(st.st_ino), st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec};
}

}  // namespace

TEST(Ensemble, EachSeedsMetricsEqualAPlainRunsBitForBit) {
  const fs::path dir = fresh_dir("ensemble-plain");
  const Outcome e = ensemble(dir, 3);
  ASSERT_EQ(e.code, 0) << e.output;
  for (int seed = 1; seed <= 3; ++seed) {
    const fs::path plain = fresh_dir("ensemble-plain-run-" + std::to_string(seed));
    const Outcome r = run_cli({"run", fixture, "--out", plain.string(), "--threads", "1", "--set", weibull, "--set",
                               "material.weibull.seed=" + std::to_string(seed)});
    ASSERT_EQ(r.code, 0) << r.output;
    const fs::path seed_dir = dir / ("seed-000" + std::to_string(seed));
    EXPECT_EQ(results_of(seed_dir / "metrics.json").dump(), results_of(plain / "metrics.json").dump()) << seed;
    EXPECT_EQ(text_of(seed_dir / "series.csv"), text_of(plain / "series.csv")) << seed;
    fs::remove_all(plain);
  }
  // The seeds differ (else the test would compare one run three times).
  EXPECT_NE(results_of(dir / "seed-0001/metrics.json")["scene_hash"],
            results_of(dir / "seed-0002/metrics.json")["scene_hash"]);
  const nlohmann::json summary = nlohmann::json::parse(text_of(dir / "summary.json"));
  EXPECT_EQ(summary["complete"], true);
  EXPECT_EQ(summary["seeds"], 3);
  EXPECT_EQ(summary["metrics"]["t_fail"]["never_share"], 1.0);  // the fixture's plate does not fail by 4 us
  EXPECT_EQ(summary["metrics"]["broken_bonds_final"]["n"], 3);
  fs::remove_all(dir);
}

// The summary as seeds.csv and summary.json give it, without the wall-clock fields.
std::string summary_results(const fs::path& dir) {
  nlohmann::json j = nlohmann::json::parse(text_of(dir / "summary.json"));
  return j["metrics"].dump() + text_of(dir / "summary.csv");
}

TEST(Ensemble, SummaryDoesNotDependOnThreads) {
  const fs::path one = fresh_dir("ensemble-threads-1"), two = fresh_dir("ensemble-threads-2");
  ASSERT_EQ(ensemble(one, 3, 1).code, 0);
  ASSERT_EQ(ensemble(two, 3, 2).code, 0);
  EXPECT_EQ(summary_results(one), summary_results(two));
  EXPECT_EQ(nlohmann::json::parse(text_of(one / "summary.json"))["threads"], 1);
  EXPECT_EQ(nlohmann::json::parse(text_of(two / "summary.json"))["threads"], 2);
  fs::remove_all(one);
  fs::remove_all(two);
}

TEST(Ensemble, RerunKeepsFinishedSeedsAndRunsTheRest) {
  const fs::path dir = fresh_dir("ensemble-resume");
  ASSERT_EQ(ensemble(dir, 3).code, 0);
  const auto first = written(dir / "seed-0001/metrics.json"), third = written(dir / "seed-0003/metrics.json");
  const nlohmann::json second = results_of(dir / "seed-0002/metrics.json");
  fs::remove(dir / "seed-0002/metrics.json");  // as a seed killed before its end leaves it
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const Outcome again = ensemble(dir, 4);
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(written(dir / "seed-0001/metrics.json"), first);
  EXPECT_EQ(written(dir / "seed-0003/metrics.json"), third);
  EXPECT_EQ(results_of(dir / "seed-0002/metrics.json"), second);
  EXPECT_TRUE(fs::exists(dir / "seed-0004/metrics.json"));
  const nlohmann::json summary = nlohmann::json::parse(text_of(dir / "summary.json"));
  EXPECT_EQ(summary["seeds_kept"], 2);
  EXPECT_EQ(summary["seeds_run"], 2);
  const std::string seeds = text_of(dir / "seeds.csv");
  EXPECT_NE(seeds.find("1,seed-0001,kept,"), std::string::npos) << seeds;
  EXPECT_NE(seeds.find("2,seed-0002,ran,"), std::string::npos) << seeds;
  // Another setting is another ensemble: refused, the folder as it was.
  const auto summary_written = written(dir / "summary.json");
  const Outcome other =
      run_cli({"ensemble", fixture, "--seeds", "4", "--out", dir.string(), "--set", "material.weibull.m=6"});
  EXPECT_EQ(other.code, 2) << other.output;
  EXPECT_NE(other.output.find("holds the ensemble of another scene or other settings"), std::string::npos)
      << other.output;
  EXPECT_EQ(written(dir / "summary.json"), summary_written);
  fs::remove_all(dir);
}

// A seed made by another revision, or one that did not complete, is run again.
TEST(Ensemble, RerunRunsSeedsOfAnotherRevisionOrIncomplete) {
  const fs::path dir = fresh_dir("ensemble-revision");
  ASSERT_EQ(ensemble(dir, 2).code, 0);
  nlohmann::json one = nlohmann::json::parse(text_of(dir / "seed-0001/metrics.json"));
  const std::string revision = one["revision"];
  one["revision"] = "000000000000";
  std::ofstream(dir / "seed-0001/metrics.json") << one.dump(2) << "\n";
  nlohmann::json two = nlohmann::json::parse(text_of(dir / "seed-0002/metrics.json"));
  two["complete"] = false;
  std::ofstream(dir / "seed-0002/metrics.json") << two.dump(2) << "\n";
  const Outcome again = ensemble(dir, 2);
  ASSERT_EQ(again.code, 0) << again.output;
  const std::string seeds = text_of(dir / "seeds.csv");
  EXPECT_NE(seeds.find("1,seed-0001,ran,"), std::string::npos) << seeds;
  EXPECT_NE(seeds.find("2,seed-0002,ran,"), std::string::npos) << seeds;
  EXPECT_EQ(nlohmann::json::parse(text_of(dir / "seed-0001/metrics.json"))["revision"], revision);
  EXPECT_EQ(nlohmann::json::parse(text_of(dir / "seed-0002/metrics.json"))["complete"], true);
  fs::remove_all(dir);
}

// A seed whose scene differs only in its output (--images) is run again: its folder must
// hold what the command asks.
TEST(Ensemble, RerunWithOtherOutputRunsTheSeedsAgain) {
  const fs::path dir = fresh_dir("ensemble-output");
  ASSERT_EQ(ensemble(dir, 1).code, 0);
  const auto first = written(dir / "seed-0001/metrics.json");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const Outcome again = ensemble(dir, 1, 2, {"--set", "output.image_at=[4e-6]", "--images"});
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(written(dir / "seed-0001/metrics.json"), first);
  EXPECT_TRUE(fs::exists(dir / "seed-0001/images/damage-004.000us.png"));
  fs::remove_all(dir);
}

TEST(Ensemble, StoppedEnsembleLeavesNoSummary) {
  const fs::path dir = fresh_dir("ensemble-stop");
  ASSERT_EQ(ensemble(dir, 1).code, 0);
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  const fs::path log = test_cli::log_path();
  const pid_t pid = test_cli::start_cli(
      {"ensemble", fixture, "--seeds", "500", "--out", dir.string(), "--threads", "1", "--set", weibull}, log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(dir / "seed-0003/metrics.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string output = test_cli::take_text(log);
  ASSERT_EQ(test_cli::exit_code(status), 5) << output;
  EXPECT_NE(output.find("wrote no summary"), std::string::npos) << output;
  for (const char* name : {"summary.json", "summary.csv", "seeds.csv"}) EXPECT_FALSE(fs::exists(dir / name)) << name;
  EXPECT_EQ(nlohmann::json::parse(text_of(dir / "seed-0003/metrics.json"))["complete"], true);
  fs::remove_all(dir);
}

// While an ensemble runs in a folder, a second one into it is refused, the first unharmed.
TEST(Ensemble, SecondEnsembleIntoAFolderInUseIsRefused) {
  const fs::path dir = fresh_dir("ensemble-in-use");
  const fs::path log = test_cli::log_path();
  const pid_t pid = test_cli::start_cli(
      {"ensemble", fixture, "--seeds", "500", "--out", dir.string(), "--threads", "1", "--set", weibull}, log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(dir / "seed-0001/metrics.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const Outcome second = ensemble(dir, 2);
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string first = test_cli::take_text(log);
  EXPECT_EQ(second.code, 2) << second.output;
  EXPECT_NE(second.output.find("is in use by another orthopd ensemble"), std::string::npos) << second.output;
  EXPECT_EQ(test_cli::exit_code(status), 5) << first;  // stopped by the test, not by the second
  fs::remove_all(dir);
}

TEST(Ensemble, RefusesASceneWithoutWeibullNamingTheFileAndKey) {
  const fs::path dir = fresh_dir("ensemble-refused");
  const Outcome r = run_cli({"ensemble", fixture, "--seeds", "2", "--out", dir.string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(fixture + ": orthopd ensemble runs the seeds of a Weibull scene"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("material.weibull.m > 0"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Ensemble, RefusesBadSeedOptions) {
  const fs::path dir = fresh_dir("ensemble-seeds");
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"--seeds", "0"}, "--seeds 0 is out of range: must be >= 1"},
      {{"--seeds", "-3"}, "--seeds -3 is out of range: must be >= 1"},
      {{"--seeds", "2", "--first-seed", "-1"}, "--first-seed -1 is out of range: must be >= 0"},
      {{"--seeds", "2", "--first-seed", "9223372036854775807"}, "the last seed must be <= 9223372036854775807"},
      {{"--seeds", "2", "--set", "material.weibull.seed=4"}, "orthopd ensemble sets material.weibull.seed"},
  };
  for (const auto& [args, message] : cases) {
    std::vector<std::string> cl = {"ensemble", fixture, "--out", dir.string(), "--set", weibull};
    cl.insert(cl.end(), args.begin(), args.end());
    const Outcome r = run_cli(cl);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Ensemble, RefusesAFolderOfOtherFilesOrARunFolder) {
  const fs::path dir = fresh_dir("ensemble-foreign");
  fs::create_directories(dir);
  std::ofstream(dir / "thesis.tex") << "mine\n";
  const Outcome r = ensemble(dir, 1);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("is not an OrthoPD ensemble folder"), std::string::npos) << r.output;
  EXPECT_EQ(text_of(dir / "thesis.tex"), "mine\n");
  fs::remove_all(dir);
  ASSERT_EQ(run_cli({"run", fixture, "--out", dir.string()}).code, 0);
  EXPECT_EQ(ensemble(dir, 1).code, 2);
  fs::remove_all(dir);
}

// On a terminal (util-linux's script) a line per finished seed with its elapsed time and
// ETA; in a file none, as a run's progress line.
TEST(Ensemble, ProgressLinesOnATerminalOnly) {
  const fs::path dir = fresh_dir("ensemble-progress");
  ASSERT_EQ(ensemble(dir, 1).code, 0);
  const fs::path log = test_cli::log_path();
  const std::string command = "script -qfec \"" + std::string(ORTHOPD_CLI) + " ensemble " + fixture +
                              " --seeds 2 --set " + weibull + " --out " + dir.string() + " > /dev/null\" /dev/null > " +
                              log.string();
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string terminal = test_cli::take_text(log);
  EXPECT_NE(terminal.find("seed 1/2 seed-0001: kept"), std::string::npos) << terminal;
  EXPECT_NE(terminal.find("seed 2/2 seed-0002: ran in"), std::string::npos) << terminal;
  EXPECT_NE(terminal.find("| ETA"), std::string::npos) << terminal;
  fs::remove(dir / "seed-0002/metrics.json");
  const Outcome file = ensemble(dir, 2);
  ASSERT_EQ(file.code, 0) << file.output;
  EXPECT_EQ(file.output.find("seed 2/2"), std::string::npos) << file.output;
  fs::remove_all(dir);
}
