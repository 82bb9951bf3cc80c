#pragma once
// What a run writes because its scene's [output] table asks for it: the field file
// (field_output.hpp) at the snapshot times and the damage images (damage_image.hpp) at the
// image times, in the run folder. The run loop asks OutputSchedule::due(step) and hands over the state
// at those steps; nothing here runs, and nothing is allocated, for a scene that asks for no
// output.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/output/field_output.hpp"

namespace orthopd {

// The steps at which the scene's [output] writes a snapshot or an image: every rank of a
// run knows them (they record at those steps), one writes.
struct OutputSchedule {
  explicit OutputSchedule(const Model& model);
  bool due(std::int64_t step) const;
  bool snapshot_due(std::int64_t step) const;
  bool image_due(std::int64_t step) const;
  std::vector<std::int64_t> snapshot_steps, image_steps;  // sorted, unique
};

class RunOutput {
 public:
  // Null when the scene asks for no output. A resumed run (resumed_snapshots: how many
  // snapshots its checkpoint counts) keeps that many of the snapshots in its fields.h5 and
  // continues the file; images already written stay.
  static std::unique_ptr<RunOutput> create(const Model& model, const std::string& dir,
                                           std::optional<std::size_t> resumed_snapshots = {});
  RunOutput(const Model& model, const std::string& dir, std::optional<std::size_t> resumed_snapshots = {});

  // Writes what is due at step (time t), nothing when nothing is: the snapshot from every
  // point's fields and damage phi, the image from the plate's pixels (plate_pixels, over
  // every rank's points) and the damage points.
  void write(std::int64_t step, double t, const Fields& fields, const std::vector<double>& phi,
             const std::vector<std::uint8_t>& plate, std::int64_t damage_points);
  // Every sample of the time series (kept for the field file).
  void sample(const SeriesRow& row);
  void finish(bool complete, const std::string& error, const std::string& metrics_json);
  std::size_t snapshots() const { return fields_ ? fields_->snapshots() : 0; }

  static constexpr const char* image_dir = "images";

 private:
  const Model& model_;
  std::string dir_;
  std::unique_ptr<FieldFile> fields_;
  OutputSchedule schedule_;
};

}  // namespace orthopd
