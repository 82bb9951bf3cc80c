#include "orthopd/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <unistd.h>

#include "orthopd/errors.hpp"

namespace orthopd {

namespace {
[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw IoError("cannot " + what + " '" + path + "': " + std::strerror(errno));
}

void sync_and_close(std::FILE* f, const std::string& path) {
  if (std::fflush(f) != 0 || ::fsync(::fileno(f)) != 0) {
    std::fclose(f);
    fail("write", path);
  }
  if (std::fclose(f) != 0) fail("close", path);
}
}  // namespace

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string part = path + ".part";
  std::FILE* f = std::fopen(part.c_str(), "wb");
  if (!f) fail("create", part);
  if (std::fwrite(content.data(), 1, content.size(), f) != content.size()) {
    std::fclose(f);
    std::remove(part.c_str());
    fail("write", part);
  }
  sync_and_close(f, part);
  if (std::rename(part.c_str(), path.c_str()) != 0) fail("rename to", path);
}

StreamingFile::StreamingFile(std::string path) : path_(std::move(path)) {
  const std::string part = path_ + ".part";
  file_ = std::fopen(part.c_str(), "wb");
  if (!file_) fail("create", part);
}

StreamingFile::~StreamingFile() {
  if (file_) std::fclose(file_);  // left as .part: never mistaken for a complete file
}

void StreamingFile::write(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) fail("write", path_ + ".part");
}

void StreamingFile::flush() {
  if (std::fflush(file_) != 0) fail("write", path_ + ".part");
}

void StreamingFile::commit() {
  const std::string part = path_ + ".part";
  std::FILE* f = file_;
  file_ = nullptr;
  sync_and_close(f, part);
  if (std::rename(part.c_str(), path_.c_str()) != 0) fail("rename to", path_);
}

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError("cannot create output folder '" + dir + "': " + ec.message());
  if (::access(dir.c_str(), W_OK) != 0) fail("write into output folder", dir);
}

}  // namespace orthopd
