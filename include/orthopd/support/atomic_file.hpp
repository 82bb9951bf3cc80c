#pragma once
// Files that are either complete or absent: content goes to "<path>.part", is flushed to
// disk (fsync), and is renamed over <path> only when complete; the folder is synced after
// the rename. On failure the .part file is removed and IoError names the file and the
// system's reason (a full disk: "No space left on device", a size limit: "File too large").

#include <cstdio>
#include <string>

namespace orthopd {

void write_file_atomic(const std::string& path, const std::string& content);

// Opens a new, empty `part` for writing (the "<path>.part" of a file being written by
// other code): whatever had that name is removed first, and a link is never followed, so
// a link planted in a run folder cannot send the file elsewhere. Throws IoError.
std::FILE* create_part(const std::string& part);

// Flushes, fsyncs and closes f, written to `part`, and renames it over path.
void commit_part(std::FILE* f, const std::string& part, const std::string& path);

// A file written piece by piece (the time series line by line, a checkpoint chunk by chunk)
// that appears under its name on commit(); destroyed before it, it stays "<path>.part".
class StreamingFile {
 public:
  explicit StreamingFile(std::string path);
  ~StreamingFile();
  StreamingFile(const StreamingFile&) = delete;
  StreamingFile& operator=(const StreamingFile&) = delete;

  void write(const std::string& text);
  void write(const char* data, std::size_t size);  // binary, through the stdio buffer
  void flush();
  void commit();  // flush, fsync, rename to the final name

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

// Creates the folder (and parents) and checks it can be written by creating and removing a
// file in it; throws IoError.
void prepare_output_dir(const std::string& dir);

}  // namespace orthopd
