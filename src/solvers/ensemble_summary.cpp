#include "solvers/ensemble_summary.hpp"

#include <map>

#include <nlohmann/json.hpp>

#include "orthopd/output/provenance.hpp"
#include "orthopd/solvers/ensemble_statistics.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"
#include "support/format_g.hpp"

namespace orthopd {

namespace {

using Json = nlohmann::ordered_json;

const Json& need(const Json& j, const char* key, const std::string& file) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(file + ": no key '" + key + "': not the metrics.json of an OrthoPD run of this version");
  return j[key];
}

// A time or count: a number, or null for an event that never happened.
std::optional<double> value_of(const Json& v, const std::string& file, const std::string& name) {
  if (v.is_null()) return std::nullopt;
  if (!v.is_number()) throw InputError(file + ": '" + name + "' is not a number");
  return v.get<double>();
}

// "11.3us": a damage_at time in microseconds, as the scene lists it.
std::string microseconds(double t) { return format_g(t * 1e6, 6) + "us"; }

// A number as JSON and CSV write it: every digit a double holds, so the files read back
// to the same bits.
std::string csv_number(const std::optional<double>& v) { return v ? format_g(*v, 17) : ""; }

Json json_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

}  // namespace

std::vector<Outcome> outcomes_of(const std::string& text, const std::string& file) {
  const Json m = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  std::vector<Outcome> out;
  for (const char* t : {"t_break", "t_init", "t_init_flaw", "t_edge", "t_fail"})
    out.push_back({t, "s", value_of(need(m, t, file), file, t)});
  for (const Json& d : need(m, "damage_points_at", file)) {
    const std::string name = "damage_points_at_" + microseconds(need(d, "t", file).get<double>());
    out.push_back({name, "count", value_of(need(d, "damage_points", file), file, name)});
  }
  for (const char* c : {"damage_points_initial", "damage_points_final", "broken_bonds_final"})
    out.push_back({c, "count", value_of(need(m, c, file), file, c)});
  const Json& path = need(m, "crack_path", file);
  out.push_back({"crack_path_at", "s", value_of(need(path, "at", file), file, "crack_path.at")});
  out.push_back({"crack_path_broken_by_stretch", "count",
                 value_of(need(path, "broken_by_stretch", file), file, "crack_path.broken_by_stretch")});
  return out;
}

namespace {

// Each outcome's values over the seeds, in the first seed's order of outcomes (every seed of
// one scene has the same).
std::vector<std::pair<Outcome, std::vector<std::optional<double>>>> by_outcome(const std::vector<SeedRecord>& seeds) {
  std::vector<std::pair<Outcome, std::vector<std::optional<double>>>> out;
  if (seeds.empty()) return out;
  for (const Outcome& o : seeds.front().outcomes) out.push_back({o, {}});
  for (const SeedRecord& s : seeds) {
    if (s.outcomes.size() != out.size())
      throw InputError(s.folder + "/metrics.json: its metrics differ from " + seeds.front().folder +
                       "'s (damage_at times?): not a seed of the same scene");
    for (std::size_t i = 0; i < out.size(); ++i) out[i].second.push_back(s.outcomes[i].value);
  }
  return out;
}

Json statistics_json(const SeedStatistics& s, const std::string& unit) {
  Json j;
  j["unit"] = unit;
  j["n"] = s.n;
  j["mean"] = json_number(s.mean);
  j["sd"] = json_number(s.sd);
  j["median"] = json_number(s.median);
  j["min"] = json_number(s.min);
  j["max"] = json_number(s.max);
  j["ci95_mean"] = s.ci95_low ? Json{*s.ci95_low, *s.ci95_high} : Json(nullptr);
  j["never_share"] = s.never_share;
  return j;
}

std::string summary_csv_row(const std::string& name, const std::string& unit, const SeedStatistics& s) {
  std::string row = name + "," + unit + "," + std::to_string(s.seeds) + "," + std::to_string(s.n);
  for (const std::optional<double>& v : {s.mean, s.sd, s.median, s.min, s.max, s.ci95_low, s.ci95_high})
    row += "," + csv_number(v);
  return row + "," + csv_number(s.never_share) + "\n";
}

std::string seeds_csv(const std::vector<SeedRecord>& seeds) {
  std::string text = "seed,folder,status,wall_s";
  for (const Outcome& o : seeds.front().outcomes) text += "," + o.name;
  text += "\n";
  for (const SeedRecord& s : seeds) {
    text += std::to_string(s.seed) + "," + s.folder + "," + (s.kept ? "kept" : "ran") + "," + csv_number(s.wall_s);
    for (const Outcome& o : s.outcomes) text += "," + csv_number(o.value);
    text += "\n";
  }
  return text;
}

Json ensemble_json(const EnsembleRecord& e) {
  Json j;
  j["complete"] = true;
  j["scene"] = e.scene;
  j["scene_file"] = e.scene_file;
  j["ensemble_hash"] = e.ensemble_hash;
  j["overrides"] = e.overrides;
  j["first_seed"] = e.first_seed;
  j["seeds"] = e.seeds;
  j["seeds_kept"] = e.kept;
  j["seeds_run"] = e.ran;
  j["revision"] = revision();
  j["version"] = version();
  j["threads"] = e.threads;
  j["wall_s"] = e.wall_s;
  return j;
}

}  // namespace

void write_ensemble_summaries(const std::string& dir, const EnsembleRecord& e, const std::vector<SeedRecord>& seeds) {
  if (seeds.empty()) throw InputError("an ensemble needs at least one seed");
  Json j = ensemble_json(e);
  Json metrics = Json::object();
  std::string csv = "metric,unit,seeds,n,mean,sd,median,min,max,ci95_low,ci95_high,never_share\n";
  for (const auto& [outcome, values] : by_outcome(seeds)) {
    const SeedStatistics s = seed_statistics(values);
    metrics[outcome.name] = statistics_json(s, outcome.unit);
    csv += summary_csv_row(outcome.name, outcome.unit, s);
  }
  j["metrics"] = metrics;
  write_file_atomic(dir + "/seeds.csv", seeds_csv(seeds));
  write_file_atomic(dir + "/summary.csv", csv);
  write_file_atomic(dir + "/summary.json", j.dump(2) + "\n");  // last: its presence says the rest is there
}

}  // namespace orthopd
