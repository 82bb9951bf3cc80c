// Dynamics tier: wave speed, energy balance, stability of the explicit step, and
// results that do not depend on thread count or storage order.
#include <gtest/gtest.h>

#include <cmath>
#include <omp.h>
#include <random>

#include "orthopd/model/model.hpp"
#include "orthopd/observers/energy.hpp"
#include "orthopd/solvers/integrator.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {

// First time the velocity of the lattice site (i, j) along y falls below -v/2: the
// front of the wave sent in by the bottom grip (which moves at -v).
struct Probe {
  std::int32_t point;
  double arrival = -1;
};

}  // namespace

TEST(Dynamics, PWaveArrivesAtTheSpeedFromD22) {
  // A wide flawless plate, loaded at top and bottom: near the middle of its width the
  // wave is plane, with speed sqrt(D22 / rho) (plane stress, nu = 1/3).
  Scene s = scenes::elastic_plate(80e-3, 40e-3, 0.25e-3);
  s.time.dt = 2e-8;
  s.time.end = 8e-6;
  Model m = build_model(s);
  Fields f(m.lattice.size());
  VelocityVerlet verlet(m, f);
  const double dx = s.lattice.dx;
  // Probes on the vertical centreline at y = -15 mm and y = -5 mm.
  const std::int32_t ic = m.lattice.nx / 2;
  auto site_y = [&](double y) { return static_cast<std::int32_t>(std::lround((y + 20e-3) / dx - 0.5)); };
  Probe near{m.lattice.find(ic, site_y(-15e-3))}, far{m.lattice.find(ic, site_y(-5e-3))};
  while (verlet.time() < s.time.end && far.arrival < 0) {
    verlet.step();
    for (Probe* p : {&near, &far}) {
      if (p->arrival < 0 && f.vy[p->point] < -0.5 * s.loading.velocity) p->arrival = verlet.time();
    }
  }
  ASSERT_GT(near.arrival, 0);
  ASSERT_GT(far.arrival, 0);
  const double distance = m.lattice.y[far.point] - m.lattice.y[near.point];
  const double speed = distance / (far.arrival - near.arrival);
  const double D22 = s.material.E2 / (1.0 - 1.0 / 9.0);
  const double expected = std::sqrt(D22 / s.material.rho);
  std::printf("P-wave: measured %.1f m/s, sqrt(D22/rho) = %.1f m/s (%+.2f %%)\n", speed, expected,
              100 * (speed - expected) / expected);
  EXPECT_NEAR(speed, expected, 0.05 * expected);  // the bound; measured -0.15 %
}

namespace {
// Kinetic + strain - work of the grips over 2000 steps at 0.8 dt_crit: the worst drift
// from its initial value over the largest grip work, printed with `what`.
double energy_drift_over_work(Scene s, const char* what) {
  s.time.dt = 0.8 * build_model(s).dt_crit;
  s.metrics.interval = *s.time.dt;
  Model m = build_model(s);
  Fields f(m.lattice.size());
  VelocityVerlet verlet(m, f);
  const double e0 = kinetic_energy(m, f) + strain_energy(m, f);
  double worst = 0, work = 0;
  for (int n = 0; n < 2000; ++n) {
    verlet.step();
    if (n % 50 == 49) {
      const double balance = kinetic_energy(m, f) + strain_energy(m, f) - verlet.grip_work() - e0;
      work = std::max(work, std::abs(verlet.grip_work()));
      worst = std::max(worst, std::abs(balance));
    }
  }
  EXPECT_GT(work, 0.0);
  std::printf("energy balance%s: worst drift %.3e J against %.3e J of grip work (%.4f %%)\n", what, worst, work,
              100 * worst / work);
  return work > 0 ? worst / work : INFINITY;
}
}  // namespace

TEST(Dynamics, EnergyIsConservedOver2000Steps) {
  // Kinetic + strain - work of the grips stays at its initial value.
  EXPECT_LT(energy_drift_over_work(scenes::elastic_plate(20e-3, 20e-3, 0.5e-3), ""),
            0.01);  // the bound; measured 1e-4 % of the grip work
}

TEST(Dynamics, EnergyIsConservedOnATurnedLattice) {
  // Fibers at 30 deg on the lattice turned with them: the grips pull along y, across the
  // lattice's rows. Measured 1e-4 % of the grip work, as on the axis-aligned lattice.
  EXPECT_LT(energy_drift_over_work(scenes::on_turned_lattice(scenes::elastic_plate(20e-3, 20e-3, 0.5e-3)),
                                   " on a turned lattice"),
            0.01);
}

TEST(Dynamics, EnergyIsConservedInMixedPrecision) {
  // Each bond in single precision, the sums and the state in double (docs/model.md section
  // 19): the balance, with the strain energy evaluated in double, holds to the same bound.
  Scene s = scenes::elastic_plate(20e-3, 20e-3, 0.5e-3);
  s.numerics.precision = Precision::mixed;
  EXPECT_LT(energy_drift_over_work(s, " in mixed precision"), 0.01);
  s = scenes::on_turned_lattice(s);
  s.material.surface_correction = SurfaceCorrection::energy;
  EXPECT_LT(energy_drift_over_work(s, " in mixed precision, turned lattice, surface correction"), 0.01);
}

TEST(Dynamics, EnergyIsConservedWithTheSurfaceCorrection) {
  // The strain energy scales each bond by its factor as the force does (docs/model.md
  // section 17), so the balance holds as without it.
  Scene s = scenes::elastic_plate(20e-3, 20e-3, 0.5e-3);
  s.material.surface_correction = SurfaceCorrection::energy;
  EXPECT_LT(energy_drift_over_work(s, " with the surface correction"), 0.01);
}

namespace {
// A free plate (grips at rest) with a random initial velocity field, which excites every
// lattice mode, the fastest included. Verlet's energy oscillates with the step (more so
// near dt_crit) but does not grow: the peak of the last 1,000 steps over the peak of the
// first 1,000 is ~1 when stable and explodes when not.
double free_vibration_energy_growth(double dt_over_crit, int steps) {
  Scene s = scenes::elastic_plate(15e-3, 15e-3, 0.5e-3);
  s.loading.velocity = 0.0;
  Model probe = build_model(s);
  s.time.dt = dt_over_crit * probe.dt_crit;
  s.time.allow_unstable_dt = dt_over_crit > 1.0;
  s.metrics.interval = *s.time.dt;
  Model m = build_model(s);
  Fields f(m.lattice.size());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> speed(0.0, 1.0);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f.vx[i] = speed(rng);
    f.vy[i] = speed(rng);
  }
  VelocityVerlet verlet(m, f);
  double first = 0, last = 0;
  for (int n = 0; n < steps; ++n) {
    verlet.step();
    if (n % 10 != 9) continue;
    const double e = kinetic_energy(m, f) + strain_energy(m, f);
    if (!std::isfinite(e)) return INFINITY;
    if (n < 1000) first = std::max(first, e);
    if (n >= steps - 1000) last = std::max(last, e);
  }
  return last / first;
}
}  // namespace

TEST(Stability, NinetyPercentOfDtCritRuns5000StepsWithoutGrowth) {
  const double growth = free_vibration_energy_growth(0.9, 5000);
  std::printf("0.9 dt_crit: peak energy of the last 1000 steps / first 1000 = %.6f\n", growth);
  EXPECT_LT(growth, 1.02);  // measured 0.988; an unstable step grows by orders of magnitude
}

TEST(Stability, DtAboveDtCritIsRefusedWithBothNumbers) {
  Scene s = scenes::elastic_plate();
  const double crit = build_model(s).dt_crit;
  s.time.dt = 1.5 * crit;
  try {
    build_model(s);
    FAIL() << "a dt above dt_crit must be refused";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("time.dt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dt_crit"), std::string::npos) << msg;
    char want[64];
    std::snprintf(want, sizeof want, "%.6g", 1.5 * crit);
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
    std::snprintf(want, sizeof want, "%.6g", crit);
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
  }
}

TEST(Stability, DtCritOfTheConcretePlate) {
  // Paper Eq. 29 for the section 6 plate; the paper's dt = 1e-8 s is well inside it.
  Scene s = scenes::elastic_plate(70e-3, 40e-3, 0.2e-3);
  const Model m = build_model(s);
  EXPECT_NEAR(m.dt_crit, 7.651e-8, 0.001e-8);
}

namespace {
RunResult run_quietly(Model& m) {
  RunOptions opt;
  opt.log = false;
  return run_model(m, opt);
}

// `turned`: orthotropic, fibers at 30 deg on the lattice turned with them (Weibull draws keyed
// by its own lattice coordinates).
Scene breaking_weibull_scene(bool turned = false) {
  Scene s = scenes::elastic_plate(20e-3, 12e-3, 0.25e-3);
  if (turned) s = scenes::on_turned_lattice(s);
  s.material.s_m0 = s.material.s_a0 = 0.004;
  s.material.weibull = Weibull{5.0, 42};
  s.holes.push_back({{0.0, 0.0}, 2e-3});
  s.cracks.push_back({{-6e-3, -1e-3}, {-4e-3, 1e-3}});
  s.loading.velocity = 20.0;
  s.contact.enabled = true;
  s.time.dt = 2e-8;
  s.time.end = 4e-6;
  s.metrics.damage_at = {3e-6};
  return s;
}

void expect_same(const RunResult& a, const RunResult& b, const Model& ma, const Model& mb) {
  ASSERT_TRUE(a.times.t_break.has_value());
  EXPECT_EQ(a.times.t_break, b.times.t_break);
  EXPECT_EQ(a.times.t_init, b.times.t_init);
  EXPECT_EQ(a.times.t_fail, b.times.t_fail);
  EXPECT_EQ(a.broken_bonds_final, b.broken_bonds_final);
  EXPECT_EQ(a.damage_points_final, b.damage_points_final);
  ASSERT_EQ(a.damage_at.size(), b.damage_at.size());
  for (std::size_t k = 0; k < a.damage_at.size(); ++k) EXPECT_EQ(a.damage_at[k].count, b.damage_at[k].count);
  // The crack path's sums, bit for bit (they once ran in storage order).
  EXPECT_EQ(a.path.broken_by_stretch, b.path.broken_by_stretch);
  EXPECT_EQ(a.path.direction_deg, b.path.direction_deg);
  EXPECT_EQ(a.path.alignment, b.path.alignment);
  EXPECT_EQ(a.path.damage_x_rms, b.path.damage_x_rms);
  EXPECT_EQ(a.path.damage_y_rms, b.path.damage_y_rms);
  EXPECT_EQ(a.max_energy_ratio, b.max_energy_ratio);
  // Fields compared point by point through the lattice site, bit for bit.
  for (std::size_t c = 0; c < ma.lattice.size(); ++c) {
    const std::int32_t i = ma.lattice.canonical[c], j = mb.lattice.canonical[c];
    ASSERT_EQ(a.fields.ux[i], b.fields.ux[j]);
    ASSERT_EQ(a.fields.uy[i], b.fields.uy[j]);
    ASSERT_EQ(a.fields.vx[i], b.fields.vx[j]);
    ASSERT_EQ(a.fields.vy[i], b.fields.vy[j]);
  }
}
}  // namespace

TEST(Reproducibility, BitwiseIdenticalForOneAndTwoThreads) {
  for (const bool turned : {false, true}) {
    SCOPED_TRACE(turned ? "turned lattice" : "axis-aligned lattice");
    const Scene s = breaking_weibull_scene(turned);
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    Model m1 = build_model(s);
    const RunResult one = run_quietly(m1);
    omp_set_num_threads(2);
    Model m2 = build_model(s);
    const RunResult two = run_quietly(m2);
    omp_set_num_threads(threads);
    ASSERT_GT(one.broken_bonds_final, 100u);
    expect_same(one, two, m1, m2);
  }
}

TEST(Reproducibility, BitwiseIdenticalForRepeatedRuns) {
  const Scene s = breaking_weibull_scene();
  Model first_model = build_model(s), second_model = build_model(s);
  const RunResult first = run_quietly(first_model), second = run_quietly(second_model);
  ASSERT_GT(first.broken_bonds_final, 100u);
  expect_same(first, second, first_model, second_model);
}

TEST(Reproducibility, BitwiseIdenticalForMortonRowMajorAndColumnStripStorage) {
  for (const bool turned : {false, true}) {
    SCOPED_TRACE(turned ? "turned lattice" : "axis-aligned lattice");
    const Scene s = breaking_weibull_scene(turned);
    Model morton = build_model(s, PointOrder::morton);
    Model rows = build_model(s, PointOrder::row_major);
    // Strips of 16 columns: many bonds cross a strip edge.
    Model strips = build_model(s, PointOrder::column_strips, best_isa(), 16);
    ASSERT_LT(strips.lattice.strip_width, strips.lattice.nx);
    ASSERT_EQ(morton.lattice.turned(), turned);
    const RunResult a = run_quietly(morton), b = run_quietly(rows), c = run_quietly(strips);
    ASSERT_GT(a.broken_bonds_final, 100u);
    expect_same(a, b, morton, rows);
    expect_same(a, c, morton, strips);
  }
}
