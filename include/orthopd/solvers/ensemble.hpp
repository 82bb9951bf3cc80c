#pragma once
// An ensemble: one scene with a [material.weibull] table run for the seeds
// material.weibull.seed = first_seed, first_seed + 1, ..., each a run of its own (run.hpp)
// in out_dir/seed-NNNN/, its metrics.json as `orthopd run SCENE --set
// material.weibull.seed=K` writes it. When every seed is done:
//   summary.json, summary.csv  per time or count of metrics.json, over the seeds in which it
//                              happened: n, mean, sd, median, min, max, 95 % interval of the
//                              mean, share of seeds in which it never happened
//                              (ensemble_statistics.hpp)
//   seeds.csv                  one row per seed
// out_dir holds one ensemble (ensemble.json says which: the scene apart from its seed); run
// again into it, a seed whose folder holds a complete run of the same scene, settings and
// revision is kept and the others are run. The summaries are removed before the first seed
// runs and written last, so a stopped ensemble leaves none.

#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "orthopd/scene/scene.hpp"
#include "orthopd/scene/scene_loader.hpp"

namespace orthopd {

struct EnsembleOptions {
  std::string scene_path;
  std::vector<Override> overrides;  // --set, applied to every seed (never the seed itself)
  OutputSwitches switches{/*no_images=*/true, /*no_fields=*/true};
  std::int64_t seeds = 0;
  std::int64_t first_seed = 1;
  std::string out_dir;    // empty: runs/ensembles/<scene name>
  bool progress = false;  // one line per finished seed on stderr, on a terminal only
  // As RunOptions::stop: the seed running stops at the end of its step, and so does the
  // ensemble (Stopped), with no summary.
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct EnsembleResult {
  std::int64_t kept = 0, ran = 0;  // seeds kept from an earlier ensemble, and run
  double wall_s = 0;
  std::string out_dir;  // the ensemble's folder
};

EnsembleResult run_ensemble(const EnsembleOptions& options);

// The scene of one seed: the scene file, the overrides and material.weibull.seed = seed.
// InputError naming the file when it has no [material.weibull] table.
Scene ensemble_seed_scene(const EnsembleOptions& options, std::int64_t seed);

// "seed-0001": the folder of a seed's run inside out_dir.
std::string seed_folder_name(std::int64_t seed);

}  // namespace orthopd
