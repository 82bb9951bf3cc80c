// The sampling cadence of a run (docs/performance.md, "Sampling"; docs/model.md section 13):
// the crack metrics and a row of series.csv at every sample, the energies (the rows' kinetic
// and strain energy, the blow-up check) at the samples at least
// min_steps_between_energy_samples steps apart, and neither what a
// sample skips (the damage while no bond broke, the closing kick where nothing reads the
// velocities) nor that cadence changes a bit of the results. Counts, not times.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "orthopd/model/model.hpp"
#include "orthopd/observers/damage.hpp"
#include "orthopd/observers/energy.hpp"
#include "orthopd/observers/metrics.hpp"
#include "orthopd/solvers/run.hpp"
#include "../common/bitwise.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
namespace fs = std::filesystem;

namespace {

// The breaking plate (about 1.5 us to its first breaks) sampled every `sample_every` steps
// of 2e-8 s, to 5 us: 250 steps.
Scene plate_sampled_every(std::int64_t sample_every) {
  Scene s = scenes::breaking_plate();
  s.metrics.interval = double(sample_every) * *s.time.dt;
  s.time.end = 5e-6;
  return s;
}

std::string scratch(const char* what) {
  return (fs::temp_directory_path() / ("orthopd-" + std::string(what) + "-" + std::to_string(::getpid()))).string();
}

struct Counts {
  std::int64_t steps, recording_steps, energy_steps;
  std::size_t rows, rows_with_energies;
};

// The rows of series.csv, and those whose kinetic and strain energy were taken (not "nan").
void count_rows(const std::string& dir, Counts& c) {
  std::ifstream in(fs::path(dir) / "series.csv");
  std::string line;
  std::getline(in, line);  // the header
  c.rows = c.rows_with_energies = 0;
  while (std::getline(in, line)) {
    ++c.rows;
    c.rows_with_energies += line.find("nan") == std::string::npos;
  }
}

Counts written_run(std::int64_t sample_every) {
  Model m = build_model(plate_sampled_every(sample_every));
  RunOptions opt;
  opt.log = false;
  opt.out_dir = scratch("sampling");
  fs::remove_all(opt.out_dir);
  const RunResult r = run_model(m, opt);
  Counts c{r.steps, r.phases.recording_steps, r.phases.energy_steps, 0, 0};
  count_rows(opt.out_dir, c);
  fs::remove_all(opt.out_dir);
  return c;
}

}  // namespace

TEST(Sampling, EnergySamplesSpanAtLeastTenStepsInWholeIntervals) {
  static_assert(min_steps_between_energy_samples == 10);
  EXPECT_EQ(energy_sample_every(1), 10);
  EXPECT_EQ(energy_sample_every(2), 10);
  EXPECT_EQ(energy_sample_every(3), 12);
  EXPECT_EQ(energy_sample_every(7), 14);
  EXPECT_EQ(energy_sample_every(10), 10);  // the paper's dt: every sample
  EXPECT_EQ(energy_sample_every(25), 25);
}

TEST(Sampling, EverySampleRecordsAndEveryTenthStepTakesTheEnergies) {
  // Sampled every 2 steps: 125 samples and t = 0 record, each a row of series.csv; the
  // energies (the force passes that sum the strain energy, the rows' kinetic and strain
  // energy, t = 0's included) every 10 steps.
  const Counts c = written_run(2);
  EXPECT_EQ(c.steps, 250);
  EXPECT_EQ(c.recording_steps, 1 + 125);
  EXPECT_EQ(c.energy_steps, 25);
  EXPECT_EQ(c.rows, 1u + 125u);
  EXPECT_EQ(c.rows_with_energies, 1u + 25u);
}

TEST(Sampling, AtTenStepsPerIntervalEverySampleTakesTheEnergies) {
  // The paper scenes' cadence (1e-7 s at dt = 1e-8 s): a row of series.csv at every sample.
  const Counts c = written_run(10);
  EXPECT_EQ(c.recording_steps, 1 + 25);
  EXPECT_EQ(c.energy_steps, 25);
  EXPECT_EQ(c.rows, 1u + 25u);
  EXPECT_EQ(c.rows_with_energies, 1u + 25u);
}

TEST(Sampling, CrackMetricsAreThoseOfADamageComputedAtEverySample) {
  // A crack observer fed at every sample with the damage computed there, its searches made
  // at every one: the run's, which computes the damage only after bonds broke and samples
  // only then, finds the same times and counts.
  Model m = build_model(plate_sampled_every(2));
  CrackObserver every(m);
  std::vector<double> phi;
  std::int64_t samples = 0;
  const SampleHook hook = [&](double t, const Model& model, const Fields&) {
    compute_damage(model, phi);
    every.bonds_broke(t, model.bonds);  // as if a bond broke before each: every search runs
    every.sample(t, phi);
    ++samples;
  };
  RunOptions opt;
  opt.log = false;
  const RunResult r = run_model(m, opt, hook);
  EXPECT_EQ(samples, 1 + 125);
  ASSERT_TRUE(r.times.t_init.has_value());  // the plate breaks and its damage grows
  EXPECT_EQ(r.times.t_init, every.times().t_init);
  EXPECT_EQ(r.times.t_init_flaw, every.times().t_init_flaw);
  EXPECT_EQ(r.times.t_edge, every.times().t_edge);
  EXPECT_EQ(r.times.t_fail, every.times().t_fail);
  EXPECT_EQ(r.damage_points_final, every.damage_points(phi));
}

TEST(Sampling, PendingClosingKicksGiveTheBitsOfKicksAtEverySample) {
  // Without a hook the samples between energy samples leave their closing kick pending (no
  // one reads the velocities); a hook reads them at every sample, so each is done there.
  auto run = [](bool hooked) {
    Model m = build_model(plate_sampled_every(2));
    RunOptions opt;
    opt.log = false;
    opt.track_energy = true;
    const SampleHook hook = [](double, const Model&, const Fields&) {};
    return run_model(m, opt, hooked ? hook : SampleHook{});
  };
  const RunResult a = run(false), b = run(true);
  EXPECT_EQ(a.times.t_break, b.times.t_break);
  EXPECT_EQ(a.times.t_init, b.times.t_init);
  EXPECT_EQ(a.broken_bonds_final, b.broken_bonds_final);
  EXPECT_EQ(a.max_energy_ratio, b.max_energy_ratio);
  using test_support::same_bits;
  EXPECT_TRUE(same_bits(a.fields.ux, b.fields.ux));
  EXPECT_TRUE(same_bits(a.fields.uy, b.fields.uy));
  EXPECT_TRUE(same_bits(a.fields.vx, b.fields.vx));
  EXPECT_TRUE(same_bits(a.fields.vy, b.fields.vy));
}
