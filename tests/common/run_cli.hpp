#pragma once
// Running the orthopd command line (ORTHOPD_CLI, set by the build) from a test: its exit
// code and what it printed on stdout and stderr together.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace test_cli {

struct Outcome {
  int code;            // exit code; -1 when the process did not exit (a signal ended it)
  std::string output;  // stdout and stderr
};

// A log file under the system's temporary folder, unique to this test process.
inline std::filesystem::path log_path() {
  return std::filesystem::temp_directory_path() / ("orthopd-cli-" + std::to_string(::getpid()) + ".log");
}

// The text of a file, which is then removed.
inline std::string take_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  in.close();
  std::filesystem::remove(file);
  return text.str();
}

inline int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

// `orthopd ARGS` through the shell, which splits ARGS into words.
inline Outcome run_cli(const std::string& args) {
  const std::filesystem::path log = log_path();
  const int status = std::system((std::string(ORTHOPD_CLI) + " " + args + " > " + log.string() + " 2>&1").c_str());
  const std::string output = take_text(log);
  return {exit_code(status), output};
}

// Starts orthopd with these arguments (no shell), stdout and stderr into log; in_child runs
// in the child just before the program (limits, signal dispositions). Returns its pid.
inline pid_t start_cli(const std::vector<std::string>& args, const std::filesystem::path& log,
                       const std::function<void()>& in_child = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    if (in_child) in_child();
    std::vector<char*> argv{const_cast<char*>(ORTHOPD_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(ORTHOPD_CLI, argv.data());
    std::_Exit(127);
  }
  return pid;
}

// orthopd with these arguments (no shell), to its end.
inline Outcome run_cli(const std::vector<std::string>& args, const std::function<void()>& in_child = {}) {
  const std::filesystem::path log = log_path();
  const pid_t pid = start_cli(args, log, in_child);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string output = take_text(log);
  return {exit_code(status), output};
}

}  // namespace test_cli
