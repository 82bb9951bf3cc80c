#pragma once
// Stability of the explicit step: the warning for a dt above dt_crit, the blow-up
// detector of the run loop, and the likely cause named when a run stops.
//
// An unstable step does not go NaN quickly: energy is created from nothing, bonds break and
// pieces fly apart (docs/model.md section 12). What cannot happen in a stable run is the plate
// holding more energy than it was given: kinetic + strain energy never exceeds the energy at
// t = 0 plus the work of the grips (broken bonds only dissipate), up to the integration
// error. The detector stops a run when it holds more than blow_up_energy_factor times that,
// checked at the sampling steps only (one pass over the points; docs/stability.md).

#include <cstdint>
#include <string>

#include "orthopd/discretization/fields.hpp"
#include "orthopd/model/model.hpp"

namespace orthopd {

// Measured: the stable runs of the stability matrix stay below 1.21 times their energy
// budget (docs/stability.md); an unstable mode doubles its energy in a few steps once it
// shows.
inline constexpr double blow_up_energy_factor = 2.0;

// The warning a run with dt > dt_crit carries (log and derived.json); empty otherwise.
std::string unstable_dt_warning(const Model& model);

// "dt = 1.1 dt_crit is above the stable step ..." or, below dt_crit, what else may be.
std::string likely_cause(const Model& model);

// The energy check: true when energy (J) exceeds blow_up_energy_factor x budget (J, the
// energy at t = 0 plus the grip work). A run at rest (budget 0) holding energy blew up too.
inline bool energy_blew_up(double energy, double budget) {
  return energy > blow_up_energy_factor * (budget > 0 ? budget : 0.0);
}

// The fastest point (first in canonical order), where a blow-up shows most.
std::int32_t fastest_point(const Model& model, const Fields& fields);

}  // namespace orthopd
