#include "orthopd/solvers/ensemble.hpp"

#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/output/provenance.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "solvers/ensemble_folder.hpp"
#include "solvers/ensemble_summary.hpp"
#include "support/stopwatch.hpp"

namespace orthopd {

namespace {

constexpr const char* seed_key = "material.weibull.seed";

void check_options(const EnsembleOptions& o) {
  if (o.seeds < 1) throw InputError("--seeds " + std::to_string(o.seeds) + " is out of range: must be >= 1");
  if (o.first_seed < 0)
    throw InputError("--first-seed " + std::to_string(o.first_seed) + " is out of range: must be >= 0 (" + seed_key +
                     " >= 0)");
  if (o.seeds - 1 > std::numeric_limits<std::int64_t>::max() - o.first_seed)
    throw InputError(
        "--first-seed " + std::to_string(o.first_seed) + " with --seeds " + std::to_string(o.seeds) +
        " is out of range: the last seed must be <= " + std::to_string(std::numeric_limits<std::int64_t>::max()));
  for (const Override& s : o.overrides)
    if (s.key == seed_key)
      throw InputError("--set " + s.key + "=" + s.value + ": orthopd ensemble sets " + seed_key +
                       " of each run itself (--first-seed S, --seeds N: S, S+1, ..., S+N-1); leave it out");
  if (Communicator::world().size() > 1)
    throw InputError("orthopd ensemble runs on one process (its seeds one after another): start it without mpirun");
}

// A scene that failed to load with a seed set: when it loads without one and has no
// [material.weibull] table, that is the reason to give.
void refuse_without_weibull(const EnsembleOptions& o) {
  Scene scene;
  try {
    scene = load_scene(o.scene_path, o.overrides, o.switches);
  } catch (const InputError&) {
    return;  // the error of the scene with its seed says what is wrong
  }
  if (!scene.material.weibull)
    throw InputError(o.scene_path +
                     ": orthopd ensemble runs the seeds of a Weibull scene, and this one has no [material.weibull] "
                     "table: add one with material.weibull.m > 0 (or --set material.weibull.m=M); the ensemble sets " +
                     seed_key + " >= 0 itself");
}

std::vector<Override> with_seed(const EnsembleOptions& o, std::int64_t seed) {
  std::vector<Override> sets = o.overrides;
  sets.push_back({seed_key, std::to_string(seed)});
  return sets;
}

// The ensemble apart from its seeds, as ensemble.json records it.
std::string identity_json(const EnsembleOptions& o, const Scene& base) {
  nlohmann::ordered_json j;
  j["ensemble_hash"] = scene_hash(base);
  j["scene"] = base.name;
  j["scene_file"] = o.scene_path;
  j["overrides"] = nlohmann::ordered_json::array();
  for (const Override& s : o.overrides) j["overrides"].push_back(s.key + "=" + s.value);
  return j.dump(2);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// "1h02m", "3m07s", "41.2s".
std::string duration(double s) {
  char text[32];
  if (s >= 3600) std::snprintf(text, sizeof text, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
  else if (s >= 60) std::snprintf(text, sizeof text, "%dm%02ds", int(s / 60), int(s) % 60);
  else std::snprintf(text, sizeof text, "%.1fs", s);
  return text;
}

// One line on stderr per finished seed, on a terminal (as a run's progress line is): what
// it was, the time so far and the time left, from the seeds run so far.
class EnsembleProgress {
 public:
  EnsembleProgress(bool enabled, std::int64_t seeds) : enabled_(enabled && ::isatty(2)), seeds_(seeds) {}
  void seed_done(std::int64_t done, const std::string& folder, bool kept, double seed_s) {
    if (!enabled_) return;
    if (!kept) {
      run_s_ += seed_s;
      ++ran_;
    }
    const double eta = ran_ ? run_s_ / double(ran_) * double(seeds_ - done) : 0.0;
    std::fprintf(stderr, "  seed %lld/%lld %s: %s | elapsed %s | ETA %s\n", static_cast<long long>(done),
                 static_cast<long long>(seeds_), folder.c_str(),
                 kept ? "kept (complete, same scene and revision)" : ("ran in " + duration(seed_s)).c_str(),
                 duration(seconds_since(start_)).c_str(), ran_ || done == seeds_ ? duration(eta).c_str() : "--");
  }

 private:
  bool enabled_;
  std::int64_t seeds_, ran_ = 0;
  double run_s_ = 0;
  Clock::time_point start_ = Clock::now();
};

// Runs one seed into its folder, as `orthopd run` does, without the closing tables.
void run_seed(const EnsembleOptions& o, const Scene& scene, const std::string& dir, std::int64_t seed) {
  Model model = build_model(scene);
  RunOptions run;
  run.out_dir = dir;
  run.progress = o.progress;
  run.log = false;
  run.stop = o.stop;
  try {
    run_model(model, run);
  } catch (const Stopped& e) {
    throw Stopped(std::string(e.what()) + "; the ensemble stopped at seed " + std::to_string(seed) +
                  " and wrote no summary: run the same orthopd ensemble command again to finish it (the finished "
                  "seeds are kept)");
  } catch (const NumericalError& e) {
    throw NumericalError("seed " + std::to_string(seed) + " (" + dir + "): " + e.what());
  }
}

}  // namespace

std::string seed_folder_name(std::int64_t seed) {
  char name[32];
  std::snprintf(name, sizeof name, "seed-%04lld", static_cast<long long>(seed));
  return name;
}

Scene ensemble_seed_scene(const EnsembleOptions& o, std::int64_t seed) {
  try {
    return load_scene(o.scene_path, with_seed(o, seed), o.switches);
  } catch (const InputError&) {
    refuse_without_weibull(o);
    throw;
  }
}

EnsembleResult run_ensemble(const EnsembleOptions& options) {
  const auto start = Clock::now();
  check_options(options);
  const Scene base = ensemble_seed_scene(options, 0);  // the ensemble apart from its seeds
  EnsembleOptions o = options;
  if (o.out_dir.empty()) o.out_dir = "runs/ensembles/" + base.name;
  if (base.quasi_static)
    throw InputError(o.scene_path + ": quasi-static scenes break no bonds, so their seeds give one result: "
                                    "orthopd ensemble runs dynamic scenes");
  const auto lock = start_ensemble_folder(o.out_dir, identity_json(o, base), scene_hash(base));
  EnsembleProgress progress(o.progress, o.seeds);
  EnsembleResult result;
  result.out_dir = o.out_dir;
  std::vector<SeedRecord> records;
  for (std::int64_t i = 0; i < o.seeds; ++i) {
    const std::int64_t seed = o.first_seed + i;
    if (o.stop && *o.stop)
      throw Stopped(std::string("stopped by ") + signal_name(*o.stop) + " before seed " + std::to_string(seed) +
                    "; the ensemble wrote no summary: run the same orthopd ensemble command again to finish it");
    const Scene scene = ensemble_seed_scene(o, seed);
    const std::string folder = seed_folder_name(seed), dir = o.out_dir + "/" + folder;
    const bool kept = finished_seed(dir, scene);
    const auto t0 = Clock::now();
    if (!kept) run_seed(o, scene, dir, seed);
    (kept ? result.kept : result.ran) += 1;
    const std::string metrics = read_text(dir + "/metrics.json");
    const nlohmann::json m = nlohmann::json::parse(metrics);
    records.push_back({seed, folder, kept, m.at("wall_s").get<double>(), outcomes_of(metrics, dir + "/metrics.json")});
    progress.seed_done(i + 1, folder, kept, seconds_since(t0));
  }
  result.wall_s = seconds_since(start);
  EnsembleRecord record{base.name,   o.scene_path, scene_hash(base),      {},           o.first_seed, o.seeds,
                        result.kept, result.ran,   omp_get_max_threads(), result.wall_s};
  for (const Override& s : o.overrides) record.overrides.push_back(s.key + "=" + s.value);
  write_ensemble_summaries(o.out_dir, record, records);
  return result;
}

}  // namespace orthopd
