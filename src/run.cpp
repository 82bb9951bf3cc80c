#include "orthopd/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "orthopd/atomic_file.hpp"
#include "orthopd/checkpoint.hpp"
#include "orthopd/communicator.hpp"
#include "orthopd/damage.hpp"
#include "orthopd/energy.hpp"
#include "orthopd/errors.hpp"
#include "orthopd/forces.hpp"
#include "orthopd/integrator.hpp"
#include "orthopd/run_folder.hpp"
#include "orthopd/run_output.hpp"
#include "orthopd/scene_loader.hpp"
#include "orthopd/stability.hpp"
#include "format_g.hpp"

namespace orthopd {

const char* revision() { return ORTHOPD_REVISION; }
const char* version() { return ORTHOPD_VERSION; }

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

nlohmann::ordered_json optional_time(const std::optional<double>& t) {
  return t ? nlohmann::ordered_json(*t) : nlohmann::ordered_json(nullptr);
}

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

class Progress {
 public:
  Progress(bool enabled, std::int64_t steps, double dt, std::int64_t first_step)
      : enabled_(enabled && ::isatty(2)), steps_(steps), first_(first_step), dt_(dt), start_(Clock::now()),
        last_(start_) {}
  void update(std::int64_t step, std::size_t broken) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < 0.5 && step != steps_) return;
    last_ = now;
    const double elapsed = seconds_since(start_);
    const double rate = double(step - first_) / std::max(elapsed, 1e-9);
    std::fprintf(stderr, "\r  t = %7.3f us / %.3f us | %6.0f steps/s | ETA %5.1f s | broken bonds %zu   ",
                 step * dt_ * 1e6, steps_ * dt_ * 1e6, rate, (steps_ - step) / std::max(rate, 1e-9), broken);
    if (step == steps_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  std::int64_t steps_, first_;
  double dt_;
  Clock::time_point start_, last_;
};

// One line of series.csv.
std::string series_line(const SeriesRow& s) {
  std::ostringstream row;
  row.precision(10);
  row << s.t << ',' << s.broken_bonds << ',' << s.damage_points << ',' << s.grip_force << ',' << s.kinetic_energy
      << ',' << s.strain_energy << ',' << s.grip_work << '\n';
  return row.str();
}

}  // namespace

const char* signal_name(int signal) {
  switch (signal) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

std::string scene_hash(const Scene& scene) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : physics_toml(scene)) {  // output options do not change results
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

std::string derived_json(const Model& m) {
  nlohmann::ordered_json d;
  d["points"] = m.lattice.size();
  d["lattice_sites"] = static_cast<std::int64_t>(m.lattice.nx) * m.lattice.ny;
  d["bonds"] = m.bonds.pairs();
  d["bonds_cut_by_cracks"] = m.bonds.cut_by_cracks;
  d["family_offsets"] = m.stencil.size();
  d["horizon_m"] = m.stencil.delta;
  d["dt_crit_s"] = m.dt_crit;
  d["dt_s"] = m.dt;
  d["dt_over_dt_crit"] = m.dt / m.dt_crit;
  d["steps"] = m.steps;
  d["sample_every_steps"] = m.sample_every;
  // Micromoduli in N/m^6 (force per volume, per unit stretch, per volume of the other end:
  // E / (h delta^3), law.hpp): c0 of the matrix without the kernel g(xi), c_a of the fibers;
  // S = sum |xi| w V over the fiber offsets, in m^4.
  d["c0_N_per_m6"] = m.law.c0;
  d["c_a_N_per_m6"] = m.law.c_a;
  d["fiber_offsets"] = m.law.fiber_offsets;
  d["fiber_sum_S_m4"] = m.law.fiber_sum;
  d["grip_points"] = {m.grips.negative.size(), m.grips.positive.size()};
  d["kernel"] = {{"isa", to_string(m.kernel.isa)},
                 {"bond_layout", bond_layout_name(m.kernel)},
                 {"point_order", point_order_name(m.lattice)},
                 {"strip_columns", m.lattice.strip_width},
                 {"contact", m.kernel.contact},
                 {"per_bond_critical_stretch", m.kernel.per_bond_stretch}};
  d["memory_bytes"] = m.bytes();
  d["peak_memory_bytes_estimate"] = m.peak_bytes();  // of `orthopd run`, a checkpoint included
  d["bond_bytes"] = m.bonds.bytes();
  d["bytes_per_bond"] = m.bonds.pairs() ? double(m.bytes()) / double(m.bonds.pairs()) : 0.0;
  d["neighbour_runs"] = m.bonds.run_fraction();  // share of vector loads that need no gather
  d["threads"] = omp_get_max_threads();
  const std::string warning = unstable_dt_warning(m);
  if (!warning.empty()) d["warnings"] = {warning};
  return d.dump(2);
}

std::string decomposition_json(const Model& m, int ranks) {
  const std::vector<std::int32_t> grip_points = m.grips.points();
  nlohmann::ordered_json j;
  j["ranks"] = ranks;
  j["points"] = m.lattice.size();
  std::size_t max_ghosts = 0, max_points = 0;
  nlohmann::ordered_json per_rank = nlohmann::ordered_json::array();
  for (int r = 0; r < ranks; ++r) {
    const Decomposition d = decompose(m.bonds, ranks, r, grip_points);
    std::size_t bonds = 0, sent = 0;
    for (std::size_t i = d.point_begin; i < d.point_end; ++i)
      m.bonds.for_each_bond(i, [&](std::size_t, std::int32_t) { ++bonds; });
    for (const Decomposition::Peer& p : d.peers) sent += p.send.size();
    const std::size_t points = d.point_end - d.point_begin;
    max_ghosts = std::max(max_ghosts, d.ghosts());
    max_points = std::max(max_points, points);
    per_rank.push_back({{"points", points},
                        {"bond_slots", bonds},
                        {"peers", d.peers.size()},
                        {"ghost_points", d.ghosts()},
                        {"sent_points", sent}});
  }
  // Every step: each ghost's displacement (2 doubles) in, the grip points' forces (2
  // doubles each) from every rank, and two or three 8-byte reductions.
  j["bytes_per_step_max"] = 16 * max_ghosts + 16 * grip_points.size();
  j["ghosts_per_point_max"] = max_points ? double(max_ghosts) / double(max_points) : 0.0;
  // Every sampling step, to every rank: each point's kinetic and strain energy (a run that
  // writes its series tracks both) and the bond bits; at an output step also u and v.
  const std::size_t per_sample = m.lattice.size() * 2 * sizeof(double) + m.bonds.intact.size();
  j["bytes_per_sample"] = per_sample;
  j["sample_every_steps"] = m.sample_every;
  j["bytes_per_step_with_samples_max"] =
      double(16 * max_ghosts + 16 * grip_points.size()) + double(per_sample) / double(std::max<std::int64_t>(m.sample_every, 1));
  j["bytes_per_output_step"] = m.lattice.size() * 4 * sizeof(double);
  j["per_rank"] = per_rank;
  return j.dump(2);
}

std::string metrics_json(const Model& m, const RunResult& r, bool complete, const std::string& error) {
  nlohmann::ordered_json j;
  j["complete"] = complete;
  j["status"] = complete ? "complete" : "partial";
  if (!error.empty()) j["error"] = error;
  j["scene"] = m.scene.name;
  j["scene_hash"] = scene_hash(m.scene);
  j["revision"] = revision();
  j["version"] = ORTHOPD_VERSION;
  j["t_break"] = optional_time(r.times.t_break);
  j["t_break_where"] = r.times.t_break ? nlohmann::ordered_json{r.times.break_where[0], r.times.break_where[1]}
                                       : nlohmann::ordered_json(nullptr);
  j["t_init"] = optional_time(r.times.t_init);
  j["t_init_flaw"] = optional_time(r.times.t_init_flaw);
  j["t_edge"] = optional_time(r.times.t_edge);
  j["t_fail"] = optional_time(r.times.t_fail);
  nlohmann::ordered_json at = nlohmann::ordered_json::array();
  for (const DamageCount& d : r.damage_at) at.push_back({{"t", d.t}, {"damage_points", d.count}});
  j["damage_points_at"] = at;
  j["damage_points_initial"] = r.damage_points_initial;
  j["damage_points_final"] = r.damage_points_final;
  j["broken_bonds_final"] = r.broken_bonds_final;
  j["crack_path"] = {{"at", r.path.at},
                     {"broken_by_stretch", r.path.broken_by_stretch},
                     {"direction_deg", r.path.direction_deg},
                     {"alignment", r.path.alignment},
                     {"damage_x_rms_m", r.path.damage_x_rms},
                     {"damage_y_rms_m", r.path.damage_y_rms}};
  j["points"] = m.lattice.size();
  j["bonds"] = m.bonds.pairs();
  j["dt"] = m.dt;
  j["dt_crit"] = m.dt_crit;
  j["sampling_interval"] = m.dt * double(m.sample_every);
  j["steps"] = r.steps;
  j["t_end"] = r.t_end;
  j["threads"] = omp_get_max_threads();
  if (m.domain.distributed()) j["ranks"] = m.domain.ranks;
  j["kernel"] = to_string(m.kernel.isa);
  // Whether phases_s.forces includes the steps' kicks and drifts (forces.hpp: StepOpening).
  j["steps_opened_in_force_pass"] = fuses_step_opening(m.kernel, m.domain.distributed());
  j["max_energy_ratio"] = r.max_energy_ratio;
  j["wall_s"] = r.wall_s;
  j["loop_s"] = r.loop_s;
  j["bond_updates_per_s"] = r.bond_updates_per_s;
  j["phases_s"] = {{"forces", r.phases.forces},
                   {"integration", r.phases.integration},
                   {"damage", r.phases.damage},
                   {"output", r.phases.output}};
  if (m.domain.distributed()) {
    j["phases_s"]["communication"] = r.phases.communication;
    j["phases_s"]["halo_exchange"] = r.phases.halo;  // part of communication
  }
  return j.dump(2);
}

RunResult run_model(Model& m, const RunOptions& opt, const SampleHook& hook) {
  const auto run_start = Clock::now();
  const std::size_t n = m.lattice.size();
  const double dt = m.dt;
  const bool writes = !opt.out_dir.empty();
  // A run spread over MPI ranks: every rank steps its own points and keeps the run's
  // bookkeeping from values gathered at the steps that record; only the root writes.
  const Communicator& world = Communicator::world();
  const Decomposition& domain = m.domain;
  const bool distributed = domain.distributed();
  const bool files = writes && world.root();
  const std::string checkpoint_path = opt.out_dir + "/" + RunCheckpoint::file_name;

  // Checkpoints: every checkpoint_every steps (0: none but the one a stop writes).
  std::int64_t checkpoint_every = 0;
  if (writes && m.scene.output.checkpoint_interval) {
    const double interval = *m.scene.output.checkpoint_interval;
    checkpoint_every = std::llround(interval / dt);
    if (checkpoint_every < 1)
      throw InputError(m.scene.source_path + ": output.checkpoint_interval = " + format_g(interval, 17) +
                       " s is out of range: must be >= the time step dt = " + format_g(dt, 17) + " s");
  }
  std::optional<RunCheckpoint> resumed;
  if (opt.resume) {
    if (!writes) throw InputError("a resumed run needs its run folder");
    resumed = read_checkpoint(checkpoint_path, m);
  }

  std::unique_ptr<StreamingFile> series;
  std::vector<SeriesRow> rows;  // the series so far, for checkpoints
  if (files) {
    if (resumed) {
      // The stopped run's metrics.json must not outlive the run that continues it.
      prepare_output_dir(opt.out_dir);
      std::remove((opt.out_dir + "/metrics.json").c_str());
    } else {
      start_run_folder(opt.out_dir);  // run_folder.hpp: one run per folder
    }
    write_file_atomic(opt.out_dir + "/scene.toml", to_toml(m.scene));
    write_file_atomic(opt.out_dir + "/derived.json", derived_json(m) + "\n");
    series = std::make_unique<StreamingFile>(opt.out_dir + "/series.csv");
    series->write("t,broken_bonds,damage_points,grip_force,kinetic_energy,strain_energy,grip_work\n");
    if (resumed) {
      rows = resumed->series;
      for (const SeriesRow& row : rows) series->write(series_line(row));
    }
  }

  RunResult r;
  std::unique_ptr<RunOutput> output;  // only what the scene's [output] asks for
  const OutputSchedule schedule(m);   // on every rank: the steps at which the root writes
  if (files) {
    const auto t0 = Clock::now();
    output = RunOutput::create(m, opt.out_dir,
                               resumed ? std::optional<std::size_t>(resumed->snapshots) : std::nullopt);
    if (output)
      for (const SeriesRow& row : rows) output->sample(row);
    r.phases.output += seconds_since(t0);
  }
  Fields& f = r.fields;
  f = Fields(n);
  if (m.scene.loading.mode == LoadMode::strain_rate) set_strain_rate_start(m.grips, m.lattice, f);
  m.grips.apply(0.0, f);

  CrackObserver observer(m);
  std::vector<double> phi;
  std::vector<double> damage_times = m.scene.metrics.damage_at;
  std::size_t next_damage_time = 0;
  std::sort(damage_times.begin(), damage_times.end());

  const bool track_energy = writes || opt.track_energy;
  VelocityVerlet verlet(m, f, track_energy);
  // What a rank takes from the others, only when a step needs it: the bits of their bonds
  // at every recording step (damage, metrics), their displacements and velocities at the
  // output steps and for failure messages, and their forces too for checkpoints and the
  // final state. The kinetic energy gathers one term per point.
  enum Gather : unsigned { bits = 1, motion = 2, forces = 4 };
  auto gather = [&](unsigned what) {
    if (!distributed) return;
    const auto t0 = Clock::now();
    if (what & motion)
      for (FieldArray* a : {&f.ux, &f.uy, &f.vx, &f.vy}) world.gather_points(domain, a->data());
    if (what & forces)
      for (FieldArray* a : {&f.fx, &f.fy}) world.gather_points(domain, a->data());
    if (what & bits) world.gather_tiles(domain, m.bonds.intact.data(), m.bonds.family);
    r.phases.communication += seconds_since(t0);
  };
  FieldArray kinetic_terms(distributed ? n : 0);
  auto plate_kinetic_energy = [&]() {
    if (!distributed) return kinetic_energy(m, f);
    kinetic_energy_terms(m, f, domain.point_begin, domain.point_end, kinetic_terms);
    const auto t0 = Clock::now();
    world.gather_points(domain, kinetic_terms.data());
    r.phases.communication += seconds_since(t0);
    return canonical_sum(m.lattice, kinetic_terms);  // kinetic_energy's bits
  };
  std::size_t broken_now = broken_pairs(m.bonds);
  std::string error;

  auto stop_non_finite = [&](std::int64_t at_step, double t) {
    gather(motion);
    const std::int32_t bad = first_non_finite(m, f);
    throw NumericalError("non-finite displacement or velocity at step " + std::to_string(at_step) +
                         " (t = " + format_g(t) + " s), point " + std::to_string(bad) + " at (" +
                         format_g(m.lattice.x[bad]) + ", " + format_g(m.lattice.y[bad]) +
                         ") m; dt/dt_crit = " + format_g(dt / m.dt_crit, 4) + "; likely cause: " +
                         likely_cause(m));
  };
  // The blow-up detector (stability.hpp), at sampling steps: the plate holding more energy
  // than it was given. The strain energy is 0 in a run that does not track it, so the check
  // then uses the kinetic energy alone, which is never larger.
  const double energy0 = kinetic_energy(m, f) + verlet.strain_energy();
  auto check_blow_up = [&](double t, double kinetic) {
    const double energy = kinetic + verlet.strain_energy(), budget = energy0 + verlet.grip_work();
    if (budget > 0) r.max_energy_ratio = std::max(r.max_energy_ratio, energy / budget);
    if (!energy_blew_up(energy, budget)) return;
    gather(motion);  // every rank finds the blow-up, from the same energies
    const std::int32_t fast = fastest_point(m, f);
    const std::int64_t at_step = std::llround(t / dt);
    throw NumericalError("blow-up at step " + std::to_string(at_step) + " (t = " + format_g(t) +
                         " s): the plate holds " + format_g(energy, 4) + " J, more than " +
                         format_g(blow_up_energy_factor, 2) + " x the " + format_g(budget, 4) +
                         " J it was given (energy at t = 0 + grip work); fastest point " + std::to_string(fast) +
                         " at (" + format_g(m.lattice.x[fast]) + ", " + format_g(m.lattice.y[fast]) + ") m, " +
                         format_g(std::hypot(f.vx[fast], f.vy[fast]), 4) + " m/s; likely cause: " + likely_cause(m));
  };
  bool path_taken = false;  // the crack path is taken at failure, or at the end
  auto record = [&](double t, bool sampling) {
    const std::int64_t step_now = std::llround(t / dt);
    gather(writes && schedule.due(step_now) ? bits | motion : bits);
    const auto t0 = Clock::now();
    compute_damage(m, phi);
    const std::int64_t count = observer.damage_points(phi);
    while (next_damage_time < damage_times.size() && damage_times[next_damage_time] <= t + 0.5 * dt) {
      r.damage_at.push_back({t, count});
      ++next_damage_time;
    }
    if (sampling) {
      observer.sample(t, phi);
      if (observer.times().t_fail && !path_taken) {
        r.path = observer.path(phi);
        r.path.at = t;
        path_taken = true;
      }
    }
    r.phases.damage += seconds_since(t0);
    const double kinetic = sampling ? plate_kinetic_energy() : 0.0;
    if (sampling && series) {
      const auto t1 = Clock::now();
      const SeriesRow s{t, static_cast<std::int64_t>(broken_now), count, verlet.grip_force(),
                        kinetic, verlet.strain_energy(), verlet.grip_work()};
      series->write(series_line(s));
      rows.push_back(s);
      if (output) output->sample(s);
      r.phases.output += seconds_since(t1);
    }
    if (output) {
      const auto t2 = Clock::now();
      output->write(step_now, t, f, phi);
      r.phases.output += seconds_since(t2);
    }
    if (sampling) check_blow_up(t, kinetic);
    if (sampling && hook) hook(t, m, f);
  };

  // Resuming: the state of the checkpoint's step replaces the state at t = 0 (the observer
  // was built from the bonds at t = 0, as it needs).
  double earlier_loop_s = 0, earlier_wall_s = 0;
  std::int64_t first_step = 1;
  if (resumed) {
    RunCheckpoint& c = *resumed;
    f = std::move(c.fields);
    m.bonds.intact = std::move(c.intact);
    phi = std::move(c.phi);
    verlet.restore(c.verlet);
    observer.restore(c.observer);
    broken_now = static_cast<std::size_t>(c.broken_bonds);
    next_damage_time = static_cast<std::size_t>(c.next_damage_time);
    r.damage_points_initial = c.damage_points_initial;
    path_taken = c.path_taken;
    r.path = c.path;
    r.damage_at = std::move(c.damage_at);
    verlet.force_seconds = c.phases.forces;
    verlet.integration_seconds = c.phases.integration;
    verlet.communication_seconds = c.phases.communication;
    verlet.halo_seconds = c.phases.halo;
    r.phases.damage += c.phases.damage;
    r.phases.output += c.phases.output;
    r.max_energy_ratio = c.max_energy_ratio;
    earlier_loop_s = c.loop_s;
    earlier_wall_s = c.wall_s;
    first_step = c.step + 1;
    resumed.reset();
    if (opt.log && world.root())
      std::printf("%s: resuming from %s after step %lld of %lld (t = %s us of %s us)\n", m.scene.name.c_str(),
                  checkpoint_path.c_str(), static_cast<long long>(first_step - 1), static_cast<long long>(m.steps),
                  format_g(double(first_step - 1) * dt * 1e6, 6).c_str(), format_g(double(m.steps) * dt * 1e6, 6).c_str());
  }
  const std::string warning = unstable_dt_warning(m);
  if (opt.log && world.root() && !warning.empty()) std::fprintf(stderr, "orthopd: warning: %s\n", warning.c_str());
  const auto loop_start = Clock::now();
  auto save_checkpoint = [&](std::int64_t at_step) {
    // A checkpoint holds whole steps: a closing half kick left pending is done first.
    if (!verlet.complete_step()) stop_non_finite(at_step, verlet.time());
    verlet.sync_bond_bits();
    gather(bits | motion | forces);
    if (!files) return;
    const auto t0 = Clock::now();
    RunCheckpoint c;
    c.version = ORTHOPD_VERSION;
    c.revision = revision();
    c.scene_hash = scene_hash(m.scene);
    c.scene_toml = to_toml(m.scene);
    c.step = at_step;
    c.verlet = verlet.state();
    c.observer = observer.state();
    c.broken_bonds = static_cast<std::int64_t>(broken_now);
    c.next_damage_time = static_cast<std::int64_t>(next_damage_time);
    c.damage_points_initial = r.damage_points_initial;
    c.path_taken = path_taken;
    c.path = r.path;
    c.damage_at = r.damage_at;
    c.series = rows;
    c.snapshots = output ? static_cast<std::int64_t>(output->snapshots()) : 0;
    c.max_energy_ratio = r.max_energy_ratio;
    c.phases = r.phases;
    c.phases.forces = verlet.force_seconds;
    c.phases.integration = verlet.integration_seconds;
    c.phases.communication = verlet.communication_seconds + r.phases.communication;
    c.phases.halo = verlet.halo_seconds;
    c.loop_s = earlier_loop_s + seconds_since(loop_start);
    c.wall_s = earlier_wall_s + seconds_since(run_start);
    series->flush();
    write_checkpoint(checkpoint_path, m, c, f, phi);  // f and phi by reference: no copy of the state
    r.phases.output += seconds_since(t0);
  };

  Progress progress(opt.progress && world.root(), m.steps, dt, first_step - 1);
  std::int64_t step = 0;
  int stopped_by = 0;
  try {
    if (first_step == 1) {
      record(0.0, true);
      r.damage_points_initial = observer.initial_damage_points();
    }
    for (step = first_step; step <= m.steps; ++step) {
      const bool sampling = step % m.sample_every == 0 || step == m.steps;
      const double t = double(step) * dt;  // verlet.time() after the step
      const bool damage_time = next_damage_time < damage_times.size() &&
                               damage_times[next_damage_time] <= t + 0.5 * dt;
      // Only the steps that record look at the velocities (kinetic energy, fields).
      const bool records = sampling || damage_time || (writes && schedule.due(step));
      const std::int64_t broke = verlet.step(/*with_energy=*/sampling && track_energy, /*observed=*/records);
      if (!verlet.finite()) {
        step = verlet.steps_done();  // a pending kick fails in the next step's pass
        stop_non_finite(step, verlet.time());
      }
      if (broke > 0) {
        broken_now += static_cast<std::size_t>(broke);
        // The first break is found among all bonds (the other ranks' bits too, once a run).
        if (!observer.times().t_break) {
          verlet.sync_bond_bits();
          gather(bits);
        }
        observer.bonds_broke(t, m.bonds);
      }
      if (records) record(t, sampling);
      progress.update(step, broken_now);
      if (step == m.steps) break;
      const int signal_here = opt.stop ? int(*opt.stop) : 0;
      const int signal = distributed ? world.max(signal_here) : signal_here;  // every rank stops at this step
      if (signal) {
        stopped_by = signal;
        break;
      }
      if (checkpoint_every && step % checkpoint_every == 0) save_checkpoint(step);
    }
    if (stopped_by) {
      error = std::string("stopped by ") + signal_name(stopped_by) + " at step " + std::to_string(step) +
              " (t = " + format_g(verlet.time()) + " s)";
      if (writes) {
        save_checkpoint(step);
        error += "; checkpoint written: continue with orthopd run --resume " + opt.out_dir;
      }
    } else {
      step = m.steps;
    }
  } catch (const NumericalError& e) {
    error = e.what();
  }

  verlet.sync_bond_bits();
  gather(bits | motion | forces);  // the final state of every point, on every rank
  r.loop_s = earlier_loop_s + seconds_since(loop_start);
  r.phases.forces = verlet.force_seconds;
  r.phases.integration = verlet.integration_seconds;
  r.phases.communication += verlet.communication_seconds;
  r.phases.halo = verlet.halo_seconds;
  r.steps = error.empty() ? m.steps : step;
  r.t_end = double(r.steps) * dt;
  r.times = observer.times();
  r.damage_points_final = phi.empty() ? 0 : observer.damage_points(phi);
  r.broken_bonds_final = broken_pairs(m.bonds);
  if (!phi.empty() && !path_taken) {
    r.path = observer.path(phi);
    r.path.at = r.t_end;
  }
  r.bond_updates_per_s = r.loop_s > 0 ? double(m.bonds.pairs()) * double(r.steps) / r.loop_s : 0.0;
  r.wall_s = earlier_wall_s + seconds_since(run_start);

  if (files) {
    // A failed run keeps its series and says in metrics.json that it is partial.
    series->commit();
    const std::string metrics = metrics_json(m, r, error.empty(), error);
    if (output) output->finish(error.empty(), error, metrics);
    write_file_atomic(opt.out_dir + "/metrics.json", metrics + "\n");
    if (error.empty()) std::remove(checkpoint_path.c_str());  // complete: nothing to resume
  }
  if (opt.log && world.root()) {
    const double total =
        r.phases.forces + r.phases.integration + r.phases.damage + r.phases.output + r.phases.communication;
    std::printf("%s: %lld steps, %zu points, %zu bonds, %d threads, %s kernel", m.scene.name.c_str(),
                static_cast<long long>(r.steps), n, m.bonds.pairs(), omp_get_max_threads(),
                to_string(m.kernel.isa));
    if (distributed) std::printf(", %d MPI ranks (%zu ghost points on rank 0)", domain.ranks, domain.ghosts());
    std::printf("\n");
    std::printf("  phase          time [s]   share\n");
    auto line = [&](const char* name, double s) {
      std::printf("  %-13s %9.3f  %5.1f %%\n", name, s, total > 0 ? 100.0 * s / total : 0.0);
    };
    const bool opened_in_force_pass = fuses_step_opening(m.kernel, distributed);
    line(opened_in_force_pass ? "forces, drift" : "forces", r.phases.forces);
    line("integration", r.phases.integration);
    line("damage", r.phases.damage);
    line("output", r.phases.output);
    if (distributed) {
      line("communication", r.phases.communication);
      std::printf("    halo exchange %7.3f  (part of communication)\n", r.phases.halo);
    }
    if (opened_in_force_pass) std::printf("  (the force pass also kicks and moves the points and holds the grips)\n");
    std::printf("  memory %.1f MB (%.1f B per bond), bond layout: %s, ", double(m.bytes()) / 1e6,
                double(m.bytes()) / double(std::max<std::size_t>(m.bonds.pairs(), 1)),
                bond_layout_name(m.kernel));
    const Lattice& lat = m.lattice;
    if (lat.strip_width >= lat.nx) {
      std::printf("points in rows\n");
    } else if (lat.strip_width > 0) {
      std::printf("points in %d column strips of %d columns\n", int((lat.nx + lat.strip_width - 1) / lat.strip_width),
                  int(lat.strip_width));
    } else {
      std::printf("points in Morton order\n");
    }
    std::printf("  time loop %.3f s, %.3f ms/step, %.3e bond updates/s\n", r.loop_s,
                1e3 * r.loop_s / std::max<std::int64_t>(r.steps, 1), r.bond_updates_per_s);
    std::fflush(stdout);
  }
  if (stopped_by) throw Stopped(error);
  if (!error.empty()) throw NumericalError(error);
  return r;
}

}  // namespace orthopd
