#pragma once
// The folder of an ensemble (ensemble.hpp): claimed by a marker of its own, as a run folder
// is (run_folder.hpp), holding one ensemble, named in ensemble.json by the hash of its scene
// apart from the seed.

#include <memory>
#include <string>

#include "orthopd/scene/scene.hpp"

namespace orthopd {

constexpr const char* ensemble_folder_marker = ".orthopd-ensemble";

// What the ensemble writes besides its seed folders and the marker.
constexpr const char* ensemble_summary_files[] = {"summary.json", "summary.csv", "seeds.csv"};

// The folder's claim for as long as an ensemble runs in it: a lock on the marker (flock), so
// that a second ensemble into the same folder is refused instead of rewriting its seeds.
class EnsembleFolderLock {
 public:
  explicit EnsembleFolderLock(const std::string& dir);  // InputError when another holds it
  ~EnsembleFolderLock();
  EnsembleFolderLock(const EnsembleFolderLock&) = delete;
  EnsembleFolderLock& operator=(const EnsembleFolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Makes `dir` the folder of the ensemble `identity` (ensemble.json's text, whose
// "ensemble_hash" is `hash`): refuses a file, a folder that holds files but no marker, a
// folder another ensemble is running in and the folder of another ensemble (InputError),
// claims and locks it, writes ensemble.json and removes the summaries of an earlier ensemble.
std::unique_ptr<EnsembleFolderLock> start_ensemble_folder(const std::string& dir, const std::string& identity,
                                                          const std::string& hash);

// Whether the run folder `seed_dir` holds a complete run of `scene` as this build makes it:
// its scene.toml is the scene's resolved text, and its metrics.json is complete and names
// the scene's hash and this revision.
bool finished_seed(const std::string& seed_dir, const Scene& scene);

}  // namespace orthopd
