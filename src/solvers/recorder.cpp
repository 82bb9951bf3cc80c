#include "solvers/recorder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "orthopd/observers/damage.hpp"
#include "orthopd/observers/energy.hpp"
#include "orthopd/observers/stability.hpp"
#include "orthopd/output/damage_image.hpp"
#include "orthopd/support/errors.hpp"
#include "support/format_g.hpp"
#include "support/stopwatch.hpp"

namespace orthopd {

namespace {

// The point where a run went non-finite: the first (canonical order) with a non-finite
// displacement, which is where it started (its neighbours' displacements follow a step
// later), else the first with a non-finite velocity.
std::int32_t first_non_finite(const Model& m, const Fields& f) {
  for (std::int32_t i : m.lattice.canonical) {
    if (!std::isfinite(f.ux[i]) || !std::isfinite(f.uy[i])) return i;
  }
  for (std::int32_t i : m.lattice.canonical) {
    if (!std::isfinite(f.vx[i]) || !std::isfinite(f.vy[i])) return i;
  }
  return -1;
}

std::vector<double> sorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

std::string series_line(const SeriesRow& s) {
  std::ostringstream row;
  row.precision(10);
  row << s.t << ',' << s.broken_bonds << ',' << s.damage_points << ',' << s.grip_force << ',' << s.kinetic_energy << ','
      << s.strain_energy << ',' << s.grip_work << '\n';
  return row.str();
}

Recorder::Recorder(Model& m, Fields& f, CrackObserver& observer, VelocityVerlet& verlet, PlateGather& gather,
                   RunRecord& record, PhaseTimes& phases, const SampleHook& hook, bool writes)
    : m_(m),
      f_(f),
      observer_(observer),
      verlet_(verlet),
      gather_(gather),
      record_(record),
      phases_(phases),
      hook_(hook),
      writes_(writes),
      damage_times_(sorted(m.scene.metrics.damage_at)),
      energy_every_(energy_sample_every(m.sample_every)),
      schedule_(m),
      energy0_(gather.kinetic_energy() + verlet.strain_energy()) {
  record_.broken_bonds = static_cast<std::int64_t>(broken_pairs(m.bonds));
}

void Recorder::attach(StreamingFile* series, RunOutput* output) {
  series_ = series;
  output_ = output;
}

bool Recorder::records(std::int64_t step, double t, bool sampling) const {
  return sampling || damage_time_due(t) || (writes_ && schedule_.due(step));
}

bool Recorder::energy_due(std::int64_t step) const { return step % energy_every_ == 0 || step == m_.steps; }

bool Recorder::reads_velocities(std::int64_t step, bool sampling) const {
  return (sampling && (energy_due(step) || hook_)) || (writes_ && schedule_.due(step));
}

// Whether the step that ends at t reaches the next of the scene's damage times (on the
// nearest step).
bool Recorder::damage_time_due(double t) const {
  const auto next = static_cast<std::size_t>(record_.next_damage_time);
  return next < damage_times_.size() && damage_times_[next] <= t + 0.5 * m_.dt;
}

void Recorder::start() {
  record(0.0, true);
  record_.damage_points_initial = observer_.initial_damage_points();
}

void Recorder::record(double t, bool sampling) {
  const std::int64_t step = std::llround(t / m_.dt);
  ++phases_.recording_steps;
  const std::int64_t count = update_damage();
  // The damage, the counts and the crack metrics need only each rank's own points; a
  // snapshot takes every point's (its intact bonds read the bits), an image the pixels each
  // rank paints of its own.
  if (writes_ && schedule_.snapshot_due(step)) {
    gather_(PlateGather::bits | PlateGather::motion);
    gather_.damage(phi_);
  }
  std::vector<std::uint8_t> plate;
  if (writes_ && schedule_.image_due(step)) {
    const auto t1 = Clock::now();
    plate = plate_pixels(m_, phi_, m_.domain.point_begin, m_.domain.point_end, m_.scene.output.image_scale);
    phases_.output += seconds_since(t1);
    gather_.plate_image(plate);
  }
  auto t0 = Clock::now();
  count_damage(t, count);
  if (sampling) observe(t);
  phases_.observers += seconds_since(t0);
  const bool energies = sampling && energy_due(step);
  t0 = Clock::now();
  kinetic_ = energies ? gather_.kinetic_energy() : 0.0;
  phases_.energies += seconds_since(t0);
  if (sampling && series_) write_sample(t, count, energies);
  if (output_) {
    t0 = Clock::now();
    output_->write(step, t, f_, phi_, plate, count);
    phases_.output += seconds_since(t0);
  }
  if (energies) {
    t0 = Clock::now();
    check_blow_up(t, kinetic_);
    phases_.energies += seconds_since(t0);
  }
  if (sampling && hook_) hook_(t, m_, f_);
}

// The damage of the bonds as they are and its damage points, computed again only when a
// bond broke since the last time.
std::int64_t Recorder::update_damage() {
  if (record_.broken_bonds == damage_broken_) return damage_count_;
  const auto t0 = Clock::now();
  if (damage_broken_ < 0)
    // The first: every point's, from the bits every rank holds at the start of a run (at
    // t = 0, or read from a checkpoint); the crack observer keeps the damage points at t = 0.
    compute_damage(m_.kernel.isa, m_.bonds, m_.law, m_.damage_norm, phi_);
  else compute_damage(m_, phi_);
  phases_.damage += seconds_since(t0);
  const auto t1 = Clock::now();
  damage_count_ = observer_.damage_points(phi_);
  damage_broken_ = record_.broken_bonds;
  phases_.observers += seconds_since(t1);
  return damage_count_;
}

// The crack observer's sample, and the crack path at failure; none while no bond broke since
// the last (it would find what it found then).
void Recorder::observe(double t) {
  if (record_.broken_bonds == observed_broken_) return;  // the same on every rank: a sum
  observed_broken_ = record_.broken_bonds;
  observer_.sample(t, phi_);
  if (observer_.times().t_fail && !record_.path_taken) {
    record_.path = observer_.path(phi_);
    record_.path.at = t;
    record_.path_taken = true;
  }
}

// The damage points at the scene's times (metrics.damage_at) this step reaches.
void Recorder::count_damage(double t, std::int64_t count) {
  while (damage_time_due(t)) {
    record_.damage_at.push_back({t, count});
    ++record_.next_damage_time;
  }
}

// A row of the series at every sample; its kinetic and strain energy only at the energy
// samples (energy.hpp), NaN (written "nan") at the others, where they were not taken.
void Recorder::write_sample(double t, std::int64_t count, bool energies) {
  const auto t0 = Clock::now();
  const double none = std::numeric_limits<double>::quiet_NaN();
  const SeriesRow s{t,
                    record_.broken_bonds,
                    count,
                    verlet_.grip_force(),
                    energies ? kinetic_ : none,
                    energies ? verlet_.strain_energy() : none,
                    verlet_.grip_work()};
  series_->write(series_line(s));
  record_.series.push_back(s);
  if (output_) output_->sample(s);
  phases_.output += seconds_since(t0);
}

void Recorder::bonds_broke(double t, std::int64_t count) {
  record_.broken_bonds += count;
  observer_.bonds_broke(t, m_.bonds);
}

void Recorder::stop_non_finite(std::int64_t step, double t) {
  gather_(PlateGather::motion);
  const std::int32_t bad = first_non_finite(m_, f_);
  throw NumericalError("non-finite displacement or velocity at step " + std::to_string(step) + " (t = " + format_g(t) +
                       " s), point " + std::to_string(bad) + " at (" + format_g(m_.lattice.x[bad]) + ", " +
                       format_g(m_.lattice.y[bad]) + ") m; dt/dt_crit = " + format_g(m_.dt / m_.dt_crit, 4) +
                       "; likely cause: " + likely_cause(m_));
}

// The blow-up detector (stability.hpp), at sampling steps: the plate holding more energy
// than it was given. The strain energy is 0 in a run that does not track it, so the check
// then uses the kinetic energy alone, which is never larger.
void Recorder::check_blow_up(double t, double kinetic) {
  const double energy = kinetic + verlet_.strain_energy(), budget = energy0_ + verlet_.grip_work();
  if (budget > 0) record_.max_energy_ratio = std::max(record_.max_energy_ratio, energy / budget);
  if (!energy_blew_up(energy, budget)) return;
  gather_(PlateGather::motion);  // every rank finds the blow-up, from the same energies
  const std::int32_t fast = fastest_point(m_, f_);
  const std::int64_t step = std::llround(t / m_.dt);
  throw NumericalError("blow-up at step " + std::to_string(step) + " (t = " + format_g(t) + " s): the plate holds " +
                       format_g(energy, 4) + " J, more than " + format_g(blow_up_energy_factor, 2) + " x the " +
                       format_g(budget, 4) + " J it was given (energy at t = 0 + grip work); fastest point " +
                       std::to_string(fast) + " at (" + format_g(m_.lattice.x[fast]) + ", " +
                       format_g(m_.lattice.y[fast]) + ") m, " + format_g(std::hypot(f_.vx[fast], f_.vy[fast]), 4) +
                       " m/s; likely cause: " + likely_cause(m_));
}

void Recorder::results(RunResult& r) const {
  r.times = observer_.times();
  r.damage_at = record_.damage_at;
  r.damage_points_initial = record_.damage_points_initial;
  r.damage_points_final = phi_.empty() ? 0 : observer_.damage_points(phi_);
  r.broken_bonds_final = broken_pairs(m_.bonds);
  r.path = record_.path;
  if (!phi_.empty() && !record_.path_taken) {
    r.path = observer_.path(phi_);
    r.path.at = r.t_end;
  }
  r.max_energy_ratio = record_.max_energy_ratio;
}

}  // namespace orthopd
