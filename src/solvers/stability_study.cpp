#include "orthopd/solvers/stability_study.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <nlohmann/json.hpp>

#include "orthopd/model/model.hpp"
#include "orthopd/observers/energy.hpp"
#include "orthopd/observers/stability.hpp"
#include "orthopd/solvers/integrator.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "support/stopwatch.hpp"

namespace orthopd {

namespace {

// Energy of the free vibration is sampled every this many steps.
constexpr int energy_every = 10;

// The model of a case at dt = factor x dt_crit, the refusal overridden above 1.
Model model_at(Scene s, double factor, double dt_crit, int sample_steps) {
  s.time.dt = factor * dt_crit;
  s.time.allow_unstable_dt = factor > 1.0;
  s.metrics.interval = sample_steps * *s.time.dt;
  return build_model(s);
}

struct Vibration {
  bool finite = true;
  bool blew_up = false;
  double drift = 0;
  double growth = 0;  // peak energy of the second half of the run over that of the first
};

// Free vibration from random velocities (every mode excited): energy drift, and whether the
// energy grew past the blow-up factor.
Vibration free_vibration(const Scene& s, double factor, double dt_crit, int steps) {
  Scene free = s;
  free.time.end = (steps + 1) * factor * dt_crit;
  Model m = model_at(free, factor, dt_crit, 1);
  Fields f(m.lattice.size());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> speed(0.0, 1.0);  // m/s
  for (std::int32_t i : m.lattice.canonical) {
    f.vx[i] = speed(rng);
    f.vy[i] = speed(rng);
  }
  VelocityVerlet verlet(m, f, /*track_energy=*/true);
  const double e0 = kinetic_energy(m, f) + verlet.strain_energy();
  Vibration v;
  double peak_first = 0, peak_second = 0;
  for (int n = 1; n <= steps; ++n) {
    const bool sample = n % energy_every == 0;
    verlet.step(/*with_energy=*/sample);
    if (!verlet.finite()) {
      v.finite = false;
      v.blew_up = true;
      return v;
    }
    if (!sample) continue;
    const double e = kinetic_energy(m, f) + verlet.strain_energy();
    if (!std::isfinite(e)) {
      v.finite = false;
      v.blew_up = true;
      return v;
    }
    v.drift = std::max(v.drift, std::abs(e - e0) / e0);
    double& peak = 2 * n <= steps ? peak_first : peak_second;
    peak = std::max(peak, e);
    if (e > growth_factor * e0) {
      v.blew_up = true;
      return v;
    }
  }
  v.growth = peak_second / peak_first;
  return v;
}

}  // namespace

// E1/E2 = 1 is the improved-isotropic model: the orthotropic micromodulus with E1 = E2 is
// its c0 = 315 E / (8 pi h delta^3) and the fiber part c_a vanishes, while the orthotropic
// model refuses E1 <= E2 (material.E1 must be the stiffer fiber direction).
Scene stability_scene(const StabilityCase& c, bool breaking) {
  Scene s;
  s.name = "stability";
  s.source_path = "(stability matrix)";
  s.plate = {12e-3, 12e-3, 1e-3};  // 24 x 24 points
  s.lattice = {0.5e-3, c.horizon_ratio};
  Material& mat = s.material;
  mat.E2 = 8.6e9;
  mat.E1 = c.stiffness_ratio * mat.E2;
  mat.model = c.stiffness_ratio > 1 ? MaterialModel::improved_orthotropic : MaterialModel::improved_isotropic;
  mat.theta_deg = 0;  // fibers along x, the plate pulled along y: the matrix carries the load
  mat.rho = 1800;
  mat.weibull = Weibull{c.weibull_m, 1};
  s.loading.grips = Grips::top_bottom;
  s.time.end = 1e-6;
  s.metrics.interval = 1e-7;
  if (breaking) {
    // A crack that grows over the run (on the isotropic plate: 150 bonds cut, 1,400 broken
    // after 8 us); faster grips or weaker bonds tear the grip layers off at once instead.
    mat.s_m0 = mat.s_a0 = 0.003;
    s.cracks.push_back({{-2e-3, 0.0}, {2e-3, 0.0}});
    s.loading.velocity = 5.0;
    s.loading.ramp = 0.5e-6;
    s.contact.enabled = true;
  } else {
    mat.s_m0 = mat.s_a0 = 1000.0;  // no bond breaks
    s.loading.velocity = 0.0;      // grips hold their layers
    s.contact.enabled = false;
  }
  return s;
}

StabilityResult run_stability_case(const StabilityCase& c, const StabilityOptions& o) {
  const auto start = Clock::now();
  StabilityResult r;
  r.c = c;
  const Scene elastic = stability_scene(c, false);
  Scene breaking = stability_scene(c, true);
  r.dt_crit = build_model(elastic).dt_crit;

  double stable = 0, unstable = 0;  // bracket of the threshold, in dt_crit
  for (double factor : o.dt_factors) {
    StabilityRun run;
    run.dt_over_crit = factor;
    const Vibration v = free_vibration(elastic, factor, r.dt_crit, o.elastic_steps);
    run.elastic_finite = v.finite;
    run.elastic_blew_up = v.blew_up;
    run.energy_drift = v.drift;
    run.energy_growth = v.growth;
    if (!v.blew_up) stable = std::max(stable, factor);
    if (v.blew_up && (unstable == 0 || factor < unstable)) unstable = factor;

    // The breaking run samples every 5 steps, as often as the paper scenes (0.1 us at 1e-8 s
    // is 10 steps) or more.
    const double dt = factor * r.dt_crit;
    breaking.time.end = std::ceil(o.breaking_end / (5 * dt)) * 5 * dt * (1 + 1e-12);
    Model m = model_at(breaking, factor, r.dt_crit, 5);
    RunOptions opt;
    opt.log = false;
    opt.track_energy = true;
    try {
      const RunResult res = run_model(m, opt);
      run.breaking_steps = res.steps;
      run.broken_bonds = res.broken_bonds_final - m.bonds.cut_by_cracks;
      run.max_energy_ratio = res.max_energy_ratio;
    } catch (const NumericalError& e) {
      run.breaking_error = e.what();
      run.breaking_blew_up = run.breaking_error.rfind("blow-up", 0) == 0;
      run.breaking_finite = run.breaking_blew_up;
    }
    r.runs.push_back(run);
  }

  // Bracket, then bisect, the elastic blow-up threshold.
  if (unstable == 0) {
    unstable = stable;
    do {
      stable = unstable;
      unstable *= 1.5;
    } while (!free_vibration(elastic, unstable, r.dt_crit, o.bisection_steps).blew_up && unstable < 64);
  }
  while (unstable - stable > o.bisection_tolerance) {
    const double mid = 0.5 * (stable + unstable);
    (free_vibration(elastic, mid, r.dt_crit, o.bisection_steps).blew_up ? unstable : stable) = mid;
  }
  r.stable_below = stable;
  r.blows_up_at = unstable;
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

std::vector<StabilityCase> stability_cases(const StabilityOptions& o, const std::optional<StabilityCase>& base) {
  std::vector<StabilityCase> out;
  if (!base) {
    for (double ratio : o.stiffness_ratios)
      for (double m : o.weibull_ms)
        for (double h : o.horizon_ratios) out.push_back({ratio, m, h});
    return out;
  }
  out.push_back(*base);
  auto vary = [&](const std::vector<double>& values, double StabilityCase::*axis) {
    for (double v : values) {
      if (v == (*base).*axis) continue;
      StabilityCase c = *base;
      c.*axis = v;
      out.push_back(c);
    }
  };
  vary(o.stiffness_ratios, &StabilityCase::stiffness_ratio);
  vary(o.weibull_ms, &StabilityCase::weibull_m);
  vary(o.horizon_ratios, &StabilityCase::horizon_ratio);
  return out;
}

std::vector<StabilityResult> run_stability_matrix(const std::vector<StabilityCase>& cases, const StabilityOptions& o,
                                                  bool progress) {
  std::vector<StabilityResult> out;
  for (const StabilityCase& c : cases) {
    out.push_back(run_stability_case(c, o));
    if (progress) {
      const StabilityResult& r = out.back();
      std::fprintf(stderr, "E1/E2 = %g, m = %g, delta/dx = %g: blows up at %.4f dt_crit (%.1f s)\n", c.stiffness_ratio,
                   c.weibull_m, c.horizon_ratio, r.blows_up_at, r.seconds);
    }
  }
  return out;
}

std::string stability_json(const StabilityOptions& o, const std::vector<StabilityResult>& results) {
  nlohmann::ordered_json j;
  j["revision"] = revision();
  j["blow_up_energy_factor"] = blow_up_energy_factor;
  j["growth_factor"] = growth_factor;
  j["elastic_steps"] = o.elastic_steps;
  j["bisection_steps"] = o.bisection_steps;
  j["bisection_tolerance"] = o.bisection_tolerance;
  j["breaking_end_s"] = o.breaking_end;
  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (const StabilityResult& r : results) {
    nlohmann::ordered_json c;
    c["stiffness_ratio"] = r.c.stiffness_ratio;
    c["weibull_m"] = r.c.weibull_m;
    c["horizon_ratio"] = r.c.horizon_ratio;
    c["dt_crit_s"] = r.dt_crit;
    c["stable_below"] = r.stable_below;
    c["blows_up_at"] = r.blows_up_at;
    c["seconds"] = r.seconds;
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (const StabilityRun& run : r.runs) {
      runs.push_back({{"dt_over_crit", run.dt_over_crit},
                      {"elastic_finite", run.elastic_finite},
                      {"elastic_blew_up", run.elastic_blew_up},
                      {"energy_drift", run.energy_drift},
                      {"energy_growth", run.energy_growth},
                      {"breaking_steps", run.breaking_steps},
                      {"broken_bonds", run.broken_bonds},
                      {"max_energy_ratio", run.max_energy_ratio},
                      {"breaking_finite", run.breaking_finite},
                      {"breaking_blew_up", run.breaking_blew_up},
                      {"breaking_error", run.breaking_error}});
    }
    c["runs"] = runs;
    cases.push_back(c);
  }
  j["cases"] = cases;
  return j.dump(2);
}

}  // namespace orthopd
