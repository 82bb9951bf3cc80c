#pragma once
// What an ensemble summarises (ensemble.hpp): the times and counts of each seed's
// metrics.json, and the files that hold them over the seeds.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace orthopd {

// One time or count of a run: a value, or none when it never happened (null in metrics.json).
struct Outcome {
  std::string name;  // "t_fail", "damage_points_at_11.3us", ...
  std::string unit;  // "s" or "count"
  std::optional<double> value;
};

// The outcomes of a metrics.json text, in its order: t_break, t_init, t_init_flaw, t_edge,
// t_fail, the damage points at each damage_at time, the initial and final damage points,
// the final broken bonds, the crack path's time and bonds broken by stretch. What the scene
// alone fixes (points, bonds, steps, t_end) is the same in every seed and left out; so are
// the wall-clock times, which are no result. InputError naming `file` when a key is missing.
std::vector<Outcome> outcomes_of(const std::string& metrics_text, const std::string& file);

struct SeedRecord {
  std::int64_t seed = 0;
  std::string folder;  // "seed-0001"
  bool kept = false;   // from an earlier ensemble into the same folder
  double wall_s = 0;   // the seed's run (metrics.json wall_s)
  std::vector<Outcome> outcomes;
};

struct EnsembleRecord {
  std::string scene, scene_file, ensemble_hash;
  std::vector<std::string> overrides;  // "key=value"
  std::int64_t first_seed = 0, seeds = 0, kept = 0, ran = 0;
  int threads = 0;
  double wall_s = 0;
};

// seeds.csv, summary.csv, then summary.json ("complete": true), each atomically.
void write_ensemble_summaries(const std::string& dir, const EnsembleRecord& ensemble,
                              const std::vector<SeedRecord>& seeds);

}  // namespace orthopd
