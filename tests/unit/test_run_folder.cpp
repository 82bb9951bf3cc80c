// The run folder (run_folder.hpp): a run writes only inside its folder, whatever the
// scene's name, the --out given or the links planted in the folder, and a folder never
// holds files of two runs, even after a kill or a full disk. Every case checks that nothing
// outside the folder changed, file by file.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>

#include "orthopd/support/errors.hpp"
#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"

namespace fs = std::filesystem;
using test_cli::Outcome;
using test_cli::run_cli;
using test_files::fresh_dir;

namespace {

const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Every entry under root (links as links, not followed) with its content: two snapshots are
// equal when nothing under root was written, removed or added.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> tree;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path rel = fs::relative(it->path(), root);
    if (it->is_symlink()) tree[rel.string()] = "link to " + fs::read_symlink(it->path()).string();
    else if (it->is_regular_file()) tree[rel.string()] = read_text(it->path());
    else tree[rel.string()] = "folder";
  }
  return tree;
}

// A sandbox: the working folder of the runs, and beside it a folder of someone's files
// (a scene.toml with comments, results, an image) that no run may touch.
struct Sandbox {
  fs::path root, work, outside;
  explicit Sandbox(const std::string& name)
      : root(fresh_dir(name)), work(root / "work" / "deep"), outside(root / "outside") {
    fs::create_directories(work);
    write_text(outside / "scene.toml", "# my own scene, with comments\nname = \"mine\"\n");
    write_text(outside / "metrics.json", "{\"mine\": true}\n");
    write_text(outside / "series.csv", "t,mine\n");
    write_text(outside / "images" / "damage-1.00us.png", "not a png");
    write_text(outside / "victim", "precious\n");
  }
  ~Sandbox() { fs::remove_all(root); }

  // orthopd with these arguments, from the working folder.
  Outcome cli(const std::vector<std::string>& args) const {
    const fs::path here = fs::current_path();
    fs::current_path(work);
    const Outcome r = run_cli(args);
    fs::current_path(here);
    return r;
  }
};

std::vector<std::string> run_args(std::vector<std::string> extra) {
  std::vector<std::string> args{"run", fixture, "--threads", "2", "--no-fields"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

}  // namespace

TEST(RunFolder, SceneNamesThatArePathsOrControlCharactersAreRefused) {
  const Sandbox box("names");
  const auto before = snapshot(box.root);
  const std::string too_long(101, 'a');
  for (const std::string name : {"../../outside/x", "..", ".", "/tmp/orthopd-absolute", "a/b", ".hidden", "x\ny",
                                 "tab\there", too_long.c_str(), "\"a\\u0000b\""}) {
    const Outcome r = box.cli(run_args({"--set", "name=" + name}));
    EXPECT_EQ(r.code, orthopd::exit_bad_input) << name << "\n" << r.output;
    EXPECT_NE(r.output.find("a scene name is 1 to 100 letters, digits"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << "one line, the name escaped: " << r.output;
  }
  EXPECT_EQ(snapshot(box.root), before);
  EXPECT_FALSE(fs::exists("/tmp/orthopd-absolute"));
  // A plain name is a folder under runs/.
  const Outcome ok = box.cli(run_args({"--set", "name=plain-name_1.2"}));
  ASSERT_EQ(ok.code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(box.work / "runs" / "plain-name_1.2" / "metrics.json"));
}

TEST(RunFolder, OutMustNameAFolderOfItsOwn) {
  const Sandbox box("out");
  const auto outside = snapshot(box.outside);
  const Outcome empty = box.cli(run_args({"--out", ""}));
  EXPECT_EQ(empty.code, orthopd::exit_bad_input) << empty.output;
  EXPECT_NE(empty.output.find("--out \"\" is out of range"), std::string::npos) << empty.output;
  EXPECT_FALSE(fs::exists(box.work / "runs"));  // no quiet fall back to runs/<name>
  for (const std::string root : {"/", "//", "/.."}) {
    const Outcome r = box.cli(run_args({"--out", root}));
    EXPECT_EQ(r.code, orthopd::exit_bad_input) << r.output;
    EXPECT_NE(r.output.find("is the file system's root"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists("/scene.toml"));
  // A folder of someone else's files is refused, its files untouched.
  const Outcome theirs = box.cli(run_args({"--out", box.outside.string()}));
  EXPECT_EQ(theirs.code, orthopd::exit_bad_input) << theirs.output;
  EXPECT_NE(theirs.output.find("is not an OrthoPD run folder"), std::string::npos) << theirs.output;
  EXPECT_EQ(snapshot(box.outside), outside);
  const Outcome file = box.cli(run_args({"--out", (box.outside / "victim").string()}));
  EXPECT_EQ(file.code, orthopd::exit_bad_input) << file.output;
  EXPECT_EQ(snapshot(box.outside), outside);
  // An empty folder is taken, and claimed: a second run may replace the first.
  fs::create_directories(box.root / "empty");
  ASSERT_EQ(box.cli(run_args({"--out", (box.root / "empty").string()})).code, 0);
  EXPECT_TRUE(fs::is_regular_file(box.root / "empty" / ".orthopd-run"));
  EXPECT_EQ(box.cli(run_args({"--out", (box.root / "empty").string()})).code, 0);
}

TEST(RunFolder, LinksPlantedInTheFolderAreReplacedNeverFollowed) {
  const Sandbox box("links");
  const fs::path run = box.work / "run";
  ASSERT_EQ(box.cli(run_args({"--out", run.string()})).code, 0);
  // Every name a run writes, removes or creates, as a link out of the folder.
  const fs::path victim = box.outside / "victim";
  for (const char* name : {"scene.toml", "metrics.json", "series.csv", "derived.json", "fields.h5", "fields.xmf",
                           "checkpoint.bin", "scene.toml.part", "metrics.json.part", "series.csv.part",
                           "derived.json.part", "checkpoint.bin.part", "fields.xmf.part", ".orthopd-write-test"}) {
    fs::remove(run / name);
    fs::create_symlink(victim, run / name);
  }
  fs::create_symlink(box.outside / "images", run / "images");
  const auto before = snapshot(box.outside);
  const Outcome r =
      box.cli({"run", fixture, "--out", run.string(), "--threads", "2", "--set", "output.fields=[\"damage\"]", "--set",
               "output.snapshot_at=[0.0,2e-6]", "--set", "output.image_at=[1e-6]", "--checkpoint-interval", "1e-6"});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(snapshot(box.outside), before);
  EXPECT_FALSE(fs::is_symlink(run / "images"));
  EXPECT_TRUE(fs::exists(run / "images" / "damage-001.000us.png"));
  EXPECT_FALSE(fs::is_symlink(run / "metrics.json"));
}

TEST(RunFolder, ALinkNamedImagesInAResumedRunsFolderIsReplacedNeverFollowed) {
  const Sandbox box("resume-links");
  const fs::path run = box.work / "run";
  // Twice dt_crit with bonds that cannot break: the energy detector stops the run after
  // its first checkpoints, and the folder it leaves resumes (to the same blow-up, once the
  // resumed run's outputs are open).
  std::vector<std::string> args = run_args({"--out", run.string(), "--checkpoint-interval", "3.8e-7"});
  for (const char* set : {"time.dt=3.8e-7", "metrics.interval=3.8e-7", "time.allow_unstable_dt=true",
                          "material.s0=1000", "metrics.damage_at=[]", "output.image_at=[1e-6]"})
    args.insert(args.end(), {"--set", set});
  ASSERT_EQ(box.cli(args).code, orthopd::exit_numerical);
  ASSERT_TRUE(fs::exists(run / "checkpoint.bin"));
  fs::remove_all(run / "images");
  fs::create_symlink(box.outside / "images", run / "images");
  const auto before = snapshot(box.outside);
  const Outcome r = box.cli({"run", "--resume", run.string(), "--threads", "2"});
  EXPECT_EQ(r.code, orthopd::exit_numerical) << r.output;
  EXPECT_EQ(snapshot(box.outside), before);
  EXPECT_TRUE(fs::is_directory(fs::symlink_status(run / "images")));
}

namespace {

// The folder holds only what a run of the fixture at `velocity` wrote: its scene.toml says
// so, and no complete result of an earlier run is left beside it.
void expect_only_the_new_run(const fs::path& run, const std::string& velocity) {
  EXPECT_NE(read_text(run / "scene.toml").find("velocity = " + velocity), std::string::npos);
  EXPECT_FALSE(fs::exists(run / "series.csv"));
  EXPECT_FALSE(fs::exists(run / "metrics.json"));
  EXPECT_FALSE(fs::exists(run / "images"));
  for (const fs::directory_entry& e : fs::directory_iterator(run)) {
    const std::string name = e.path().filename().string();
    const bool ours = name == ".orthopd-run" || name == "scene.toml" || name == "derived.json" ||
                      name.ends_with(".part");
    EXPECT_TRUE(ours) << name << " in a folder whose new run did not finish";
  }
}

}  // namespace

TEST(RunFolder, ARerunKilledMidwayLeavesOnlyTheNewRunsFiles) {
  const Sandbox box("rerun-kill");
  const fs::path run = box.work / "run";
  ASSERT_EQ(box.cli(run_args({"--out", run.string(), "--set", "output.image_at=[1e-6,3e-6]"})).code, 0);
  ASSERT_TRUE(fs::exists(run / "series.csv"));
  // The rerun is long (200 x the steps) and killed once its time loop runs: its series is
  // open (the earlier run left derived.json, but no series.csv.part).
  const fs::path log = box.root / "rerun.log";
  const pid_t pid = test_cli::start_cli(
      run_args({"--out", run.string(), "--set", "loading.velocity=7", "--set", "time.end=8e-4", "--no-images"}), log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(run / "series.csv.part") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the rerun ended before it was killed";
  expect_only_the_new_run(run, "7.0");
}

TEST(RunFolder, ARerunOnAFullDiskLeavesOnlyTheNewRunsFiles) {
  const Sandbox box("rerun-full");
  const fs::path run = box.work / "run";
  ASSERT_EQ(box.cli(run_args({"--out", run.string(), "--set", "output.image_at=[1e-6,3e-6]"})).code, 0);
  // A file size limit fails the rerun's first large write (series.csv) as a full disk would.
  const Outcome r = run_cli(run_args({"--out", run.string(), "--set", "loading.velocity=7", "--no-images"}), [] {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{1000, 1000};
    ::setrlimit(RLIMIT_FSIZE, &limit);
  });
  ASSERT_EQ(r.code, orthopd::exit_io) << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  expect_only_the_new_run(run, "7.0");
}
