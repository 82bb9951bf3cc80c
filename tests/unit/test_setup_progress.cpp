// The model build's progress line (setup_progress.hpp): the phase and a bar on a terminal
// once the build has taken a second, nothing before, nothing when stderr is not a terminal.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include "orthopd/support/setup_progress.hpp"
#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
using namespace std::chrono_literals;

namespace {

// What `body` writes on stderr while stderr is a pseudo-terminal.
template <class F>
std::string stderr_on_a_terminal(F&& body) {
  int master = -1, slave = -1;
  EXPECT_EQ(::openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  const int saved = ::dup(2);
  ::dup2(slave, 2);
  body();
  ::dup2(saved, 2);
  ::close(saved);
  ::close(slave);
  ::fcntl(master, F_SETFL, O_NONBLOCK);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = ::read(master, buffer, sizeof buffer)) > 0;) text.append(buffer, std::size_t(n));
  ::close(master);
  return text;
}

const std::regex bar(R"(\[[#-]{30}\] +[0-9]+ %)");

// The minimal scene on a 300 x 300 mm plate at dx = 0.2 mm, 2.25 million points (390 MB): its build takes over
// a second (1.6 to 2.5 s measured, most of it the lattice).
std::string big_plate_scene() {
  const auto file =
      std::filesystem::temp_directory_path() / ("orthopd-big-plate-" + std::to_string(::getpid()) + ".toml");
  const std::string small_plate = "width = 4e-3\nheight = 2e-3";
  std::string text = scenes::minimal_toml + "\n[[cracks]]\ncenter = [0.0, 0.0]\nlength = 0.02\nangle = 30.0\n";
  text.replace(text.find(small_plate), small_plate.size(), "width = 0.3\nheight = 0.3");
  std::ofstream(file) << text;
  return file.string();
}

}  // namespace

TEST(SetupProgress, ShowsThePhaseAndABarOnATerminalAfterASecond) {
  const std::string text = stderr_on_a_terminal([] {
    SetupProgress progress(true);
    ASSERT_TRUE(progress.active());
    progress.phase("lattice");
    std::this_thread::sleep_for(600ms);
    progress.phase("bonds");
    for (std::size_t i = 0; i < 8; ++i) {
      progress.at(i * SetupProgress::check_every, 8 * SetupProgress::check_every);
      std::this_thread::sleep_for(100ms);
    }
    progress.finish();
  });
  EXPECT_NE(text.find("set-up | bonds"), std::string::npos) << text;
  EXPECT_TRUE(std::regex_search(text, bar)) << text;
  // The last line: the build's time per phase.
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(set-up [0-9.]+ s: lattice [0-9.]+ s, bonds [0-9.]+ s *\r?\n)")))
      << text;
}

TEST(SetupProgress, QuietForAShortBuildOnATerminal) {
  const std::string text = stderr_on_a_terminal([] {
    SetupProgress progress(true);
    progress.phase("lattice");
    std::this_thread::sleep_for(500ms);
    progress.finish();
  });
  EXPECT_EQ(text, "");
}

TEST(SetupProgress, QuietWhenNotEnabledOrNotATerminal) {
  const std::string text = stderr_on_a_terminal([] {
    SetupProgress off(false);
    EXPECT_FALSE(off.active());
  });
  EXPECT_EQ(text, "");
  const auto log = test_files::fresh_dir("setup-progress-log");
  const int saved = ::dup(2);
  const int file = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(file, 2);
  {
    SetupProgress progress(true);
    EXPECT_FALSE(progress.active());  // no drawing thread either
  }
  ::dup2(saved, 2);
  ::close(saved);
  ::close(file);
  EXPECT_EQ(test_cli::take_text(log), "");
}

// The command line under a pseudo-terminal (util-linux's script, in Debian's essential
// bsdutils) on a plate whose build takes over a second, and with its output in a file.
TEST(SetupProgress, CommandLineShowsTheBuildOnATerminalOnly) {
  const std::string scene = big_plate_scene();
  const auto log = test_cli::log_path();
  const auto start = std::chrono::steady_clock::now();
  const std::string command =
      "script -qfec \"" + std::string(ORTHOPD_CLI) + " info " + scene + " > /dev/null\" /dev/null > " + log.string();
  ASSERT_EQ(std::system(command.c_str()), 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string terminal = test_cli::take_text(log);
  const test_cli::Outcome file = test_cli::run_cli("info " + scene);
  std::filesystem::remove(scene);
  ASSERT_EQ(file.code, 0) << file.output;
  EXPECT_EQ(file.output.find("set-up"), std::string::npos) << file.output;
  if (seconds < 1.5) GTEST_SKIP() << "this machine built the plate in " << seconds << " s: too fast to show the bar";
  EXPECT_TRUE(std::regex_search(terminal, bar)) << terminal;
  for (const char* phase : {"lattice", "bonds", "cracks", "dt_crit", "near flaws", "damage norm"})
    EXPECT_NE(terminal.find(phase), std::string::npos) << phase << " in " << terminal;
}
