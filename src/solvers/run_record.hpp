#pragma once
// What the run loop has recorded so far, besides the state its components own (the
// integrator's, the crack observer's): carried through a checkpoint by visit().

#include <cstdint>
#include <vector>

#include "orthopd/model/archive.hpp"
#include "orthopd/observers/metrics.hpp"
#include "orthopd/output/field_output.hpp"
#include "orthopd/solvers/run.hpp"

namespace orthopd {

struct RunRecord {
  std::int64_t broken_bonds = 0;           // pairs broken so far
  std::int64_t next_damage_time = 0;       // the next of metrics.damage_at (sorted) to count
  std::int64_t damage_points_initial = 0;  // damage points at t = 0
  bool path_taken = false;                 // the crack path is taken at failure, or at the end
  CrackPath path;
  std::vector<DamageCount> damage_at;
  std::vector<SeriesRow> series;  // the rows of series.csv so far (a run that writes files)
  std::int64_t snapshots = 0;     // written to fields.h5 (set when a checkpoint is written)
  double max_energy_ratio = 0;    // the blow-up detector's largest reading (stability.hpp)
  // Wall-clock time (none of it is part of the results). earlier: the phase times when the
  // checkpoint was written, from which a resumed run's counters start (read by a resume
  // alone); earlier_loop_s, earlier_wall_s: the time loop's and the run's time before their
  // clocks last started (at a checkpoint), the earlier runs' included.
  PhaseTimes earlier;
  double earlier_loop_s = 0, earlier_wall_s = 0;

  void visit(Archive& a) {
    a.field("broken_bonds", broken_bonds);
    a.field("next_damage_time", next_damage_time);
    a.field("damage_points_initial", damage_points_initial);
    a.field("path_taken", path_taken);
    a.group("path", path);
    a.list("damage_at", damage_at);
    a.list("series", series);
    a.field("snapshots", snapshots);
    a.field("max_energy_ratio", max_energy_ratio);
    a.group("phases", earlier);
    a.field("loop_s", earlier_loop_s);
    a.field("wall_s", earlier_wall_s);
  }
};

}  // namespace orthopd
