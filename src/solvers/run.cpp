#include "orthopd/solvers/run.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <sys/resource.h>
#include <unistd.h>
#include <utility>

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/discretization/loading.hpp"
#include "orthopd/observers/stability.hpp"
#include "orthopd/output/checkpoint.hpp"
#include "orthopd/output/run_folder.hpp"
#include "orthopd/output/run_output.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/solvers/integrator.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"
#include "solvers/plate_gather.hpp"
#include "solvers/recorder.hpp"
#include "solvers/run_record.hpp"
#include "solvers/run_report.hpp"
#include "support/format_g.hpp"
#include "support/stopwatch.hpp"

namespace orthopd {

namespace {

// The progress line on a terminal: simulated time, steps/s, ETA, broken bonds.
class Progress {
 public:
  Progress(bool enabled, std::int64_t steps, double dt, std::int64_t first_step)
      : enabled_(enabled && ::isatty(2)),
        steps_(steps),
        first_(first_step),
        dt_(dt),
        start_(Clock::now()),
        last_(start_) {}
  void update(std::int64_t step, std::int64_t broken) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < 0.5 && step != steps_) return;
    last_ = now;
    const double elapsed = seconds_since(start_);
    const double rate = double(step - first_) / std::max(elapsed, 1e-9);
    std::fprintf(stderr, "\r  t = %7.3f us / %.3f us | %6.0f steps/s | ETA %5.1f s | broken bonds %lld   ",
                 step * dt_ * 1e6, steps_ * dt_ * 1e6, rate, (steps_ - step) / std::max(rate, 1e-9),
                 static_cast<long long>(broken));
    if (step == steps_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  std::int64_t steps_, first_;
  double dt_;
  Clock::time_point start_, last_;
};

// Checkpoints every this many steps (output.checkpoint_interval); 0: none but the one a
// stop writes.
std::int64_t checkpoint_every(const Model& m, bool writes) {
  if (!writes || !m.scene.output.checkpoint_interval) return 0;
  const double interval = *m.scene.output.checkpoint_interval;
  const std::int64_t every = std::llround(interval / m.dt);
  if (every < 1)
    throw InputError(m.scene.source_path + ": output.checkpoint_interval = " + format_g(interval, 17) +
                     " s is out of range: must be >= the time step dt = " + format_g(m.dt, 17) + " s");
  return every;
}

// This process's peak resident memory so far (bytes).
std::int64_t peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::int64_t(u.ru_maxrss) * 1024;  // kB on Linux
}

// The plate at t = 0: at rest (or in the strain-rate field of the loading), grips moved.
Fields initial_fields(const Model& m) {
  Fields f(m.lattice.size());
  if (m.scene.loading.mode == LoadMode::strain_rate) set_strain_rate_start(m.grips, m.lattice, f);
  m.grips.apply(0.0, f);
  return f;
}

// A run of the time loop, from the built model to the run folder. Its parts: the plate's
// fields, the crack observer, the integrator, the recorder of the sampling steps, the
// run's record and, on the root of a run that writes, its files.
class TimeLoop {
 public:
  TimeLoop(Model& m, const RunOptions& opt, const SampleHook& hook)
      : m_(m),
        opt_(opt),
        writes_(!opt.out_dir.empty()),
        files_(writes_ && Communicator::world().root()),
        checkpoint_path_(opt.out_dir + "/" + checkpoint_file_name),
        checkpoint_every_(checkpoint_every(m, writes_)),
        f_(initial_fields(m)),
        observer_(m),
        gather_(m, f_, phases_.communication),
        verlet_(m, f_, tracks_energy()),
        recorder_(m, f_, observer_, verlet_, gather_, record_, phases_, hook, writes_) {
    if (opt.resume && !writes_) throw InputError("a resumed run needs its run folder");
  }

  RunResult run() {
    const std::int64_t done = opt_.resume ? resume() : 0;
    if (files_) open_files();
    warn_unstable_dt();
    loop_start_ = Clock::now();
    std::string error;
    try {
      if (done == 0) recorder_.start();
      loop(done + 1);
      if (stopped_by_) error = stop_message();
    } catch (const NumericalError& e) {
      error = e.what();
    }
    return finish(error);
  }

 private:
  // The steps from `first` to the end or to a stop (step_: the step being done).
  void loop(std::int64_t first) {
    Progress progress(opt_.progress && Communicator::world().root(), m_.steps, m_.dt, first - 1);
    for (step_ = first; step_ <= m_.steps; ++step_) {
      const bool sampling = step_ % m_.sample_every == 0 || step_ == m_.steps;
      const double t = double(step_) * m_.dt;  // verlet.time() after the step
      const bool records = recorder_.records(step_, t, sampling);
      const bool energies = sampling && recorder_.energy_due(step_);
      const std::int64_t broke = verlet_.step(/*with_energy=*/energies && tracks_energy(),
                                              /*observed=*/records && recorder_.reads_velocities(step_, sampling));
      if (!verlet_.finite()) {
        step_ = verlet_.steps_done();  // a pending kick fails in the next step's pass
        recorder_.stop_non_finite(step_, verlet_.time());
      }
      if (broke > 0) recorder_.bonds_broke(t, broke);
      if (records) recorder_.record(t, sampling);
      progress.update(step_, record_.broken_bonds);
      if (step_ == m_.steps) return;
      if ((stopped_by_ = stop_signal()) != 0) return;
      if (checkpoint_every_ && step_ % checkpoint_every_ == 0) save_checkpoint(step_);
    }
  }

  bool tracks_energy() const { return writes_ || opt_.track_energy; }

  // A stop asked for by a signal, at the same step on every rank.
  int stop_signal() const {
    const int here = opt_.stop ? int(*opt_.stop) : 0;
    return m_.domain.distributed() ? Communicator::world().max(here) : here;
  }

  std::string stop_message() {
    std::string message = std::string("stopped by ") + signal_name(stopped_by_) + " at step " + std::to_string(step_) +
                          " (t = " + format_g(verlet_.time()) + " s)";
    if (!writes_) return message;
    save_checkpoint(step_);
    return message + "; checkpoint written: continue with orthopd run --resume " + opt_.out_dir;
  }

  // What a checkpoint holds: each part's own state, by name (checkpoint.hpp, archive.hpp).
  void visit_state(Archive& a) {
    const std::pair<const char*, FieldArray*> fields[] = {{"ux", &f_.ux}, {"uy", &f_.uy}, {"vx", &f_.vx},
                                                          {"vy", &f_.vy}, {"fx", &f_.fx}, {"fy", &f_.fy}};
    for (const auto& [name, field] : fields) a.per_point(name, *field);
    a.per_point("damage", recorder_.damage(), /*may_be_empty=*/true);
    a.bond_states("intact", m_.bonds);
    a.group("integrator", verlet_.state());
    a.group("observer", observer_.state());
    a.group("run", record_);
  }

  void save_checkpoint(std::int64_t step) {
    // A checkpoint holds whole steps: a closing half kick left pending is done first.
    if (!verlet_.complete_step()) recorder_.stop_non_finite(step, verlet_.time());
    gather_(PlateGather::bits | PlateGather::motion | PlateGather::forces);
    gather_.damage(recorder_.damage());
    if (!files_) return;
    const auto t0 = Clock::now();
    // The record as a run that continues from here needs it: the snapshots so far and the
    // time spent so far, the earlier runs' included.
    record_.snapshots = output_ ? static_cast<std::int64_t>(output_->snapshots()) : 0;
    record_.earlier = phases_so_far();
    restart_clocks(t0);
    series_->flush();
    write_checkpoint(checkpoint_path_, m_, step, [&](Archive& a) { visit_state(a); });
    phases_.output += seconds_since(t0);
  }

  // The loop's and the run's wall-clock time so far move into the record, and the clocks
  // count on from `now`: the record plus the clock is the time so far, at every moment.
  void restart_clocks(Clock::time_point now) {
    record_.earlier_loop_s += seconds_between(loop_start_, now);
    record_.earlier_wall_s += seconds_between(start_, now);
    loop_start_ = start_ = now;
  }

  // The checkpoint's state replaces the state at t = 0 (the observer was made from the
  // bonds at t = 0, as it needs); returns the step it continues after.
  std::int64_t resume() {
    const std::int64_t step = read_checkpoint(checkpoint_path_, m_, [&](Archive& a) { visit_state(a); });
    verlet_.force_seconds = record_.earlier.forces;
    verlet_.integration_seconds = record_.earlier.integration;
    verlet_.communication_seconds = record_.earlier.communication;
    verlet_.halo_seconds = record_.earlier.halo;
    verlet_.energy_force_seconds = record_.earlier.energy_forces;
    verlet_.closing_kick_seconds = record_.earlier.closing_kicks;
    verlet_.energy_steps = record_.earlier.energy_steps;
    phases_.damage += record_.earlier.damage;
    phases_.observers += record_.earlier.observers;
    phases_.recording_steps += record_.earlier.recording_steps;
    phases_.energies += record_.earlier.energies;
    phases_.output += record_.earlier.output;
    if (opt_.log && Communicator::world().root())
      std::printf("%s: resuming from %s after step %lld of %lld (t = %s us of %s us)\n", m_.scene.name.c_str(),
                  checkpoint_path_.c_str(), static_cast<long long>(step), static_cast<long long>(m_.steps),
                  format_g(double(step) * m_.dt * 1e6, 6).c_str(), format_g(double(m_.steps) * m_.dt * 1e6, 6).c_str());
    return step;
  }

  // The run folder (run_folder.hpp), its scene and derived values, the series so far and
  // the outputs the scene's [output] asks for.
  void open_files() {
    if (opt_.resume) {
      // The stopped run's metrics.json must not outlive the run that continues it.
      prepare_output_dir(opt_.out_dir);
      std::remove((opt_.out_dir + "/metrics.json").c_str());
    } else {
      start_run_folder(opt_.out_dir);
    }
    write_file_atomic(opt_.out_dir + "/scene.toml", to_toml(m_.scene));
    write_file_atomic(opt_.out_dir + "/derived.json", derived_json(m_) + "\n");
    series_ = std::make_unique<StreamingFile>(opt_.out_dir + "/series.csv");
    series_->write(series_header);
    for (const SeriesRow& row : record_.series) series_->write(series_line(row));
    const auto t0 = Clock::now();
    output_ =
        RunOutput::create(m_, opt_.out_dir, opt_.resume ? std::optional<std::size_t>(record_.snapshots) : std::nullopt);
    if (output_)
      for (const SeriesRow& row : record_.series) output_->sample(row);
    phases_.output += seconds_since(t0);
    recorder_.attach(series_.get(), output_.get());
  }

  void warn_unstable_dt() const {
    const std::string warning = unstable_dt_warning(m_);
    if (opt_.log && Communicator::world().root() && !warning.empty())
      std::fprintf(stderr, "orthopd: warning: %s\n", warning.c_str());
  }

  // The phase times of the run so far, the earlier ones of a resumed run included.
  PhaseTimes phases_so_far() const {
    PhaseTimes p = phases_;
    p.forces = verlet_.force_seconds;
    p.integration = verlet_.integration_seconds;
    p.communication = verlet_.communication_seconds + phases_.communication;
    p.halo = verlet_.halo_seconds;
    p.energy_forces = verlet_.energy_force_seconds;
    p.closing_kicks = verlet_.closing_kick_seconds;
    p.energy_steps = verlet_.energy_steps;
    return p;
  }

  RunResult finish(const std::string& error) {
    gather_(PlateGather::bits | PlateGather::motion | PlateGather::forces);  // every point, on every rank
    RunResult r;
    r.loop_s = record_.earlier_loop_s + seconds_since(loop_start_);
    r.phases = phases_so_far();
    r.steps = error.empty() ? m_.steps : step_;
    r.t_end = double(r.steps) * m_.dt;
    recorder_.results(r);
    r.bond_updates_per_s = r.loop_s > 0 ? double(m_.bonds.pairs()) * double(r.steps) / r.loop_s : 0.0;
    r.wall_s = record_.earlier_wall_s + seconds_since(start_);
    r.peak_resident_bytes = Communicator::world().gather_all({peak_resident_bytes()});
    if (files_) write_results(r, error);
    if (opt_.log && Communicator::world().root()) print_run_summary(m_, r);
    if (stopped_by_) throw Stopped(error);
    if (!error.empty()) throw NumericalError(error);
    r.fields = std::move(f_);
    return r;
  }

  // A failed run keeps its series and says in metrics.json that it is partial; metrics.json
  // is written last.
  void write_results(const RunResult& r, const std::string& error) {
    series_->commit();
    const std::string metrics = metrics_json(m_, r, error.empty(), error);
    if (output_) output_->finish(error.empty(), error, metrics);
    write_file_atomic(opt_.out_dir + "/metrics.json", metrics + "\n");
    if (error.empty()) std::remove(checkpoint_path_.c_str());  // complete: nothing to resume
  }

  static constexpr const char* series_header =
      "t,broken_bonds,damage_points,grip_force,kinetic_energy,strain_energy,grip_work\n";

  Model& m_;
  const RunOptions& opt_;
  const bool writes_, files_;
  const std::string checkpoint_path_;
  const std::int64_t checkpoint_every_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point loop_start_ = start_;
  PhaseTimes phases_;  // damage, output and communication; the integrator keeps its own
  RunRecord record_;
  Fields f_;
  CrackObserver observer_;
  PlateGather gather_;
  VelocityVerlet verlet_;
  Recorder recorder_;
  std::unique_ptr<StreamingFile> series_;
  std::unique_ptr<RunOutput> output_;
  std::int64_t step_ = 0;  // the step being done, or the last one
  int stopped_by_ = 0;
};

}  // namespace

RunResult run_model(Model& m, const RunOptions& opt, const SampleHook& hook) { return TimeLoop(m, opt, hook).run(); }

}  // namespace orthopd
