#include "orthopd/support/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>

#include "orthopd/support/errors.hpp"

namespace orthopd {

namespace {
[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw IoError("cannot " + what + " '" + path + "': " + std::strerror(errno));
}

// Flushes, fsyncs and closes f; on failure removes the partial file and throws.
void sync_and_close(std::FILE* f, const std::string& path) {
  if (std::fflush(f) != 0 || ::fsync(::fileno(f)) != 0) {
    const int error = errno;
    std::fclose(f);
    std::remove(path.c_str());
    errno = error;
    fail("write", path);
  }
  if (std::fclose(f) != 0) {
    const int error = errno;
    std::remove(path.c_str());
    errno = error;
    fail("close", path);
  }
}

// The rename is durable once the folder holding it is on the disk.
void sync_parent(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // a folder that cannot be opened for reading: the rename stands, unsynced
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

std::FILE* create_part(const std::string& part) {
  if (::unlink(part.c_str()) != 0 && errno != ENOENT) fail("replace", part);
  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) fail("create", part);
  std::FILE* f = ::fdopen(fd, "wb");
  if (!f) {
    const int error = errno;
    ::close(fd);
    errno = error;
    fail("create", part);
  }
  return f;
}

namespace {

void rename_into_place(const std::string& part, const std::string& path) {
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(part.c_str());
    errno = error;
    fail("rename to", path);
  }
  sync_parent(path);
}
}  // namespace

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string part = path + ".part";
  std::FILE* f = create_part(part);
  if (std::fwrite(content.data(), 1, content.size(), f) != content.size()) {
    const int error = errno;
    std::fclose(f);
    std::remove(part.c_str());
    errno = error;
    fail("write", part);
  }
  sync_and_close(f, part);
  rename_into_place(part, path);
}

void commit_part(std::FILE* f, const std::string& part, const std::string& path) {
  sync_and_close(f, part);
  rename_into_place(part, path);
}

StreamingFile::StreamingFile(std::string path) : path_(std::move(path)) { file_ = create_part(path_ + ".part"); }

StreamingFile::~StreamingFile() {
  if (file_) std::fclose(file_);  // left as .part: never mistaken for a complete file
}

void StreamingFile::write(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) fail("write", path_ + ".part");
}

void StreamingFile::write(const char* data, std::size_t size) {
  if (std::fwrite(data, 1, size, file_) != size) fail("write", path_ + ".part");
}

void StreamingFile::flush() {
  if (std::fflush(file_) != 0) fail("write", path_ + ".part");
}

void StreamingFile::commit() {
  const std::string part = path_ + ".part";
  std::FILE* f = file_;
  file_ = nullptr;
  sync_and_close(f, part);
  rename_into_place(part, path_);
}

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError("cannot create output folder '" + dir + "': " + ec.message());
  // Tried, not asked (access() says yes to root whatever the mode, and knows nothing of
  // read-only file systems): a file is created and removed.
  const std::string probe = (std::filesystem::path(dir) / ".orthopd-write-test").string();
  ::unlink(probe.c_str());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) fail("write into output folder", dir);
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace orthopd
