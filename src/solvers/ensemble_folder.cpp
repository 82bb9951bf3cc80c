#include "solvers/ensemble_folder.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "orthopd/output/provenance.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"

namespace orthopd {

namespace fs = std::filesystem;

namespace {

// The text of a regular file of the folder's own (a link is not read), or none.
std::optional<std::string> own_file_text(const fs::path& p) {
  struct stat st {};
  if (::lstat(p.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) return std::nullopt;
  return text.str();
}

bool has_marker(const fs::path& dir) {
  struct stat st {};
  return ::lstat((dir / ensemble_folder_marker).c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool is_empty_folder(const fs::path& dir) {
  std::error_code ec;
  const bool empty = fs::is_empty(dir, ec);
  if (ec) throw IoError("cannot list output folder '" + dir.string() + "': " + ec.message());
  return empty;
}

// The hash of the ensemble an earlier ensemble.json names ("" when it has none or none
// that reads: a kill before it was written).
std::string earlier_hash(const fs::path& dir) {
  const std::optional<std::string> text = own_file_text(dir / "ensemble.json");
  if (!text) return "";
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("ensemble_hash") || !j["ensemble_hash"].is_string()) return "";
  return j["ensemble_hash"].get<std::string>();
}

void check_folder(const fs::path& dir, const std::string& hash) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("output folder '" + dir.string() + "' is a file, not a folder");
  if (!fs::is_directory(dir, ec) || is_empty_folder(dir)) return;
  if (!has_marker(dir))
    throw InputError("output folder '" + dir.string() +
                     "' holds files and is not an OrthoPD ensemble folder (it has no " + ensemble_folder_marker +
                     "): orthopd ensemble writes only into a new folder, an empty one or one of its own ensembles; "
                     "choose another --out");
  const std::string earlier = earlier_hash(dir);
  if (!earlier.empty() && earlier != hash)
    throw InputError("output folder '" + dir.string() + "' holds the ensemble of another scene or other settings " +
                     "(ensemble.json: ensemble_hash " + earlier + ", this one " + hash +
                     "): one ensemble per folder; choose another --out, or remove the folder to start again");
}

void remove_file(const fs::path& p) {
  if (::unlink(p.c_str()) == 0 || errno == ENOENT) return;
  throw IoError("cannot remove the earlier ensemble's '" + p.string() + "': " + std::strerror(errno));
}

}  // namespace

EnsembleFolderLock::EnsembleFolderLock(const std::string& dir) {
  const std::string marker = (fs::path(dir) / ensemble_folder_marker).string();
  fd_ = ::open(marker.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd_ < 0) throw IoError("cannot open '" + marker + "': " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
  const int error = errno;
  ::close(fd_);
  if (error == EWOULDBLOCK)
    throw InputError("output folder '" + dir +
                     "' is in use by another orthopd ensemble: one ensemble per folder; wait for it to end, or "
                     "stop it (SIGINT, SIGTERM) and run the command again");
  throw IoError("cannot lock '" + marker + "': " + std::strerror(error));
}

EnsembleFolderLock::~EnsembleFolderLock() { ::close(fd_); }

std::unique_ptr<EnsembleFolderLock> start_ensemble_folder(const std::string& dir, const std::string& identity,
                                                          const std::string& hash) {
  const fs::path folder(dir);
  check_folder(folder, hash);
  prepare_output_dir(dir);
  if (!has_marker(folder))
    write_file_atomic((folder / ensemble_folder_marker).string(),
                      "This folder holds an OrthoPD ensemble: one run folder per seed and the summaries.\n"
                      "OrthoPD writes only into folders that carry this file.\n");
  auto lock = std::make_unique<EnsembleFolderLock>(dir);
  for (const char* name : ensemble_summary_files) {
    remove_file(folder / name);
    remove_file(folder / (std::string(name) + ".part"));
  }
  write_file_atomic((folder / "ensemble.json").string(), identity + "\n");
  return lock;
}

bool finished_seed(const std::string& seed_dir, const Scene& scene) {
  const std::optional<std::string> toml = own_file_text(fs::path(seed_dir) / "scene.toml");
  const std::optional<std::string> metrics = own_file_text(fs::path(seed_dir) / "metrics.json");
  if (!toml || !metrics || *toml != to_toml(scene)) return false;
  const nlohmann::json m = nlohmann::json::parse(*metrics, nullptr, /*allow_exceptions=*/false);
  const auto is = [&m](const char* key, const nlohmann::json& value) { return m.contains(key) && m[key] == value; };
  return m.is_object() && is("complete", true) && is("scene_hash", scene_hash(scene)) && is("revision", revision());
}

}  // namespace orthopd
