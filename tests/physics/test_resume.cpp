// Checkpoints and resume: a run killed (SIGKILL) at random moments and resumed each time,
// or stopped by SIGTERM and resumed, ends with the same fields.h5 datasets, series.csv and
// metrics.json as a run that was never interrupted, to the last bit. Timing and memory
// fields (wall_s, loop_s, bond_updates_per_s, phases_s, peak_resident_bytes) are the only
// ones left out: they measure the machine, not the physics.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "orthopd/output/checkpoint.hpp"
#include "orthopd/output/hdf5_file.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/bitwise.hpp"
#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"

namespace fs = std::filesystem;
using namespace orthopd;
using test_files::fresh_dir;

namespace {

const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";

// The fixture with every field, snapshots every 0.5 us, two images and a checkpoint every
// 5 steps (1e-7 s at dt = 2e-8 s): 200 steps, 9 snapshots, 40 checkpoints.
std::vector<std::string> run_args(const fs::path& dir) {
  return {"run",
          fixture,
          "--out",
          dir.string(),
          "--threads",
          "2",
          "--set",
          "output.fields=[\"displacement\",\"damage\",\"velocity\"]",
          "--set",
          "output.snapshot_interval=5e-7",
          "--set",
          "output.image_at=[1e-6,3e-6]",
          "--checkpoint-interval",
          "1e-7"};
}
std::vector<std::string> resume_args(const fs::path& dir) {
  return {"run", "--resume", dir.string(), "--threads", "2"};
}

pid_t start(const std::vector<std::string>& args) { return test_cli::start_cli(args, "/dev/null"); }

// Exit code, or -signal when killed.
int finish(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

int run_to_end(const std::vector<std::string>& args) { return finish(start(args)); }

// Modification time of a file (0 when absent): checkpoint.bin changes with every checkpoint.
std::int64_t mtime_ns(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return 0;
  return std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

// Waits until the run has written `checkpoints` new checkpoints, then `seconds` more, and
// kills it (SIGKILL); returns its exit code as finish() does (0 when it ended first).
int kill_after(pid_t pid, const fs::path& checkpoint, int checkpoints, double seconds) {
  std::int64_t last = mtime_ns(checkpoint);
  int status = 0;
  for (int seen = 0; seen < checkpoints;) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const std::int64_t now = mtime_ns(checkpoint);
    if (now != 0 && now != last) {
      ++seen;
      last = now;
    }
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  ::kill(pid, SIGKILL);
  return finish(pid);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// metrics.json without the wall-clock fields.
nlohmann::json physics_metrics(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  for (const char* k : {"wall_s", "loop_s", "bond_updates_per_s", "phases_s", "peak_resident_bytes"}) {
    EXPECT_TRUE(j.contains(k)) << k;
    j.erase(k);
  }
  return j;
}

// Every dataset and attribute of fields.h5 that the run writes, bit for bit (doubles compared
// by their bytes: the series' energies are NaN between energy samples, which == would fail).
void expect_same_field_files(const fs::path& a, const fs::path& b) {
  const Hdf5File x(a.string(), Hdf5File::Mode::read), y(b.string(), Hdf5File::Mode::read);
  for (const char* attr : {"status", "error", "scene_hash", "scene_toml", "revision"})
    EXPECT_EQ(x.attribute_string("/", attr), y.attribute_string("/", attr)) << attr;
  for (const char* attr : {"complete", "snapshots", "points"})
    EXPECT_EQ(x.attribute_integer("/", attr), y.attribute_integer("/", attr)) << attr;
  EXPECT_EQ(physics_metrics(x.attribute_string("/", "metrics_json")),
            physics_metrics(y.attribute_string("/", "metrics_json")));
  for (const char* d : {"/points/xy", "/snapshot_times"})
    EXPECT_TRUE(test_support::same_bits(x.read_doubles(d), y.read_doubles(d))) << d;
  for (const char* d : {"/points/ix", "/points/iy", "/points/vertex", "/snapshot_steps"})
    EXPECT_EQ(x.read_integers(d), y.read_integers(d)) << d;
  ASSERT_EQ(x.children("/series"), y.children("/series"));
  for (const std::string& c : x.children("/series")) {
    const std::string d = "/series/" + c;
    EXPECT_TRUE(test_support::same_bits(x.read_doubles(d), y.read_doubles(d))) << d;
  }
  ASSERT_EQ(x.children("/snapshots"), y.children("/snapshots"));
  ASSERT_FALSE(x.children("/snapshots").empty());
  for (const std::string& g : x.children("/snapshots")) {
    const std::string group = "/snapshots/" + g;
    EXPECT_EQ(x.attribute_double(group, "time"), y.attribute_double(group, "time")) << group;
    EXPECT_EQ(x.attribute_integer(group, "step"), y.attribute_integer(group, "step")) << group;
    ASSERT_EQ(x.children(group), y.children(group)) << group;
    for (const std::string& field : x.children(group)) {
      const std::string d = group + "/" + field;
      EXPECT_TRUE(test_support::same_bits(x.read_doubles(d), y.read_doubles(d))) << d;
    }
  }
}

void expect_same_run_folders(const fs::path& reference, const fs::path& resumed) {
  EXPECT_EQ(physics_metrics(read_text(reference / "metrics.json")),
            physics_metrics(read_text(resumed / "metrics.json")));
  EXPECT_EQ(read_text(reference / "series.csv"), read_text(resumed / "series.csv"));
  EXPECT_EQ(read_text(reference / "scene.toml"), read_text(resumed / "scene.toml"));
  for (const char* image : {"images/damage-001.000us.png", "images/damage-003.000us.png"})
    EXPECT_EQ(read_text(reference / image), read_text(resumed / image)) << image;
  expect_same_field_files(reference / "fields.h5", resumed / "fields.h5");
  for (const char* left :
       {checkpoint_file_name, "checkpoint.bin.part", "fields.h5.previous", "series.csv.part", "metrics.json.part"})
    EXPECT_FALSE(fs::exists(resumed / left)) << left;
}

bool complete(const fs::path& dir) {
  return fs::exists(dir / "metrics.json") && nlohmann::json::parse(read_text(dir / "metrics.json"))["complete"] == true;
}

}  // namespace

TEST(Resume, KilledAtRandomMomentsAndResumedGivesTheUninterruptedRunBitForBit) {
  const fs::path reference = fresh_dir("resume-reference"), dir = fresh_dir("resume-killed");
  ASSERT_EQ(run_to_end(run_args(reference)), 0);
  ASSERT_TRUE(complete(reference));
  for (const char* image : {"images/damage-001.000us.png", "images/damage-003.000us.png"})
    ASSERT_TRUE(fs::exists(reference / image)) << image;

  // Kill moments: after a random number (1 to 5) of new checkpoints of the 40 a run writes,
  // then a random 0 to 2 ms more, so that kills land anywhere in a step, a snapshot, an
  // image or a checkpoint write, and five kills still leave most of the run to resume,
  // whatever the speed of the machine. The seed is printed on failure.
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> checkpoints(1, 5);
  std::uniform_real_distribution<double> delay(0.0, 0.002);
  int resumed_from_checkpoint = 0, killed = 0;
  for (int attempt = 0; attempt < 5 && !complete(dir); ++attempt) {
    const bool resume = fs::exists(dir / checkpoint_file_name);
    const pid_t pid = start(resume ? resume_args(dir) : run_args(dir));
    const int code = kill_after(pid, dir / checkpoint_file_name, checkpoints(rng), delay(rng));
    resumed_from_checkpoint += resume;
    killed += code == -SIGKILL;
    ASSERT_TRUE(code == -SIGKILL || code == 0) << "attempt " << attempt << ": exit " << code;
    // A kill that lands after metrics.json, the last file, was renamed into place meets a
    // finished run: its folder is complete, and compared below like any other. Before that
    // rename nothing may look complete; expect_same_run_folders checks every file.
  }
  while (!complete(dir)) {
    const bool resume = fs::exists(dir / checkpoint_file_name);
    resumed_from_checkpoint += resume;
    ASSERT_EQ(run_to_end(resume ? resume_args(dir) : run_args(dir)), 0);
  }
  EXPECT_GE(killed, 3) << "the runs ended before most kills: the test did not interrupt them";
  EXPECT_GE(resumed_from_checkpoint, 3) << "too few resumes from a checkpoint to test them";
  expect_same_run_folders(reference, dir);
  fs::remove_all(reference);
  fs::remove_all(dir);
}

namespace {

// A run stopped by `signal` soon after it starts: exit 5, a checkpoint, metrics.json and
// fields.h5 marked partial with the signal's name; resumed, it is the uninterrupted run.
void expect_stop_and_resume(int signal, const std::string& name) {
  const fs::path reference = fresh_dir(name + "-reference"), dir = fresh_dir(name);
  ASSERT_EQ(run_to_end(run_args(reference)), 0);
  const pid_t pid = start(run_args(dir));
  // derived.json is written just before the time loop: the stop comes within its first steps.
  while (!fs::exists(dir / "derived.json")) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(pid, signal);
  ASSERT_EQ(finish(pid), exit_stopped);
  ASSERT_TRUE(fs::exists(dir / checkpoint_file_name));
  const nlohmann::json m = nlohmann::json::parse(read_text(dir / "metrics.json"));
  EXPECT_EQ(m["complete"], false);
  EXPECT_EQ(m["status"], "partial");
  EXPECT_NE(m["error"].get<std::string>().find("stopped by " + std::string(signal_name(signal)) + " at step"),
            std::string::npos)
      << m["error"];
  EXPECT_LT(m["steps"].get<int>(), 200);
  {
    const Hdf5File h5((dir / "fields.h5").string(), Hdf5File::Mode::read);
    EXPECT_EQ(h5.attribute_integer("/", "complete"), 0);
    EXPECT_EQ(h5.attribute_string("/", "status"), "partial");
  }
  const test_cli::Outcome resumed = test_cli::run_cli(resume_args(dir));
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  // The resumed run says where it continues from.
  const std::string from = "resuming from " + (dir / checkpoint_file_name).string() + " after step " +
                           std::to_string(m["steps"].get<int>()) + " of 200";
  EXPECT_NE(resumed.output.find(from), std::string::npos) << resumed.output;
  expect_same_run_folders(reference, dir);
  fs::remove_all(reference);
  fs::remove_all(dir);
}

}  // namespace

TEST(Resume, SigtermStopsWithACheckpointAndPartialMetricsAndResumesBitForBit) {
  expect_stop_and_resume(SIGTERM, "sigterm");
}

// A closed terminal or a dropped ssh session sends SIGHUP: the run is kept as for SIGTERM.
TEST(Resume, SighupStopsWithACheckpointAndPartialMetricsAndResumesBitForBit) {
  expect_stop_and_resume(SIGHUP, "sighup");
}

namespace {

// A run folder stopped at its first step (the stop flag is up from the start), through the
// library: its checkpoint is what the refusals below are tested on.
fs::path stopped_run(const std::string& name) {
  const fs::path dir = fresh_dir(name);
  Model m = build_model(load_scene(fixture, {{"output.fields", "[\"damage\"]"}, {"output.snapshot_at", "[0.0]"}}));
  static const volatile std::sig_atomic_t stop = SIGINT;
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.log = false;
  opt.stop = &stop;
  EXPECT_THROW(run_model(m, opt), Stopped);
  return dir;
}

int cli(const std::string& args, std::string* output = nullptr) {
  const test_cli::Outcome r = test_cli::run_cli(args);
  if (output) *output = r.output;
  return r.code;
}

}  // namespace

TEST(Resume, StoppedRunWritesACheckpointNamingHowToResume) {
  const fs::path dir = stopped_run("stopped");
  const nlohmann::json m = nlohmann::json::parse(read_text(dir / "metrics.json"));
  EXPECT_EQ(m["steps"], 1);
  EXPECT_NE(m["error"].get<std::string>().find("stopped by SIGINT at step 1"), std::string::npos) << m["error"];
  EXPECT_NE(m["error"].get<std::string>().find("--resume " + dir.string()), std::string::npos) << m["error"];
  EXPECT_TRUE(fs::exists(dir / "series.csv"));  // a stopped run keeps its series, like a failed one
  fs::remove_all(dir);
}

TEST(Resume, RefusesAChangedScene) {
  const fs::path dir = stopped_run("changed-scene");
  std::string toml = read_text(dir / "scene.toml");
  const std::string before = toml;
  const std::size_t at = toml.find("velocity = 20.0");
  ASSERT_NE(at, std::string::npos) << toml;
  toml.replace(at, 15, "velocity = 21.0");
  std::ofstream(dir / "scene.toml") << toml;
  std::string out;
  EXPECT_EQ(cli("run --resume " + dir.string(), &out), exit_bad_input);
  EXPECT_NE(out.find("scene hash"), std::string::npos) << out;
  EXPECT_NE(out.find("checkpoint.bin"), std::string::npos) << out;

  // The [output] table is not in the hash, but a resumed field file must go on as it began.
  toml = before;
  toml.replace(toml.find("image_scale"), 0, "snapshot_interval = 1e-6\n");
  std::ofstream(dir / "scene.toml") << toml;
  EXPECT_EQ(cli("run --resume " + dir.string(), &out), exit_bad_input);
  EXPECT_NE(out.find("another [output] table"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(Resume, RefusesADamagedCheckpoint) {
  const fs::path dir = stopped_run("damaged");
  const std::string good = read_text(dir / checkpoint_file_name);
  std::string bad = good;
  bad[bad.size() / 2] ^= 0x10;
  std::ofstream(dir / checkpoint_file_name, std::ios::binary) << bad;
  std::string out;
  EXPECT_EQ(cli("run --resume " + dir.string(), &out), exit_io);
  EXPECT_NE(out.find("CRC-32 does not match"), std::string::npos) << out;
  std::ofstream(dir / checkpoint_file_name, std::ios::binary) << good.substr(0, good.size() / 3);
  EXPECT_EQ(cli("run --resume " + dir.string(), &out), exit_io);
  EXPECT_NE(out.find("is damaged"), std::string::npos) << out;
  std::ofstream(dir / checkpoint_file_name, std::ios::binary) << "not a checkpoint";
  EXPECT_EQ(cli("run --resume " + dir.string(), &out), exit_bad_input);
  EXPECT_NE(out.find("is not an OrthoPD checkpoint"), std::string::npos) << out;
  fs::remove_all(dir);
}

namespace {

// A stopped run's checkpoint changed by `edit` with its CRC-32 made anew, so that only
// what the edit changed can refuse it; returns what resuming it prints, and its exit code.
int resume_edited(const std::string& name, const std::function<void(std::string&)>& edit, std::string& out) {
  const fs::path dir = stopped_run(name);
  std::string text = read_text(dir / checkpoint_file_name);
  edit(text);
  const std::size_t body = text.size() - sizeof(std::uint32_t);
  const auto crc = static_cast<std::uint32_t>(crc32_z(0, reinterpret_cast<const Bytef*>(text.data()), body));
  std::memcpy(text.data() + body, &crc, sizeof crc);
  std::ofstream(dir / checkpoint_file_name, std::ios::binary) << text;
  const int code = cli("run --resume " + dir.string(), &out);
  fs::remove_all(dir);
  return code;
}

}  // namespace

// A checkpoint of the earlier format (version 1: the sections as raw bytes, in the order of
// a struct) is refused by its version, whatever its content, with both versions named.
TEST(Resume, RefusesACheckpointOfAnEarlierFormat) {
  std::string out;
  const int code = resume_edited(
      "format-1",
      [](std::string& text) {
        const std::uint32_t one = 1;
        std::memcpy(text.data() + std::string("ORTHOPD-CHECKPOINT\n").size(), &one, sizeof one);
      },
      out);
  EXPECT_EQ(code, exit_bad_input);
  EXPECT_NE(out.find("has format version 1, this OrthoPD reads version 2: start the run again"), std::string::npos)
      << out;
}

// A field out of its place (here the integrator's grip power renamed) is found, not read as
// another.
TEST(Resume, RefusesACheckpointWhoseFieldsAreOutOfPlace) {
  std::string out;
  const int code = resume_edited(
      "renamed-field",
      [](std::string& text) {
        const std::size_t at = text.find(std::string("\x0agrip_power", 11));
        ASSERT_NE(at, std::string::npos);
        text[at + 1] = 'G';
      },
      out);
  EXPECT_EQ(code, exit_io);
  EXPECT_NE(out.find("has the field 'Grip_power' (real) where 'grip_power' (real) belongs"), std::string::npos) << out;
}

TEST(Resume, RefusesWhatItCannotResume) {
  std::string out;
  const fs::path none = fresh_dir("resume-none");
  EXPECT_EQ(cli("run --resume " + none.string(), &out), exit_bad_input);
  EXPECT_NE(out.find("no such folder"), std::string::npos) << out;

  const fs::path dir = stopped_run("resume-flags");
  EXPECT_EQ(cli("run --resume " + dir.string() + " --set time.end=1e-6", &out), exit_bad_input);
  EXPECT_NE(out.find("excludes"), std::string::npos) << out;
  EXPECT_EQ(cli("run " + fixture + " --resume " + dir.string(), &out), exit_bad_input);
  EXPECT_EQ(cli("run", &out), exit_bad_input);
  EXPECT_NE(out.find("--resume"), std::string::npos) << out;

  // Resumed to its end, the checkpoint goes: a complete run has nothing to resume.
  ASSERT_EQ(cli("run --resume " + dir.string(), &out), exit_ok) << out;
  EXPECT_FALSE(fs::exists(dir / checkpoint_file_name));
  EXPECT_EQ(cli("run --resume " + dir.string(), &out), exit_bad_input);
  EXPECT_NE(out.find("its run is complete"), std::string::npos) << out;

  // A run folder without a checkpoint.
  fs::remove(dir / "metrics.json");
  EXPECT_EQ(cli("run --resume " + dir.string(), &out), exit_bad_input);
  EXPECT_NE(out.find("has no checkpoint.bin"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(Resume, CheckpointIntervalIsChecked) {
  std::string out;
  const fs::path dir = fresh_dir("interval");
  EXPECT_EQ(cli("run " + fixture + " --out " + dir.string() + " --checkpoint-interval 1e-9", &out), exit_bad_input);
  EXPECT_NE(out.find("output.checkpoint_interval"), std::string::npos) << out;
  EXPECT_NE(out.find("time.dt"), std::string::npos) << out;
  EXPECT_EQ(cli("run " + fixture + " --out " + dir.string() + " --checkpoint-interval 1", &out), exit_bad_input);
  EXPECT_NE(out.find("(time.end)"), std::string::npos) << out;
  EXPECT_EQ(cli("run " + fixture + " --out " + dir.string() + " --checkpoint-interval -1", &out), exit_bad_input);
  fs::remove_all(dir);
}
