// The per-point vector kernels open each step in their force pass (forces.hpp:
// StepOpening): kick, drift and grips point by point, ahead of the bonds that read them.
// Against the scalar reference, which opens steps in the integrator's own loops, every
// field, bit and integral must be the same bits after steps that break bonds, push points
// into contact and move the grips along a ramp, in every storage order and on 1 to 3
// threads (whose ranges' edges the kernel opens before the others), on the axis-aligned
// lattice and on one turned with the fibers, in double and in mixed precision.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>


#include "orthopd/kernels/forces.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/solvers/integrator.hpp"
#include "../common/bitwise.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
using orthopd::test_support::same_bits;
using orthopd::test_support::ThreadCount;

namespace {

// A plate with a hole (so a partial last tile), a crack, contact and a ramped grip speed;
// `turned`: orthotropic, fibers at 30 deg on the lattice turned with them.
Scene opening_scene(bool clamp_transverse, bool turned = false, Precision precision = Precision::double_precision) {
  Scene s = scenes::elastic_plate(20e-3, 20e-3, 0.5e-3);
  s.numerics.precision = precision;
  if (turned) s = scenes::on_turned_lattice(s);
  s.holes.push_back({{4e-3, 3e-3}, 2.2e-3});
  s.cracks.push_back({{-6e-3, -4e-3}, {-1e-3, -2e-3}});
  s.material.s_m0 = s.material.s_a0 = 2e-3;
  s.contact.enabled = true;
  s.loading.velocity = 20.0;
  s.loading.clamp_transverse = clamp_transverse;
  s.time.dt = 2e-8;
  s.loading.ramp = 30 * *s.time.dt;
  return s;
}

// Stretched about to the critical stretch, with noise: bonds break and pairs touch from
// the first steps on.
Fields stretched_field(const Model& m) {
  Fields f(m.lattice.size());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> noise(-0.3 * m.lattice.dx, 0.3 * m.lattice.dx);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f.ux[i] = 1e-3 * m.lattice.x[i] + (i % 9 == 0 ? noise(rng) : 1e-3 * noise(rng));
    f.uy[i] = 2e-3 * m.lattice.y[i] + (i % 13 == 0 ? noise(rng) : 1e-3 * noise(rng));
  }
  return f;
}

struct Order {
  PointOrder order;
  std::int32_t strip_width;
  const char* name;
};
const Order orders[] = {{PointOrder::row_major, 0, "row-major"},
                        {PointOrder::column_strips, 16, "strips of 16"},
                        {PointOrder::morton, 0, "Morton"}};

// The steps a run takes: most unobserved (their closing kick left to the next step's
// opening), every 7th observed with energy.
void advance(VelocityVerlet& v, int steps) {
  for (int s = 1; s <= steps; ++s) {
    const bool observed = s % 7 == 0;
    v.step(/*with_energy=*/observed, observed);
  }
}

class StepOpeningInTheForcePass : public ::testing::TestWithParam<Isa> {};

}  // namespace

TEST_P(StepOpeningInTheForcePass, GivesTheIntegratorsStepsBitForBit) {
  const Isa isa = GetParam();
  if (!isa_available(isa)) GTEST_SKIP() << to_string(isa) << " is not available on this CPU or build";
  for (const Order& order : orders)
    // The turned lattice with its grips clamped, the costlier case (every grip point held in both directions).
    for (const auto& [clamp, turned] : {std::pair{false, false}, {true, false}, {true, true}})
      for (const int threads : {1, 2, 3})
        for (const Precision precision : {Precision::double_precision, Precision::mixed}) {
          SCOPED_TRACE(std::string(order.name) + ", clamp " + (clamp ? "on" : "off") + ", " + std::to_string(threads) +
                       " threads" + (turned ? ", turned lattice" : "") +
                       (precision == Precision::mixed ? ", mixed precision" : ""));
          const ThreadCount count(threads);
          const Model base =
              build_model(opening_scene(clamp, turned, precision), order.order, Isa::scalar, order.strip_width);
          ASSERT_NE(base.lattice.size() % Bonds::tile, 0u) << "the scene should exercise a partial tile";
          Model ref = base, fast = base;
          fast.kernel.isa = isa;
          ASSERT_TRUE(steps_opened_in_force_pass(fast.kernel, false));
          ASSERT_FALSE(steps_opened_in_force_pass(ref.kernel, false));
          Fields f_ref = stretched_field(base), f_fast = f_ref;
          VelocityVerlet v_ref(ref, f_ref, /*track_energy=*/true), v_fast(fast, f_fast, true);
          const std::size_t broken_at_start = broken_pairs(ref.bonds);
          advance(v_ref, 45);
          advance(v_fast, 45);
          ASSERT_TRUE(v_ref.finite());
          ASSERT_TRUE(v_fast.complete_step() && v_ref.complete_step());
          EXPECT_GT(broken_pairs(ref.bonds), broken_at_start + 50) << "the steps should break bonds";
          EXPECT_EQ(v_fast.steps_done(), v_ref.steps_done());
          EXPECT_EQ(fast.bonds.intact, ref.bonds.intact);
          EXPECT_TRUE(same_bits(f_fast.ux, f_ref.ux));
          EXPECT_TRUE(same_bits(f_fast.uy, f_ref.uy));
          EXPECT_TRUE(same_bits(f_fast.vx, f_ref.vx));
          EXPECT_TRUE(same_bits(f_fast.vy, f_ref.vy));
          EXPECT_TRUE(same_bits(f_fast.fx, f_ref.fx));
          EXPECT_TRUE(same_bits(f_fast.fy, f_ref.fy));
          EXPECT_EQ(v_fast.strain_energy(), v_ref.strain_energy());
          EXPECT_EQ(v_fast.grip_work(), v_ref.grip_work());
          EXPECT_EQ(v_fast.grip_force(), v_ref.grip_force());
          // The grips held their points on the ramp's path.
          const double u = ref.grips.displacement(v_ref.time());
          ASSERT_FALSE(ref.grips.positive.empty());
          EXPECT_EQ(f_fast.uy[ref.grips.positive.front()], u);
          EXPECT_EQ(f_fast.uy[ref.grips.negative.front()], -u);
        }
}

TEST_P(StepOpeningInTheForcePass, FailsThePendingStepOnANonFiniteVelocity) {
  // A velocity that turns NaN after an unobserved step: the next step's opening finds it,
  // the pending step fails, and the point is not moved, as in the integrator's loops.
  const Isa isa = GetParam();
  if (!isa_available(isa)) GTEST_SKIP() << to_string(isa) << " is not available on this CPU or build";
  const Model base = build_model(opening_scene(false), PointOrder::row_major, Isa::scalar);
  Model ref = base, fast = base;
  fast.kernel.isa = isa;
  Fields f_ref = stretched_field(base), f_fast = f_ref;
  VelocityVerlet v_ref(ref, f_ref), v_fast(fast, f_fast);
  for (int s = 0; s < 10; ++s) {
    v_ref.step(false, false);
    v_fast.step(false, false);
  }
  const std::int32_t victim = base.lattice.find(20, 20);
  f_ref.vx[victim] = f_fast.vx[victim] = NAN;
  v_ref.step(false, false);
  v_fast.step(false, false);
  EXPECT_FALSE(v_ref.finite());
  EXPECT_FALSE(v_fast.finite());
  EXPECT_EQ(v_ref.steps_done(), 10);
  EXPECT_EQ(v_fast.steps_done(), 10);
  // Every point but the grips' is where the integrator's loops leave it. The force pass
  // has also prescribed the grip points at the failed step's time (the loops stop before
  // the grips), and computed that step's forces: the run stops there either way.
  std::vector<bool> grip(base.lattice.size(), false);
  for (std::int32_t i : base.grips.points()) grip[std::size_t(i)] = true;
  auto bits_of = [](double x) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  };
  std::size_t differ = 0;
  for (std::size_t i = 0; i < grip.size(); ++i) {
    if (grip[i]) continue;
    differ += bits_of(f_fast.ux[i]) != bits_of(f_ref.ux[i]) || bits_of(f_fast.uy[i]) != bits_of(f_ref.uy[i]) ||
              bits_of(f_fast.vx[i]) != bits_of(f_ref.vx[i]) || bits_of(f_fast.vy[i]) != bits_of(f_ref.vy[i]);
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_TRUE(std::isnan(f_fast.vx[victim]));
  EXPECT_EQ(f_fast.ux[victim], f_ref.ux[victim]);  // not moved
}

INSTANTIATE_TEST_SUITE_P(Isas, StepOpeningInTheForcePass, ::testing::Values(Isa::sse2, Isa::avx2, Isa::avx512),
                         [](const auto& info) { return std::string(to_string(info.param)); });
