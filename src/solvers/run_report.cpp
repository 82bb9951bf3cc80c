#include "orthopd/solvers/run.hpp"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "orthopd/kernels/forces.hpp"
#include "orthopd/model/archive.hpp"
#include "orthopd/observers/energy.hpp"
#include "orthopd/observers/stability.hpp"
#include "solvers/run_report.hpp"

namespace orthopd {

namespace {

nlohmann::ordered_json optional_time(const std::optional<double>& t) {
  return t ? nlohmann::ordered_json(*t) : nlohmann::ordered_json(nullptr);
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

void PhaseTimes::visit(Archive& a) {
  a.field("forces", forces);
  a.field("integration", integration);
  a.field("damage", damage);
  a.field("observers", observers);
  a.field("energies", energies);
  a.field("energy_forces", energy_forces);
  a.field("closing_kicks", closing_kicks);
  a.field("energy_steps", energy_steps);
  a.field("recording_steps", recording_steps);
  a.field("output", output);
  a.field("communication", communication);
  a.field("halo", halo);
}

double PhaseTimes::energy_in_forces(std::int64_t steps) const {
  if (steps <= energy_steps || energy_steps == 0) return 0.0;
  const double plain_step = (forces - energy_forces) / double(steps - energy_steps);
  return std::max(0.0, energy_forces - double(energy_steps) * plain_step);
}

double PhaseTimes::sampling(std::int64_t steps) const {
  return damage + observers + energies + closing_kicks + energy_in_forces(steps);
}

std::string derived_json(const Model& m) {
  nlohmann::ordered_json d;
  d["points"] = m.lattice.size();
  d["lattice_sites"] = static_cast<std::int64_t>(m.lattice.nx) * m.lattice.ny;
  if (m.lattice.turned()) d["lattice_rotation_deg"] = m.lattice.rotation_deg;  // docs/model.md section 18
  d["bonds"] = m.bonds.pairs();
  d["bonds_cut_by_cracks"] = m.bonds.cut_by_cracks;
  d["family_offsets"] = m.stencil.size();
  d["horizon_m"] = m.stencil.delta;
  d["dt_crit_s"] = m.dt_crit;
  d["dt_s"] = m.dt;
  d["dt_over_dt_crit"] = m.dt / m.dt_crit;
  d["steps"] = m.steps;
  d["sample_every_steps"] = m.sample_every;
  d["energy_sample_every_steps"] = energy_sample_every(m.sample_every);  // series rows, blow-up check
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
                 {"per_bond_critical_stretch", m.kernel.per_bond_stretch},
                 {"per_bond_stiffness", m.kernel.per_bond_stiffness},
                 {"precision", m.kernel.single_bonds ? "mixed" : "double"}};
  if (!m.bonds.stiffness_scale.empty()) {
    // The surface correction's bond factors (docs/model.md section 17), over the bonds.
    double lo = 1, hi = 1;
    for (std::size_t i = 0; i < m.bonds.points; ++i)
      m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t) {
        lo = std::min(lo, m.bonds.stiffness_of(i, k));
        hi = std::max(hi, m.bonds.stiffness_of(i, k));
      });
    d["surface_factor_min"] = lo;
    d["surface_factor_max"] = hi;
  }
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
  nlohmann::ordered_json j;
  j["ranks"] = ranks;
  j["points"] = m.lattice.size();
  std::size_t max_ghosts = 0, max_points = 0;
  nlohmann::ordered_json per_rank = nlohmann::ordered_json::array();
  for (int r = 0; r < ranks; ++r) {
    const Decomposition d = decompose(m.bonds, ranks, r);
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
  // Every step: each ghost's displacement (2 doubles) in, and the reductions: the two
  // grips' exact force sums (exact_sum.hpp) and the broken pairs.
  const std::size_t exact = ExactSum::words * sizeof(std::int64_t);
  const std::size_t reductions = 2 * exact + 8;
  j["bytes_per_step_max"] = 16 * max_ghosts + reductions;
  j["ghosts_per_point_max"] = max_points ? double(max_ghosts) / double(max_points) : 0.0;
  // Every sampling step, no point gathered: the energies (two exact sums) and the damage
  // counts; after a bond broke, the ghosts' damage (a double each) and the two crack walks'
  // flags, a byte per ghost a round (docs/model.md section 20), counted for 8 rounds each:
  // a rank's round takes an eighth of its points, so a walk that exhausts one rank's part
  // takes 8 (one that crosses ranks takes more, one that ends early fewer).
  const std::size_t per_sample = 2 * exact + 4 * 8 + (8 + 2 * 8) * max_ghosts;
  j["bytes_per_sample"] = per_sample;
  j["sample_every_steps"] = m.sample_every;
  j["bytes_per_step_with_samples_max"] =
      double(16 * max_ghosts + reductions) + double(per_sample) / double(std::max<std::int64_t>(m.sample_every, 1));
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
  j["version"] = version();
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
  j["steps_opened_in_force_pass"] = steps_opened_in_force_pass(m.kernel, m.domain.distributed());
  j["max_energy_ratio"] = r.max_energy_ratio;
  j["wall_s"] = r.wall_s;
  j["loop_s"] = r.loop_s;
  j["bond_updates_per_s"] = r.bond_updates_per_s;
  j["peak_resident_bytes"] = r.peak_resident_bytes;
  j["phases_s"] = {{"forces", r.phases.forces},     {"integration", r.phases.integration},
                   {"damage", r.phases.damage},     {"observers", r.phases.observers},
                   {"energies", r.phases.energies}, {"output", r.phases.output}};
  // What sampling costs (docs/performance.md, "Sampling"), from the phases above: the closing
  // kicks are integration's, the strain energy in the force passes is the forces' (an
  // estimate: those passes' time less as many other steps').
  const PhaseTimes& p = r.phases;
  j["phases_s"]["sampling"] = {
      {"total", p.sampling(r.steps)},         {"share_of_loop", r.loop_s > 0 ? p.sampling(r.steps) / r.loop_s : 0.0},
      {"closing_kicks", p.closing_kicks},     {"energy_in_forces", p.energy_in_forces(r.steps)},
      {"recording_steps", p.recording_steps}, {"energy_steps", p.energy_steps}};
  if (m.domain.distributed()) {
    j["phases_s"]["communication"] = r.phases.communication;
    j["phases_s"]["halo_exchange"] = r.phases.halo;  // part of communication
  }
  return j.dump(2);
}

void print_run_summary(const Model& m, const RunResult& r) {
  const bool distributed = m.domain.distributed();
  const double total = r.phases.forces + r.phases.integration + r.phases.damage + r.phases.observers +
                       r.phases.energies + r.phases.output + r.phases.communication;
  std::printf("%s: %lld steps, %zu points, %zu bonds, %d threads, %s kernel", m.scene.name.c_str(),
              static_cast<long long>(r.steps), m.lattice.size(), m.bonds.pairs(), omp_get_max_threads(),
              to_string(m.kernel.isa));
  if (distributed) std::printf(", %d MPI ranks (%zu ghost points on rank 0)", m.domain.ranks, m.domain.ghosts());
  std::printf("\n");
  std::printf("  phase          time [s]   share\n");
  auto line = [&](const char* name, double s) {
    std::printf("  %-13s %9.3f  %5.1f %%\n", name, s, total > 0 ? 100.0 * s / total : 0.0);
  };
  line(steps_opened_in_force_pass(m.kernel, distributed) ? "forces, drift" : "forces", r.phases.forces);
  line("integration", r.phases.integration);
  line("damage", r.phases.damage);
  line("observers", r.phases.observers);
  line("energies", r.phases.energies);
  line("output", r.phases.output);
  if (distributed) {
    line("communication", r.phases.communication);
    std::printf("    halo exchange %7.3f  (part of communication)\n", r.phases.halo);
  }
  if (steps_opened_in_force_pass(m.kernel, distributed)) {
    std::printf("  (the force pass also kicks and moves the points and holds the grips)\n");
  }
  std::printf("  memory %.1f MB (%.1f B per bond), bond layout: %s%s, ", double(m.bytes()) / 1e6,
              double(m.bytes()) / double(std::max<std::size_t>(m.bonds.pairs(), 1)), bond_layout_name(m.kernel),
              m.kernel.single_bonds ? " in mixed precision" : "");
  const Lattice& lat = m.lattice;
  if (lat.strip_width >= lat.nx) {
    std::printf("points in rows\n");
  } else if (lat.strip_width > 0) {
    std::printf("points in %d column strips of %d columns\n", int((lat.nx + lat.strip_width - 1) / lat.strip_width),
                int(lat.strip_width));
  } else {
    std::printf("points in Morton order\n");
  }
  const double sampling = r.phases.sampling(r.steps);
  std::printf("  sampling %.3f s, %.1f %% of the loop (%lld recording steps; damage, observers, energies,\n"
              "    closing kicks %.3f s, strain energy in the force pass %.3f s)\n",
              sampling, r.loop_s > 0 ? 100.0 * sampling / r.loop_s : 0.0,
              static_cast<long long>(r.phases.recording_steps), r.phases.closing_kicks,
              r.phases.energy_in_forces(r.steps));
  std::printf("  time loop %.3f s, %.3f ms/step, %.3e bond updates/s\n", r.loop_s,
              1e3 * r.loop_s / std::max<std::int64_t>(r.steps, 1), r.bond_updates_per_s);
  std::fflush(stdout);
}

}  // namespace orthopd
