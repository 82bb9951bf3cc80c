// Analytic tier: the stiffness an interior point gets from the solver's own bond data,
// against an independent brute-force lattice sum and against the continuum D11, D22,
// D12, D66 of docs/model.md section 5; equilibrium of the reference state; action = reaction.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "orthopd/kernels/forces.hpp"
#include "orthopd/model/model.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {

struct Stiffness {
  double D11 = 0, D22 = 0, D12 = 0, D66 = 0;  // Pa, in the material frame (1 = fiber)
  double D16 = 0, D26 = 0;                    // Pa, zero when the bonds are orthotropic in that frame
};

// From a homogeneous strain, a bond along n stretches by s = n.eps.n, so the energy
// density W = 1/4 sum_j c w V L s^2 gives D_abcd = 1/2 sum_j c w V L n_a n_b n_c n_d.
void accumulate(Stiffness& D, double k, double L, double nx, double ny, double theta) {
  const double n1 = nx * std::cos(theta) + ny * std::sin(theta);
  const double n2 = -nx * std::sin(theta) + ny * std::cos(theta);
  D.D11 += 0.5 * k * L * n1 * n1 * n1 * n1;
  D.D22 += 0.5 * k * L * n2 * n2 * n2 * n2;
  D.D12 += 0.5 * k * L * n1 * n1 * n2 * n2;
  D.D66 += 0.5 * k * L * n1 * n1 * n2 * n2;
  D.D16 += 0.5 * k * L * n1 * n1 * n1 * n2;
  D.D26 += 0.5 * k * L * n1 * n2 * n2 * n2;
}

// The stiffness the solver's bond rows and law tables give to the point nearest the centre
// (on a turned lattice too: its plate-frame bond vectors are turned into the material frame).
Stiffness from_bond_data(const Model& m) {
  const double theta = m.scene.material.theta_deg * std::numbers::pi / 180.0;
  const std::int32_t i = m.lattice.find(m.lattice.nx / 2, m.lattice.ny / 2);
  std::size_t bonds = 0;
  m.bonds.for_each_bond(i, [&](std::size_t, std::int32_t) { ++bonds; });
  EXPECT_EQ(bonds, m.stencil.size()) << "the point must have its whole family";
  Stiffness D;
  m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t) {
    const double L = m.stencil.length[k];
    accumulate(D, m.law.force_coef[k], L, m.stencil.xi_x[k] / L, m.stencil.xi_y[k] / L, theta);
  });
  return D;
}

// Independent: every lattice offset within the horizon, constants from the formulas. On a
// lattice turned by rotation_deg each offset (a, b) points at atan2(b, a) + rotation.
Stiffness brute_force(const Scene& s, double rotation_deg = 0) {
  const double dx = s.lattice.dx, delta = s.horizon(), h = s.plate.thickness, V = dx * dx * h;
  const double E1 = s.material.E1, E2 = s.material.E2, pi = std::numbers::pi;
  const double theta = s.material.theta_deg * pi / 180.0, turn = rotation_deg * pi / 180.0;
  const int reach = int(s.lattice.horizon_ratio) + 1;
  auto weight = [&](double L) { return L <= delta - dx / 2 ? 1.0 : (delta + dx / 2 - L) / dx; };
  auto is_fiber = [&](int a, int b) {
    const double angle = std::atan2(double(b), double(a)) + turn;
    return std::abs(std::sin(angle - theta)) < 1e-9;
  };
  const bool ortho = s.material.model == MaterialModel::improved_orthotropic;
  double S = 0;
  for (int b = -reach; b <= reach; ++b)
    for (int a = -reach; a <= reach; ++a) {
      const double L = std::hypot(a, b) * dx;
      if ((a || b) && L <= delta * (1 + 1e-12) && ortho && is_fiber(a, b)) S += L * weight(L) * V;
    }
  const double cm = ortho ? 35 * E1 * E2 / ((E1 - E2 / 9) * pi * h * std::pow(delta, 3))
                          : 315 * E1 / (8 * pi * h * std::pow(delta, 3));
  const double ca = ortho ? 2 * E1 * (E1 - E2) / ((E1 - E2 / 9) * S) : 0.0;
  Stiffness D;
  for (int b = -reach; b <= reach; ++b)
    for (int a = -reach; a <= reach; ++a) {
      const double L = std::hypot(a, b) * dx;
      if (!(a || b) || L > delta * (1 + 1e-12)) continue;
      const double g = std::pow(1 - (L / delta) * (L / delta), 2);
      const double c = cm * g + (ortho && is_fiber(a, b) ? ca : 0.0);
      const double angle = std::atan2(double(b), double(a)) + turn;
      accumulate(D, c * weight(L) * V, L, std::cos(angle), std::sin(angle), theta);
    }
  return D;
}

Stiffness continuum(const Scene& s) {
  const double E1 = s.material.E1, E2 = s.material.E2;
  const double nu12 = 1.0 / 3.0, nu21 = nu12 * E2 / E1, den = 1 - nu12 * nu21;
  return {E1 / den, E2 / den, nu12 * E2 / den, nu12 * E2 / den};
}

Scene interior_scene(double theta_deg, double ratio, bool ortho,
                     LatticeOrientation orientation = LatticeOrientation::axes) {
  Scene s = ortho ? scenes::orthotropic_plate(theta_deg, ratio) : scenes::elastic_plate();
  s.lattice.horizon_ratio = ratio;
  s.lattice.orientation = orientation;
  // Wide enough that the centre point has its whole family at every ratio tested.
  s.plate.width = s.plate.height = 2 * (std::ceil(ratio) + 2) * s.lattice.dx * 2;
  return s;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

TEST(Stiffness, BondDataEqualsBruteForceLatticeSum) {
  struct Case {
    double theta;
    bool ortho;
    LatticeOrientation orientation;
    double rotation;  // deg, the lattice's turn (docs/model.md section 18), worked out by hand
  };
  const auto axes = LatticeOrientation::axes, fibers = LatticeOrientation::fibers;
  for (const Case& c : {Case{0.0, false, axes, 0}, Case{0.0, true, axes, 0}, Case{45.0, true, axes, 0},
                        Case{30.0, true, fibers, 30}, Case{60.0, true, fibers, -30}, Case{-15.0, true, fibers, -15},
                        Case{0.0, true, LatticeOrientation::fibers_diagonal, 45}}) {
    for (double ratio : {3.015, 4.015, 5.015}) {
      const Scene s = interior_scene(c.theta, ratio, c.ortho, c.orientation);
      const Model m = build_model(s);
      ASSERT_EQ(m.lattice.rotation_deg, c.rotation);
      const Stiffness a = from_bond_data(m), b = brute_force(s, c.rotation);
      EXPECT_NEAR(a.D11, b.D11, 1e-12 * b.D11) << c.theta << " " << to_string(c.orientation) << " " << ratio;
      EXPECT_NEAR(a.D22, b.D22, 1e-12 * b.D22);
      EXPECT_NEAR(a.D12, b.D12, 1e-12 * b.D12);
      EXPECT_NEAR(a.D16, b.D16, 1e-12 * b.D11);
      EXPECT_NEAR(a.D26, b.D26, 1e-12 * b.D11);
    }
  }
}

// The lattice turned with the fibers ("fibers") is the axis-aligned lattice turned by theta
// less a multiple of 90 deg, which maps the square lattice onto itself: in the material
// frame its bonds, fiber bonds included, are those of the theta = 0 lattice, so its D there
// (the continuum D rotated by theta, in the plate's frame) is the theta = 0 lattice's to
// round-off (measured: at most 1.2e-15 relative), and so is its lattice error against the
// continuum: measured at 3.015 dx D11 +0.39 %, D22 +0.78 %, D12 = D66 -10.5 %, at 5.015 dx
// D11 +0.16 %, D22 +0.31 %, D12 -2.1 %, the same at every theta. Its D16 and D26 vanish in the
// material frame, as orthotropy wants: the axis-aligned lattice would give 30 deg fibers
// nothing of the kind (it has no bond along them, and the loader refuses it).
TEST(Stiffness, TurnedLatticeHasTheThetaZeroLatticeErrorAtEveryFiberAngle) {
  for (double ratio : {3.015, 5.015}) {
    const Scene s0 = interior_scene(0.0, ratio, true);
    const Stiffness D0 = from_bond_data(build_model(s0)), want = continuum(s0);
    for (double theta : {15.0, 30.0, 60.0, 75.0, -30.0, 120.0}) {
      const Scene s = interior_scene(theta, ratio, true, LatticeOrientation::fibers);
      const Model m = build_model(s);
      ASSERT_TRUE(m.lattice.turned());
      const Stiffness D = from_bond_data(m);
      std::printf(
          "theta %6.1f fibers ratio %6.3f: D11 %+.4f D22 %+.4f D12 %+.4f D66 %+.4f (theta 0: %+.4f %+.4f %+.4f)\n",
          theta, ratio, (D.D11 - want.D11) / want.D11, (D.D22 - want.D22) / want.D22, (D.D12 - want.D12) / want.D12,
          (D.D66 - want.D66) / want.D66, (D0.D11 - want.D11) / want.D11, (D0.D22 - want.D22) / want.D22,
          (D0.D12 - want.D12) / want.D12);
      SCOPED_TRACE("theta = " + std::to_string(theta) + ", horizon " + std::to_string(ratio) + " dx");
      EXPECT_EQ(m.law.fiber_offsets, 2 * std::size_t(ratio)) << "the lattice's axis bonds (+-1..+-3, 0) along theta";
      EXPECT_NEAR(D.D11, D0.D11, 1e-12 * D0.D11);
      EXPECT_NEAR(D.D22, D0.D22, 1e-12 * D0.D22);
      EXPECT_NEAR(D.D12, D0.D12, 1e-12 * D0.D12);
      EXPECT_NEAR(D.D66, D0.D66, 1e-12 * D0.D66);
      EXPECT_NEAR(D.D16, 0.0, 1e-12 * D0.D11);
      EXPECT_NEAR(D.D26, 0.0, 1e-12 * D0.D11);
      const double worst = std::max({rel(D.D11, D0.D11), rel(D.D22, D0.D22), rel(D.D12, D0.D12), rel(D.D66, D0.D66),
                                     std::abs(D.D16) / D0.D11, std::abs(D.D26) / D0.D11});
      std::printf("  against theta 0: %.1e relative\n", worst);
      // The same lattice error, to round-off.
      EXPECT_NEAR(rel(D.D11, want.D11), rel(D0.D11, want.D11), 1e-12);
      EXPECT_NEAR(rel(D.D12, want.D12), rel(D0.D12, want.D12), 1e-12);
    }
  }
  // The bound of the theta = 0 lattice error (ApproachesContinuumAsHorizonGrows).
  const Scene s = interior_scene(30.0, 3.015, true, LatticeOrientation::fibers);
  const Stiffness D = from_bond_data(build_model(s)), want = continuum(s);
  EXPECT_LT(rel(D.D11, want.D11), 0.01);
  EXPECT_LT(rel(D.D22, want.D22), 0.01);
  EXPECT_LT(rel(D.D12, want.D12), 0.11);
}

// The other discretisation of a fiber angle: "fibers-diagonal" turns the lattice so that
// its diagonal bonds (1, 1) run along the fibers. At theta = 0 that is the axis-aligned
// lattice with fibers at 45 deg, turned by 45: the same D in the material frame, to round-off.
TEST(Stiffness, DiagonalFibersAtZeroAreTheAxisAlignedLatticeAt45Turned) {
  for (double ratio : {3.015, 5.015}) {
    const Model turned = build_model(interior_scene(0.0, ratio, true, LatticeOrientation::fibers_diagonal));
    ASSERT_EQ(turned.lattice.rotation_deg, 45.0);
    const Stiffness D = from_bond_data(turned), D45 = from_bond_data(build_model(interior_scene(45.0, ratio, true)));
    SCOPED_TRACE("horizon " + std::to_string(ratio) + " dx");
    EXPECT_EQ(turned.law.fiber_offsets, 2 * std::size_t(ratio / std::numbers::sqrt2)) << "+-(1, 1), +-(2, 2), ...";
    EXPECT_NEAR(D.D11, D45.D11, 1e-12 * D45.D11);
    EXPECT_NEAR(D.D22, D45.D22, 1e-12 * D45.D22);
    EXPECT_NEAR(D.D12, D45.D12, 1e-12 * D45.D12);
    EXPECT_NEAR(D.D16, 0.0, 1e-12 * D45.D11);
    EXPECT_NEAR(D.D26, 0.0, 1e-12 * D45.D11);
    // Another discretisation than "fibers" at theta = 0: D22 and D12 differ by percents.
    const Stiffness D0 = from_bond_data(build_model(interior_scene(0.0, ratio, true)));
    EXPECT_GT(rel(D.D12, D0.D12), 0.01);
  }
}

TEST(Stiffness, FiberPartIsExactOnTheLattice) {
  // The fiber micromodulus is normalised with the discrete sum S, so the fiber bonds
  // add exactly E1 (E1 - E2) / (E1 - E2/9) to D11, whatever the horizon.
  for (double theta : {0.0, 45.0}) {
    for (double ratio : {3.015, 4.015}) {
      const Scene s = interior_scene(theta, ratio, true);
      const Model m = build_model(s);
      const double t = theta * std::numbers::pi / 180.0;
      const std::int32_t i = m.lattice.find(m.lattice.nx / 2, m.lattice.ny / 2);
      Stiffness fiber;
      m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t) {
        if (!m.law.is_fiber[k]) return;
        const double L = m.stencil.length[k];
        accumulate(fiber, m.law.c_a * m.stencil.weight[k] * m.law.volume, L, m.stencil.xi_x[k] / L,
                   m.stencil.xi_y[k] / L, t);
      });
      const double E1 = s.material.E1, E2 = s.material.E2;
      EXPECT_NEAR(fiber.D11, E1 * (E1 - E2) / (E1 - E2 / 9), 1e-12 * E1);
      EXPECT_NEAR(fiber.D22, 0.0, 1e-12 * E1);
    }
  }
}

// Lattice error of the bond sum against the continuum at the paper's horizon and its
// convergence as delta/dx grows. Measured at 3.015 dx: theta = 0 (iso and ortho) D11 and
// D22 +0.4..0.8 %, D12 = D66 -10.5 %; theta = 45 deg D11 -2.4 %, D22 -4.9 %, D12 +6.4 %.
// The bounds are those numbers rounded up; at 10.015 dx every error is under 0.3 %.
TEST(Stiffness, ApproachesContinuumAsHorizonGrows) {
  struct Case {
    double theta;
    bool ortho;
    double bound_3dx_D11, bound_3dx_D12;
  };
  for (const Case& c : {Case{0.0, false, 0.01, 0.11}, Case{0.0, true, 0.01, 0.11}, Case{45.0, true, 0.06, 0.08}}) {
    double previous = 1e9;
    for (double ratio : {3.015, 5.015, 10.015}) {
      const Scene s = interior_scene(c.theta, ratio, c.ortho);
      const Stiffness D = from_bond_data(build_model(s)), want = continuum(s);
      const double e11 = rel(D.D11, want.D11), e22 = rel(D.D22, want.D22), e12 = rel(D.D12, want.D12);
      const double e66 = rel(D.D66, want.D66);
      std::printf("theta %4.1f %s ratio %6.3f: D11 %+.4f D22 %+.4f D12 %+.4f D66 %+.4f\n", c.theta,
                  c.ortho ? "ortho" : "iso  ", ratio, (D.D11 - want.D11) / want.D11, (D.D22 - want.D22) / want.D22,
                  (D.D12 - want.D12) / want.D12, (D.D66 - want.D66) / want.D66);
      if (ratio == 3.015) {
        EXPECT_LT(e11, c.bound_3dx_D11);
        EXPECT_LT(e22, c.bound_3dx_D11);
        EXPECT_LT(e12, c.bound_3dx_D12);
      }
      if (ratio == 10.015) {
        EXPECT_LT(e11, 0.01);
        EXPECT_LT(e22, 0.01);
        EXPECT_LT(e12, 0.01);
        EXPECT_LT(e66, 0.01);
      }
      const double worst = std::max({e11, e22, e12});
      EXPECT_LT(worst, previous) << "error must shrink with the horizon";
      previous = worst;
    }
  }
}

TEST(Equilibrium, ZeroForceInTheReferenceConfiguration) {
  // Also on the lattice turned with the fibers (30 deg), with the surface correction: the
  // reference bond vectors are the turned offsets, not the differences of the positions.
  for (const bool turned : {false, true}) {
    SCOPED_TRACE(turned ? "turned lattice" : "axis-aligned lattice");
    Scene s = turned ? scenes::on_turned_lattice(scenes::orthotropic_plate(30.0)) : scenes::orthotropic_plate(45.0);
    s.cracks.push_back({{-2e-3, -3e-3}, {2e-3, 3e-3}});
    s.holes.push_back({{4e-3, 4e-3}, 2e-3});
    s.contact.enabled = true;
    if (turned) s.material.surface_correction = SurfaceCorrection::energy;
    Model m = build_model(s);
    ASSERT_EQ(m.lattice.turned(), turned);
    Fields f(m.lattice.size());
    compute_forces(m.kernel, m.stencil, m.law, m.bonds, f);
    for (std::size_t i = 0; i < f.size(); ++i) {
      EXPECT_EQ(f.fx[i], 0.0);
      EXPECT_EQ(f.fy[i], 0.0);
    }
  }
}

TEST(Equilibrium, InternalForcesSumToZero) {
  // Also on the turned lattice with the surface correction, whose bond factors must be the
  // same from either end.
  for (const bool turned : {false, true}) {
    SCOPED_TRACE(turned ? "turned lattice" : "axis-aligned lattice");
    Scene s = turned ? scenes::on_turned_lattice(scenes::orthotropic_plate(30.0)) : scenes::orthotropic_plate(0.0);
    s.material.s_m0 = s.material.s_a0 = 10.0;
    s.contact.enabled = true;
    if (turned) s.material.surface_correction = SurfaceCorrection::energy;
    Model m = build_model(s);
    Fields f(m.lattice.size());
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> jitter(-0.3 * s.lattice.dx, 0.3 * s.lattice.dx);
    for (std::size_t i = 0; i < f.size(); ++i) {
      f.ux[i] = jitter(rng);
      f.uy[i] = jitter(rng);
    }
    compute_forces(m.kernel, m.stencil, m.law, m.bonds, f);
    double sx = 0, sy = 0, scale = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      sx += f.fx[i];
      sy += f.fy[i];
      scale += std::abs(f.fx[i]) + std::abs(f.fy[i]);
    }
    ASSERT_GT(scale, 0.0);
    EXPECT_LT(std::abs(sx) / scale, 1e-13);
    EXPECT_LT(std::abs(sy) / scale, 1e-13);
    if (turned) {
      // The bond factors, from either end, bit for bit; 1 between points of whole families.
      std::vector<std::size_t> family(m.bonds.points, 0);
      for (std::size_t i = 0; i < m.bonds.points; ++i)
        m.bonds.for_each_bond(i, [&](std::size_t, std::int32_t) { ++family[i]; });
      std::size_t corrected = 0, whole = 0;
      for (std::size_t i = 0; i < m.bonds.points; ++i)
        m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
          ASSERT_EQ(m.bonds.stiffness_of(i, k), m.bonds.stiffness_of(std::size_t(j), m.stencil.reverse[k]));
          corrected += m.bonds.stiffness_of(i, k) != 1.0;
          if (family[i] == m.stencil.size() && family[std::size_t(j)] == m.stencil.size()) {
            EXPECT_EQ(m.bonds.stiffness_of(i, k), 1.0);
            ++whole;
          }
        });
      EXPECT_GT(corrected, 0u);
      EXPECT_GT(whole, 0u);
    }
  }
}
