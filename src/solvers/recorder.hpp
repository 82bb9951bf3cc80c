#pragma once
// The recording step of a run: the damage, the crack observer, the damage counts at the
// scene's times, a row of the series, the snapshots and images due, the blow-up check and
// the test hook. The run loop asks which steps record and calls record() at them.

#include <cstdint>
#include <vector>

#include "orthopd/observers/metrics.hpp"
#include "orthopd/output/run_output.hpp"
#include "orthopd/solvers/integrator.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "solvers/plate_gather.hpp"
#include "solvers/run_record.hpp"

namespace orthopd {

// One line of series.csv.
std::string series_line(const SeriesRow& row);

class Recorder {
 public:
  // writes: the run writes a run folder (on every rank of a run on several: their steps
  // must agree); the files themselves are attached on the root by attach().
  // The observer was made from the bonds at t = 0, before the integrator's first forces.
  Recorder(Model& m, Fields& f, CrackObserver& observer, VelocityVerlet& verlet, PlateGather& gather, RunRecord& record,
           PhaseTimes& phases, const SampleHook& hook, bool writes);

  void attach(StreamingFile* series, RunOutput* output);

  // Whether the step (at time t, a sampling step or not) records: the damage, the crack
  // metrics, the damage counts, the outputs due.
  bool records(std::int64_t step, double t, bool sampling) const;
  // Whether a sampling step takes the energies (series.csv's kinetic and strain energy, the
  // blow-up check):
  // every energy_sample_every(sample_every) steps and at the last (energy.hpp).
  bool energy_due(std::int64_t step) const;
  // Whether a recording step looks at the velocities: the energies, the fields output due and
  // the test hook do; the damage and the crack metrics do not.
  bool reads_velocities(std::int64_t step, bool sampling) const;
  void record(double t, bool sampling);
  // The state at t = 0, recorded before the first step.
  void start();
  // `count` bonds broke by stretch in the step that ended at t.
  void bonds_broke(double t, std::int64_t count);
  // Stops the run with the first point that went non-finite (NumericalError).
  [[noreturn]] void stop_non_finite(std::int64_t step, double t);
  // The crack metrics of the run so far into r.
  void results(RunResult& r) const;

  std::vector<double>& damage() { return phi_; }

 private:
  bool damage_time_due(double t) const;
  std::int64_t update_damage();
  void count_damage(double t, std::int64_t count);
  void observe(double t);
  void write_sample(double t, std::int64_t count, bool energies);
  void check_blow_up(double t, double kinetic);

  Model& m_;
  Fields& f_;
  CrackObserver& observer_;
  VelocityVerlet& verlet_;
  PlateGather& gather_;
  RunRecord& record_;
  PhaseTimes& phases_;
  const SampleHook& hook_;
  const bool writes_;
  std::vector<double> phi_;  // damage of the last recording step; empty before
  // The damage and the crack metrics read only the bonds' bits, and a bond never heals: with
  // no bond broken since they last looked (the broken pairs then, -1: not yet) the damage
  // and its count are as they were, and a crack observer's sample would change nothing.
  std::int64_t damage_broken_ = -1, observed_broken_ = -1;
  std::int64_t damage_count_ = 0;     // damage points of phi_
  double kinetic_ = 0;                // J, at the last energy sample
  std::vector<double> damage_times_;  // metrics.damage_at, sorted
  const std::int64_t energy_every_;   // steps between energy samples
  const OutputSchedule schedule_;     // on every rank: the steps at which the root writes
  const double energy0_;              // the plate's energy at t = 0, for the blow-up check
  StreamingFile* series_ = nullptr;
  RunOutput* output_ = nullptr;
};

}  // namespace orthopd
