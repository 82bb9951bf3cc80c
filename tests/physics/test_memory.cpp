// Memory known before it is needed: the peak a run reports before its first step
// (derived.json "peak_memory_bytes_estimate", the estimate build_model checks against the
// machine's memory) against the peak resident memory of the orthopd process, measured by
// the kernel (wait4's ru_maxrss), on plates of millions of points stopped by SIGTERM so
// that each writes a checkpoint. A checkpoint that took a second copy of the state would
// double the peak right when a user asks to save the run.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "orthopd/output/checkpoint.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define ORTHOPD_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ORTHOPD_TEST_ASAN 1
#endif
#endif

namespace fs = std::filesystem;
using test_files::fresh_dir;

namespace {

const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Measured {
  int code = -1;
  std::string output;
  double peak_bytes = 0;  // the process's peak resident memory
};

// The fixture on a 1.0 m x 0.6 m plate: 2000 x 1200 = 2.4 million points of 28 bond slots,
// 50 steps of which it runs one or two: it is stopped by SIGTERM once it has written
// derived.json (the run has started), and writes its checkpoint at the end of that step.
Measured stopped_run(const fs::path& dir, const std::string& threads, const std::vector<std::string>& sets) {
  std::vector<std::string> args = {"run",       fixture,           "--out",       dir.string(),
                                   "--threads", threads,           "--no-images", "--no-fields",
                                   "--set",     "plate.width=1.0", "--set",       "plate.height=0.6",
                                   "--set",     "time.end=1e-6",   "--set",       "metrics.damage_at=[]"};
  for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
  const fs::path log = test_cli::log_path();
  const pid_t pid = test_cli::start_cli(args, log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  rusage usage{};
  bool ended = false;
  while (!fs::exists(dir / "derived.json") && std::chrono::steady_clock::now() < deadline) {
    if (::wait4(pid, &status, WNOHANG, &usage) == pid) {
      ended = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!ended) {
    ::kill(pid, SIGTERM);
    ::wait4(pid, &status, 0, &usage);
  }
  Measured m;
  m.code = test_cli::exit_code(status);
  m.output = test_cli::take_text(log);
  m.peak_bytes = double(usage.ru_maxrss) * 1024.0;  // Linux: kilobytes
  return m;
}

}  // namespace

TEST(Memory, EstimatedPeakIsWithinTenPercentOfTheMeasuredPeakOfARunThatWritesACheckpoint) {
#ifdef ORTHOPD_TEST_ASAN
  GTEST_SKIP() << "AddressSanitizer build: its shadow memory, red zones and quarantine of freed blocks make the "
                  "resident memory several times what the run allocates, so it cannot be compared with the estimate";
#endif
  const double memory = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
  if (memory < 4e9) GTEST_SKIP() << "this machine has " << memory << " bytes; the two runs need up to 1.2 GB";
  struct Case {
    const char* name;
    std::string threads;
    std::vector<std::string> sets;
  };
  // Homogeneous (about 250 B per point) on 1 thread; with a Weibull threshold stored per
  // bond slot (8 B more per slot, about 470 B per point) on 2.
  const std::vector<Case> cases = {{"homogeneous", "1", {}},
                                   {"weibull", "2", {"material.weibull.m=10", "material.weibull.seed=1"}}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = fresh_dir(std::string("memory-") + c.name);
    const Measured r = stopped_run(dir, c.threads, c.sets);
    ASSERT_EQ(r.code, orthopd::exit_stopped) << r.output;
    ASSERT_TRUE(fs::exists(dir / orthopd::checkpoint_file_name)) << r.output;
    const nlohmann::json derived = nlohmann::json::parse(read_text(dir / "derived.json"));
    ASSERT_EQ(derived["points"], 2400000);
    ASSERT_TRUE(derived.contains("peak_memory_bytes_estimate")) << derived.dump(2);
    const double estimate = derived["peak_memory_bytes_estimate"].get<double>();
    const double ratio = estimate / r.peak_bytes;
    std::printf("%s, %s threads: estimated peak %.1f MB, measured %.1f MB, ratio %.3f\n", c.name, c.threads.c_str(),
                estimate / 1e6, r.peak_bytes / 1e6, ratio);
    EXPECT_GT(ratio, 0.9) << "the run takes more than the estimate says";
    EXPECT_LT(ratio, 1.1) << "the estimate is more than the run takes";
    fs::remove_all(dir);
  }
}
