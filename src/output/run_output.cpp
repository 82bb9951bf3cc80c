#include "orthopd/output/run_output.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "orthopd/output/damage_image.hpp"
#include "orthopd/output/png_file.hpp"
#include "orthopd/output/run_folder.hpp"
#include "orthopd/support/errors.hpp"

namespace orthopd {

namespace fs = std::filesystem;

namespace {

// Output times fall on the nearest step; times on the same step give one output.
std::vector<std::int64_t> steps_of(const std::vector<double>& times, double dt, std::int64_t last) {
  std::vector<std::int64_t> steps;
  for (double t : times) steps.push_back(std::clamp<std::int64_t>(std::llround(t / dt), 0, last));
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

bool contains(const std::vector<std::int64_t>& sorted, std::int64_t step) {
  return std::binary_search(sorted.begin(), sorted.end(), step);
}

}  // namespace

std::unique_ptr<RunOutput> RunOutput::create(const Model& model, const std::string& dir,
                                             std::optional<std::size_t> resumed_snapshots) {
  if (!model.scene.output.any()) return nullptr;
  return std::make_unique<RunOutput>(model, dir, resumed_snapshots);
}

OutputSchedule::OutputSchedule(const Model& m) {
  const OutputSpec& out = m.scene.output;
  if (out.wants_fields()) {
    std::vector<double> times = out.snapshot_at;
    if (out.snapshot_interval) {
      const double interval = *out.snapshot_interval;
      const double end = double(m.steps) * m.dt;
      for (std::int64_t k = 0; double(k) * interval <= end * (1 + 1e-12); ++k) times.push_back(double(k) * interval);
    }
    snapshot_steps = steps_of(times, m.dt, m.steps);
  }
  if (out.wants_images()) image_steps = steps_of(out.image_at, m.dt, m.steps);
}

bool OutputSchedule::due(std::int64_t step) const { return snapshot_due(step) || image_due(step); }
bool OutputSchedule::snapshot_due(std::int64_t step) const { return contains(snapshot_steps, step); }
bool OutputSchedule::image_due(std::int64_t step) const { return contains(image_steps, step); }

RunOutput::RunOutput(const Model& m, const std::string& dir, std::optional<std::size_t> resumed_snapshots)
    : model_(m), dir_(dir), schedule_(m) {
  const OutputSpec& out = m.scene.output;
  if (out.wants_fields()) {
    if (!resumed_snapshots) {
      fields_ = std::make_unique<FieldFile>(m, dir);
    } else {
      // The file of the interrupted run moves aside (unless an earlier resume, killed while
      // copying, already moved it) and its first snapshots are copied into a new one.
      const fs::path file = fs::path(dir) / FieldFile::file_name;
      const fs::path previous = fs::path(dir) / (std::string(FieldFile::file_name) + ".previous");
      std::error_code ec;
      if (!fs::exists(previous, ec)) {
        if (fs::exists(file, ec)) {
          fs::rename(file, previous, ec);
          if (ec)
            throw IoError("cannot rename '" + file.string() + "' to '" + previous.string() + "': " + ec.message());
        } else if (*resumed_snapshots > 0) {
          throw IoError("cannot resume: '" + file.string() + "' is missing, and the checkpoint counts " +
                        std::to_string(*resumed_snapshots) + " snapshots in it");
        }
      }
      fields_ = std::make_unique<FieldFile>(m, dir);
      if (fs::exists(previous, ec)) {
        fields_->copy_snapshots(previous.string(), *resumed_snapshots);
        fs::remove(previous, ec);
      }
    }
  }
  if (out.wants_images()) {
    remove_link((fs::path(dir) / image_dir).string());  // planted in a resumed run's folder
    std::error_code ec;
    fs::create_directories(fs::path(dir) / image_dir, ec);
    if (ec) throw IoError("cannot create image folder '" + (fs::path(dir) / image_dir).string() + "': " + ec.message());
  }
}

void RunOutput::write(std::int64_t step, double t, const Fields& fields, const std::vector<double>& phi,
                      const std::vector<std::uint8_t>& plate, std::int64_t damage_points) {
  if (fields_ && schedule_.snapshot_due(step)) fields_->snapshot(step, t, fields, phi);
  if (schedule_.image_due(step)) {
    const IndexedImage img = damage_image(model_, plate, damage_points, t, model_.scene.output.image_scale);
    write_png((fs::path(dir_) / image_dir / damage_image_name(t)).string(), img);
  }
}

void RunOutput::sample(const SeriesRow& row) {
  if (fields_) fields_->add_series(row);
}

void RunOutput::finish(bool complete, const std::string& error, const std::string& metrics_json) {
  if (fields_) fields_->finish(complete, error, metrics_json);
}

}  // namespace orthopd
