// Output integrity: a full disk, a file size limit or a read-only output folder give exit
// code 4 (I/O) and a message naming the file and the reason, and leave no file that looks
// complete (no metrics.json, the series only as series.csv.part, fields.h5 with complete = 0).
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

#include "orthopd/output/hdf5_file.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"

namespace fs = std::filesystem;
using test_cli::Outcome;
using test_cli::run_cli;
using test_files::fresh_dir;

namespace {

const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";

// Runs the CLI on the fixture with a snapshot of every field every 0.1 us (41 snapshots,
// about 1.6 MB of fields.h5), optionally under a file size limit (bytes; SIGXFSZ ignored, so
// a write past it fails with EFBIG as on a full disk).
Outcome run_into(const fs::path& out, long file_size_limit = 0) {
  return run_cli({"run", fixture, "--out", out.string(), "--threads", "2", "--set",
                  "output.fields=[\"displacement\",\"damage\",\"velocity\"]", "--set", "output.snapshot_interval=1e-7"},
                 [file_size_limit] {
                   if (file_size_limit > 0) {
                     std::signal(SIGXFSZ, SIG_IGN);
                     const rlimit limit{rlim_t(file_size_limit), rlim_t(file_size_limit)};
                     ::setrlimit(RLIMIT_FSIZE, &limit);
                   }
                 });
}

bool mount_tmpfs(const fs::path& dir, const std::string& options) {
  fs::create_directories(dir);
  return std::system(("mount -t tmpfs -o " + options + " tmpfs " + dir.string() + " 2>/dev/null").c_str()) == 0;
}

void unmount(const fs::path& dir) {
  std::system(("umount " + dir.string() + " 2>/dev/null").c_str());
  fs::remove_all(dir);
}

// Nothing in dir looks like the result of a complete run.
void expect_nothing_complete(const fs::path& dir) {
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
  EXPECT_FALSE(fs::exists(dir / "series.csv"));
  if (fs::exists(dir / "fields.h5") && fs::file_size(dir / "fields.h5") > 0) {
    try {
      const orthopd::Hdf5File h5((dir / "fields.h5").string(), orthopd::Hdf5File::Mode::read);
      EXPECT_EQ(h5.attribute_integer("/", "complete"), 0);
    } catch (const orthopd::IoError&) {
      // unreadable: it cannot be taken for a complete file either
    }
  }
}

// The run's error is one line, "orthopd: I/O error: cannot <operation> '<dir>/fields.h5':
// <reason>", the system's reason and nothing of HDF5's error stack (no HDF5-DIAG report, no
// errno number, buffer address or byte counts).
void expect_one_line_naming_fields_h5(const std::string& output, const fs::path& dir, const std::string& reason) {
  std::istringstream lines(output);
  std::vector<std::string> errors;
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("orthopd:", 0) == 0 || line.find("fields.h5") != std::string::npos) errors.push_back(line);
  ASSERT_EQ(errors.size(), 1u) << output;
  const std::string& e = errors[0];
  EXPECT_EQ(e.rfind("orthopd: I/O error: cannot ", 0), 0u) << e;
  EXPECT_NE(e.find(" '" + (dir / "fields.h5").string() + "': "), std::string::npos) << e;
  ASSERT_GE(e.size(), reason.size());
  EXPECT_EQ(e.substr(e.size() - reason.size()), reason) << e;
  for (const char* raw : {"HDF5-DIAG", "errno", "bytes actually written", "0x"})
    EXPECT_EQ(output.find(raw), std::string::npos) << raw << " in:\n" << output;
}

}  // namespace

TEST(OutputIntegrity, FileSizeLimitIsReportedInOneLineWithTheSystemsReason) {
  const fs::path dir = fresh_dir("fsize-line");
  const Outcome r = run_into(dir, 256 * 1024);
  EXPECT_EQ(r.code, orthopd::exit_io) << r.output;
  expect_one_line_naming_fields_h5(r.output, dir, "File too large");
  fs::remove_all(dir);
}

TEST(OutputIntegrity, FullDiskIsReportedInOneLineWithTheSystemsReason) {
  const fs::path dir = fresh_dir("full-disk-line");
  // 48 kB holds the small files (a 4 kB page each) but not fields.h5's positions and first
  // snapshot (about 53 kB), so fields.h5 is the file that meets the full disk.
  if (!mount_tmpfs(dir, "size=48k")) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  const Outcome r = run_into(dir / "run");
  EXPECT_EQ(r.code, orthopd::exit_io) << r.output;
  expect_one_line_naming_fields_h5(r.output, dir / "run", "No space left on device");
  unmount(dir);
}

TEST(OutputIntegrity, FileSizeLimitGivesAnIoErrorAndNothingThatLooksComplete) {
  const fs::path dir = fresh_dir("fsize");
  const Outcome r = run_into(dir, 256 * 1024);
  EXPECT_EQ(r.code, orthopd::exit_io) << r.output;
  EXPECT_NE(r.output.find("I/O error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fields.h5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "scene.toml"));  // small files before it are complete
  expect_nothing_complete(dir);
  fs::remove_all(dir);
}

TEST(OutputIntegrity, FullDiskGivesAnIoErrorAndNothingThatLooksComplete) {
  const fs::path dir = fresh_dir("full-disk");
  if (!mount_tmpfs(dir, "size=256k")) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  const Outcome r = run_into(dir / "run");
  EXPECT_EQ(r.code, orthopd::exit_io) << r.output;
  EXPECT_NE(r.output.find("I/O error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  expect_nothing_complete(dir / "run");
  unmount(dir);
}

TEST(OutputIntegrity, ReadOnlyOutputFolderGivesAnIoErrorBeforeTheRun) {
  const fs::path dir = fresh_dir("read-only");
  bool mounted = false;
  if (::geteuid() == 0) {
    // Root writes into a folder of any mode: a read-only file system it is.
    mounted = mount_tmpfs(dir, "size=64k") &&
              std::system(("mount -o remount,ro " + dir.string() + " 2>/dev/null").c_str()) == 0;
    if (!mounted) {
      unmount(dir);
      GTEST_SKIP() << "root cannot mount a read-only tmpfs here";
    }
  } else {
    fs::create_directories(dir);
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  }
  const Outcome r = run_into(dir);
  EXPECT_EQ(r.code, orthopd::exit_io) << r.output;
  EXPECT_NE(r.output.find("cannot write into output folder '" + dir.string() + "'"), std::string::npos) << r.output;
  EXPECT_TRUE(r.output.find("Read-only file system") != std::string::npos ||
              r.output.find("Permission denied") != std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::is_empty(dir));
  if (mounted) {
    unmount(dir);
  } else {
    fs::permissions(dir, fs::perms::owner_all);
    fs::remove_all(dir);
  }
}
