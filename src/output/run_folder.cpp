#include "orthopd/output/run_folder.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

#include "orthopd/output/checkpoint.hpp"
#include "orthopd/output/field_output.hpp"
#include "orthopd/output/run_output.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"

namespace orthopd {

namespace fs = std::filesystem;

namespace {

// The marker is a file of the folder's own: a link of that name claims nothing.
bool has_marker(const fs::path& dir) {
  struct stat st {};
  return ::lstat((dir / run_folder_marker).c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// Removes one entry by name; a link goes, never what it points at. Absent is fine: what a
// run cannot remove would outlive it beside the new run's files, so that is an error.
void remove_entry(const fs::path& p) {
  if (::unlink(p.c_str()) == 0 || errno == ENOENT) return;
  throw IoError("cannot remove the earlier run's '" + p.string() + "': " + std::strerror(errno));
}

void remove_output(const fs::path& p) {
  remove_entry(p);
  remove_entry(fs::path(p.string() + ".part"));
}

bool is_damage_image(const std::string& name) {
  return name.rfind("damage-", 0) == 0 && (name.ends_with(".png") || name.ends_with(".png.part"));
}

// images/: its damage images go, then the folder if nothing else is in it; a link named
// images goes itself, unread.
void remove_images(const fs::path& dir) {
  const fs::path images = dir / RunOutput::image_dir;
  if (remove_link(images.string())) return;
  std::error_code ec;
  if (!fs::is_directory(images, ec)) return;
  for (const fs::directory_entry& e : fs::directory_iterator(images, ec)) {
    if (is_damage_image(e.path().filename().string())) remove_entry(e.path());
  }
  ::rmdir(images.c_str());  // fails, as it should, when the user keeps files of their own there
}

// Whether `dir` holds anything besides the marker.
bool has_other_files(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename() != run_folder_marker) return true;
  }
  if (ec) throw IoError("cannot list output folder '" + dir.string() + "': " + ec.message());
  return false;
}

void write_marker(const fs::path& dir) {
  if (has_marker(dir)) return;
  write_file_atomic((dir / run_folder_marker).string(),
                    "This folder holds an OrthoPD run. OrthoPD writes only into folders that carry this file,\n"
                    "and removes only its own outputs from them.\n");
}

}  // namespace

const std::vector<std::string>& run_folder_outputs() {
  static const std::vector<std::string> names = {"scene.toml",
                                                 "derived.json",
                                                 "series.csv",
                                                 "metrics.json",
                                                 "load_deflection.csv",
                                                 FieldFile::file_name,
                                                 std::string(FieldFile::file_name) + ".previous",
                                                 FieldFile::xdmf_name,
                                                 checkpoint_file_name};
  return names;
}

void check_out_option(const std::string& dir) {
  if (dir.empty()) throw InputError("--out \"\" is out of range: it must name a folder");
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  if (!ec && resolved == resolved.root_path())
    throw InputError("--out '" + dir + "' is the file system's root: a run needs a folder of its own");
}

void check_new_run_folder(const std::string& dir) {
  const fs::path folder(dir);
  std::error_code ec;
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))
    throw InputError("output folder '" + dir + "' is a file, not a folder");
  if (fs::is_directory(folder, ec) && !has_marker(folder) && has_other_files(folder))
    throw InputError("output folder '" + dir + "' holds files and is not an OrthoPD run folder (it has no " +
                     run_folder_marker +
                     "): OrthoPD writes only into a new folder, an empty one or one of its "
                     "own runs; choose another --out");
}

void start_run_folder(const std::string& dir) {
  const fs::path folder(dir);
  check_new_run_folder(dir);
  prepare_output_dir(dir);
  write_marker(folder);
  for (const std::string& name : run_folder_outputs()) remove_output(folder / name);
  remove_images(folder);
}

bool remove_link(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return false;
  remove_entry(path);
  return true;
}

void check_run_folder(const std::string& dir) {
  if (!has_marker(dir))
    throw InputError("'" + dir + "' is not an OrthoPD run folder (it has no " + run_folder_marker + ")");
}

}  // namespace orthopd
