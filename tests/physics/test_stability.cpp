// The stability matrix (docs/stability.md) on small plates, and the blow-up detector of the
// run loop: a dt above dt_crit that blows up stops the run like a non-finite value does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "orthopd/model/model.hpp"
#include "orthopd/observers/energy.hpp"
#include "orthopd/observers/stability.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/solvers/stability_study.hpp"
#include "orthopd/support/errors.hpp"

using namespace orthopd;
namespace fs = std::filesystem;

namespace {

// Bounds of the stable runs (dt <= dt_crit), from the full factorial in docs/stability.md
// (python3 tools/make_stability.py); the measured worst case in the comments. Every kernel
// build gives the same bits, so these do not move between machines.
// Elastic run from random velocities: max |E - E0| / E0, Verlet's bounded energy error,
// largest for the stiffest fibers near their limit.
double drift_bound(double dt_over_crit) {
  if (dt_over_crit <= 0.5) return 0.1;  // measured 0.067
  if (dt_over_crit <= 0.9) return 0.5;  // measured 0.426
  return 0.7;                           // measured 0.619 at dt_crit
}
// Peak energy of the second half of the elastic run over the first: no growth.
constexpr double growth_bound = 1.05;  // measured 1.035 (E1/E2 = 1000, delta/dx = 5.015, at dt_crit)
// Breaking runs: energy held over energy given (the run loop stops a run above 2); above 1
// is integration error, largest where the 0.5 us ramp of the grips is only a few steps long.
constexpr double energy_ratio_bound = 1.5;  // measured 1.208 (E1/E2 = 1, delta/dx = 5.015, 0.9 dt_crit)

}  // namespace

// Each axis varied alone around a base case (10 cases), every dt of the axis for each: the
// full factorial (64 cases) is what tools/make_stability.py runs for docs/stability.md.
TEST(StabilityMatrix, NoBlowUpAtOrBelowDtCritAndTheThresholdIsAboveIt) {
  StabilityOptions o;
  o.bisection_tolerance = 0.01;
  const std::vector<StabilityCase> cases = stability_cases(o, StabilityCase{12.5, 5, 3.015});
  ASSERT_EQ(cases.size(), 10u);
  const std::vector<StabilityResult> results = run_stability_matrix(cases, o);
  std::printf("E1/E2      m  delta/dx  dt_crit [s]   drift(0.5..1.0)         E/budget(0.5..1.0)  broken(1.0)  "
              "threshold [dt_crit]\n");
  for (const StabilityResult& r : results) {
    SCOPED_TRACE("E1/E2 = " + std::to_string(r.c.stiffness_ratio) + ", m = " + std::to_string(r.c.weibull_m) +
                 ", delta/dx = " + std::to_string(r.c.horizon_ratio));
    double drift = 0, ratio = 0;
    std::size_t broken = 0;
    for (const StabilityRun& run : r.runs) {
      if (run.dt_over_crit > 1.0) continue;
      EXPECT_TRUE(run.elastic_finite) << run.dt_over_crit;
      EXPECT_FALSE(run.elastic_blew_up) << run.dt_over_crit;
      EXPECT_TRUE(run.breaking_finite) << run.dt_over_crit << ": " << run.breaking_error;
      EXPECT_EQ(run.breaking_error, "") << run.dt_over_crit;
      EXPECT_GT(run.broken_bonds, 0u) << run.dt_over_crit;  // the breaking run does break bonds
      EXPECT_LT(run.energy_drift, drift_bound(run.dt_over_crit)) << run.dt_over_crit;
      EXPECT_LT(run.energy_growth, growth_bound) << run.dt_over_crit;
      drift = std::max(drift, run.energy_drift);
      ratio = std::max(ratio, run.max_energy_ratio);
      broken = run.broken_bonds;
    }
    std::printf("%6g %6g %8g  %.4e   %.3e              %.4f              %6zu       %.3f .. %.3f\n",
                r.c.stiffness_ratio, r.c.weibull_m, r.c.horizon_ratio, r.dt_crit, drift, ratio, broken, r.stable_below,
                r.blows_up_at);
    EXPECT_LT(ratio, energy_ratio_bound);
    EXPECT_GT(ratio, 0.5);                                   // the breaking runs did receive energy through the grips
    EXPECT_GT(broken, r.c.horizon_ratio < 3 ? 100u : 500u);  // and a crack grew (measured >= 122)
    // Eq. 29 is safe: the measured threshold is at or above it.
    EXPECT_GE(r.stable_below, 1.0);
    EXPECT_GT(r.blows_up_at, r.stable_below);
    EXPECT_LE(r.blows_up_at - r.stable_below, o.bisection_tolerance * (1 + 1e-9));
    EXPECT_LT(r.blows_up_at, 2.0);  // and the bisection did find a blow-up (measured 1.12 .. 1.75)
  }
}

TEST(StabilityMatrix, WeibullShapeDoesNotChangeTheElasticRun) {
  // No bond breaks in the elastic run, so its critical stretches play no part: the energy
  // drift and the threshold are the same for every m, to the bit.
  StabilityOptions o;
  o.dt_factors = {1.0};
  o.elastic_steps = 500;
  o.bisection_steps = 300;
  o.bisection_tolerance = 0.05;
  o.breaking_end = 1e-6;
  const StabilityResult a = run_stability_case({12.5, 1, 3.015}, o);
  const StabilityResult b = run_stability_case({12.5, 100, 3.015}, o);
  EXPECT_EQ(a.runs[0].energy_drift, b.runs[0].energy_drift);
  EXPECT_EQ(a.blows_up_at, b.blows_up_at);
  EXPECT_GT(a.runs[0].energy_drift, 0.0);
}

namespace {
std::string scratch(const char* what) {
  return (fs::temp_directory_path() / ("orthopd-" + std::string(what) + "-" + std::to_string(::getpid()))).string();
}
}  // namespace

TEST(BlowUp, UnstableStepStopsTheRunWithStepPointAndCause) {
  // The breaking plate of the matrix at 2 dt_crit: energy grows from nothing, bonds break,
  // nothing goes NaN; the detector stops the run and the folder says it is partial.
  Scene s = stability_scene({1, 5, 3.015}, true);
  const double crit = build_model(s).dt_crit;
  s.time.dt = 2.0 * crit;
  s.time.allow_unstable_dt = true;
  s.metrics.interval = 5 * *s.time.dt;
  s.time.end = 400 * *s.time.dt;
  Model m = build_model(s);
  EXPECT_NE(derived_json(m).find("\"warnings\""), std::string::npos);
  RunOptions opt;
  opt.log = false;
  opt.out_dir = scratch("blow-up");
  fs::remove_all(opt.out_dir);
  std::string msg;
  try {
    run_model(m, opt);
    ADD_FAILURE() << "a run at 2 dt_crit must blow up";
  } catch (const NumericalError& e) {
    msg = e.what();
  }
  std::printf("%s\n", msg.c_str());
  EXPECT_EQ(msg.rfind("blow-up at step ", 0), 0u) << msg;
  EXPECT_NE(msg.find("fastest point "), std::string::npos) << msg;
  EXPECT_NE(msg.find(") m, "), std::string::npos) << msg;  // its coordinates
  EXPECT_NE(msg.find("likely cause: dt = 2 dt_crit is above the stable step"), std::string::npos) << msg;
  std::ifstream in(fs::path(opt.out_dir) / "metrics.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["status"], "partial");
  EXPECT_EQ(j["error"], msg);
  const std::int64_t steps = j["steps"];
  EXPECT_GT(steps, 0);
  EXPECT_LT(steps, 400);
  // Stopped at the energy sample that saw it: every 2 samples of 5 steps (energy.hpp).
  EXPECT_EQ(energy_sample_every(5), 10);
  EXPECT_EQ(steps % 10, 0);
  EXPECT_NE(msg.find("step " + std::to_string(steps) + " "), std::string::npos) << msg;
  // The series up to that sample is kept: its last row is the blown-up one.
  std::ifstream series(fs::path(opt.out_dir) / "series.csv");
  ASSERT_TRUE(series.good());
  std::string line, last;
  std::size_t rows = 0;
  std::getline(series, line);
  while (std::getline(series, line)) {
    last = line;
    ++rows;
  }
  EXPECT_EQ(rows, std::size_t(steps / 5 + 1));
  fs::remove_all(opt.out_dir);
}

TEST(BlowUp, StableRunAtDtCritIsNotStopped) {
  // The same plate at dt_crit runs to its end, and stays well inside the detector's factor.
  Scene s = stability_scene({1, 5, 3.015}, true);
  const double crit = build_model(s).dt_crit;
  s.time.dt = crit;
  s.metrics.interval = 5 * crit;
  s.time.end = 400 * crit;
  Model m = build_model(s);
  EXPECT_EQ(derived_json(m).find("\"warnings\""), std::string::npos);
  RunOptions opt;
  opt.log = false;
  opt.track_energy = true;
  const RunResult r = run_model(m, opt);
  EXPECT_EQ(r.steps, 400);
  EXPECT_GT(r.max_energy_ratio, 0.5);
  EXPECT_LT(r.max_energy_ratio, energy_ratio_bound);
}

TEST(BlowUp, EnergyCheck) {
  EXPECT_FALSE(energy_blew_up(1.0, 1.0));
  EXPECT_FALSE(energy_blew_up(blow_up_energy_factor * 1.0, 1.0));
  EXPECT_TRUE(energy_blew_up(blow_up_energy_factor * 1.0 + 1e-12, 1.0));
  EXPECT_FALSE(energy_blew_up(0.0, 0.0));   // a plate at rest
  EXPECT_TRUE(energy_blew_up(1e-30, 0.0));  // energy from nothing
  EXPECT_FALSE(energy_blew_up(NAN, 1.0));   // non-finite values are the other check's
}
