#pragma once
// Scratch folders for tests that write run folders.

#include <filesystem>
#include <string>

#include <unistd.h>

namespace test_files {

// An empty path under the system's temporary folder, unique to this test process.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("orthopd-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

}  // namespace test_files
