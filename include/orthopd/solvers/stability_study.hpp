#pragma once
// The stability matrix (docs/stability.md): small built-in scenes over the stiffness ratio
// E1/E2, the Weibull shape m and the horizon ratio, each run at dt = {0.5, 0.9, 1.0, 1.1}
// x dt_crit with the refusal overridden, plus a bisection of the dt at which the explicit
// step blows up. Shared by `orthopd stability` (which writes the JSON that
// tools/make_stability.py turns into docs/stability.md) and the physics tier.
//
// Per case and dt:
//  - elastic: a free plate (grips held, critical stretch 1000: no bond breaks) started with
//    random velocities, which excite every lattice mode, the fastest included; the energy
//    drift is max |E(t) - E(0)| / E(0) over the run (E = kinetic + strain), sampled every
//    10 steps, and its growth, the peak energy of the second half of the run over that of
//    the first (about 1 when stable: Verlet's energy oscillates but does not grow);
//  - breaking: the same plate with a central crack, pulled apart by its grips until bonds
//    break (Weibull critical stretch), run by run_model: non-finite values and the blow-up
//    detector of the run loop (stability.hpp) stop it.
// Threshold: the elastic run blows up when its energy exceeds growth_factor x E(0) (or goes
// non-finite) within `bisection_steps`; bisection in multiples of dt_crit. The factor is
// large because a stable mode near its limit swings: Verlet's measured energy of a mode
// reaches 1 / (1 - (omega dt / 2)^2) times its start, so a factor of 2 would call modes
// within a few percent of their limit unstable; an unstable one passes 1e4 in a few dozen
// steps.
inline constexpr double growth_factor = 1e4;

#include <optional>
#include <string>
#include <vector>

#include "orthopd/scene/scene.hpp"

namespace orthopd {

struct StabilityCase {
  double stiffness_ratio = 1;  // E1/E2; 1 is the improved-isotropic model (see the .cpp)
  double weibull_m = 2;
  double horizon_ratio = 3.015;
};

struct StabilityOptions {
  std::vector<double> stiffness_ratios{1, 12.5, 100, 1000};
  std::vector<double> weibull_ms{1, 2, 5, 100};
  std::vector<double> horizon_ratios{2.015, 3.015, 4.015, 5.015};
  std::vector<double> dt_factors{0.5, 0.9, 1.0, 1.1};
  int elastic_steps = 2000;            // steps of each elastic run
  int bisection_steps = 1000;          // steps of each bisection run
  double bisection_tolerance = 0.005;  // in dt_crit
  double breaking_end = 8e-6;          // s, simulated time of each breaking run
};

struct StabilityRun {
  double dt_over_crit = 0;
  // elastic free vibration
  bool elastic_finite = true;
  double energy_drift = 0;       // max |E - E0| / E0
  double energy_growth = 0;      // peak E of the second half of the run / of the first half
  bool elastic_blew_up = false;  // E > factor x E0 or non-finite
  // breaking run under the grips
  std::int64_t breaking_steps = 0;
  std::size_t broken_bonds = 0;
  double max_energy_ratio = 0;    // max over samples of E / (E0 + grip work)
  std::string breaking_error;     // empty: ran to its end; else the run loop's message
  bool breaking_finite = true;    // false: stopped as non-finite
  bool breaking_blew_up = false;  // stopped by the blow-up detector
};

struct StabilityResult {
  StabilityCase c;
  double dt_crit = 0;  // s
  std::vector<StabilityRun> runs;
  double stable_below = 0;  // largest dt / dt_crit measured stable in the bisection
  double blows_up_at = 0;   // smallest dt / dt_crit measured to blow up
  double seconds = 0;       // wall time of the case
};

// The plate of one case (exposed for tests): breaking = false gives the elastic plate.
Scene stability_scene(const StabilityCase& c, bool breaking);

StabilityResult run_stability_case(const StabilityCase& c, const StabilityOptions& options);

// The cases to run: every combination of the options' axes (no base: full factorial), or
// the base case and each axis varied alone around it.
std::vector<StabilityCase> stability_cases(const StabilityOptions& options,
                                           const std::optional<StabilityCase>& base = std::nullopt);

std::vector<StabilityResult> run_stability_matrix(const std::vector<StabilityCase>& cases,
                                                  const StabilityOptions& options, bool progress = false);

std::string stability_json(const StabilityOptions& options, const std::vector<StabilityResult>& results);

}  // namespace orthopd
