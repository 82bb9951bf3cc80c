// Micromodulus constants and partial volumes (docs/model.md sections 2 and 4).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "orthopd/law/law.hpp"
#include "orthopd/law/stencil.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {
const double pi = std::numbers::pi;
}

TEST(PartialVolume, PaperEquation27) {
  const double dx = 1.0, delta = 3.015;
  EXPECT_EQ(partial_volume_weight(1.0, delta, dx), 1.0);
  EXPECT_EQ(partial_volume_weight(2.515, delta, dx), 1.0);           // delta - r: still whole
  EXPECT_NEAR(partial_volume_weight(3.0, delta, dx), 0.515, 1e-15);  // (delta + r - L)/(2r)
  EXPECT_NEAR(partial_volume_weight(std::sqrt(8.0), delta, dx), 3.515 - std::sqrt(8.0), 1e-15);
  EXPECT_EQ(partial_volume_weight(3.1, delta, dx), 0.0);
}

TEST(Stencil, FamilyAtThePaperHorizon) {
  const Stencil st = build_stencil(1.0, 3.015);
  EXPECT_EQ(st.size(), 28u);                            // 4 x (3 axial + 1 + 2 + 1) offsets
  const Stencil on_horizon = build_stencil(2e-3, 3.0);  // the beam: |xi| = 3 dx is inside
  EXPECT_EQ(on_horizon.size(), 28u);
  for (std::size_t k = 0; k < on_horizon.size(); ++k) {
    if (on_horizon.a[k] == 3 && on_horizon.b[k] == 0) {
      EXPECT_DOUBLE_EQ(on_horizon.weight[k], 0.5);
    }
    EXPECT_EQ(on_horizon.a[on_horizon.reverse[k]], -on_horizon.a[k]);
  }
}

TEST(Micromodulus, ClassicalAndImprovedIsotropic) {
  Scene s = scenes::elastic_plate();
  const Stencil st = build_stencil(s.lattice.dx, s.lattice.horizon_ratio);
  const double h = s.plate.thickness, d = s.horizon(), E = s.material.E1;
  BondLaw improved = build_law(s, st);
  EXPECT_DOUBLE_EQ(improved.c0, 315 * E / (8 * pi * h * d * d * d));
  for (std::size_t k = 0; k < st.size(); ++k) {
    const double q = st.length[k] / d;
    EXPECT_DOUBLE_EQ(improved.micromodulus[k], improved.c0 * (1 - q * q) * (1 - q * q));
    EXPECT_DOUBLE_EQ(improved.force_coef[k], improved.micromodulus[k] * st.weight[k] * s.lattice.dx * s.lattice.dx * h);
  }
  s.material.model = MaterialModel::classical_isotropic;
  BondLaw classical = build_law(s, st);
  EXPECT_DOUBLE_EQ(classical.c0, 9 * E / (pi * h * d * d * d));
  for (std::size_t k = 0; k < st.size(); ++k) EXPECT_EQ(classical.micromodulus[k], classical.c0);
}

TEST(Micromodulus, OrthotropicMatrixAndFiber) {
  const Scene s = scenes::orthotropic_plate(0.0);
  const Stencil st = build_stencil(s.lattice.dx, s.lattice.horizon_ratio);
  const BondLaw law = build_law(s, st);
  const double E1 = s.material.E1, E2 = s.material.E2, h = s.plate.thickness, d = s.horizon();
  // The kernel is applied once (docs/model.md section 4: Eq. 22 prints it twice).
  EXPECT_DOUBLE_EQ(law.c0, 35 * E1 * E2 / ((E1 - E2 / 9) * pi * h * d * d * d));
  EXPECT_EQ(law.fiber_offsets, 6u);  // +-1, +-2, +-3 along x
  double S = 0;
  for (std::size_t k = 0; k < st.size(); ++k) {
    if (st.b[k] == 0) S += st.length[k] * st.weight[k] * s.lattice.dx * s.lattice.dx * h;
    EXPECT_EQ(law.is_fiber[k], st.b[k] == 0 ? 1 : 0);
    EXPECT_EQ(law.crit_stretch[k], st.b[k] == 0 ? s.material.s_a0 : s.material.s_m0);
  }
  EXPECT_DOUBLE_EQ(law.fiber_sum, S);
  EXPECT_DOUBLE_EQ(law.c_a, 2 * E1 * (E1 - E2) / ((E1 - E2 / 9) * S));
  const Scene diag = scenes::orthotropic_plate(45.0);
  EXPECT_EQ(build_law(diag, st).fiber_offsets, 4u);  // (1,1), (2,2) and their opposites
}

TEST(Micromodulus, OrthotropicWithEqualModuliIsTheImprovedIsotropic) {
  Scene ortho = scenes::orthotropic_plate(0.0);
  ortho.material.E1 = ortho.material.E2 = 8.6e9;
  const Scene iso = scenes::elastic_plate();
  const Stencil st = build_stencil(iso.lattice.dx, iso.lattice.horizon_ratio);
  const BondLaw a = build_law(ortho, st), b = build_law(iso, st);
  EXPECT_DOUBLE_EQ(a.c0, b.c0);
  EXPECT_EQ(a.c_a, 0.0);
  for (std::size_t k = 0; k < st.size(); ++k) EXPECT_DOUBLE_EQ(a.micromodulus[k], b.micromodulus[k]);
}

TEST(Micromodulus, CriticalStretchFromFractureEnergy) {
  // G0 = h c s0^2 delta^4 / 4 (classical, paper Eq. 11-12) and / 24 with the kernel.
  const double c = 3e20, h = 1e-3, d = 6e-4, s0 = 0.02;
  EXPECT_NEAR(crit_stretch_from_energy(h * c * s0 * s0 * std::pow(d, 4) / 4, c, h, d, false), s0, 1e-15);
  EXPECT_NEAR(crit_stretch_from_energy(h * c * s0 * s0 * std::pow(d, 4) / 24, c, h, d, true), s0, 1e-15);
}

TEST(BondDeformation, InverseSqrtIsWithinTwoUlpOverTheWholeRange) {
  // The kernels' 1/sqrt(x) (four Newton steps from the bit guess) against long double.
  std::mt19937_64 rng(7);
  double worst = 0;
  for (int n = 0; n < 200000; ++n) {
    const double mantissa = 1.0 + double(rng() >> 11) * 0x1.0p-53;
    const double x = std::ldexp(mantissa, int(rng() % 2000) - 1000);
    const long double exact = 1.0L / std::sqrt(static_cast<long double>(x));
    worst = std::max(worst, double(std::abs(inverse_sqrt(x) / exact - 1.0L)));
  }
  EXPECT_LE(worst, 2 * 0x1.0p-52);  // measured: 4.4e-16 over 1e7 samples
}

TEST(BondDeformation, ReferenceStateHasExactlyZeroStretchAndForce) {
  // The law takes deform's L/l at rest for 1 (Stencil::rest_root), so the stretch and the
  // force are exactly 0 at rest.
  for (double ratio : {2.015, 3.015, 4.015, 5.015}) {
    const Stencil st = build_stencil(0.2e-3, ratio);
    for (std::size_t k = 0; k < st.size(); ++k) {
      const auto b = deform(st.reference(k), 0.0, 0.0);
      EXPECT_EQ(stretch(b, st.rest_root[k]), 0.0) << "offset " << st.a[k] << "," << st.b[k];
      EXPECT_EQ(force_per_length(1e18, st.rest_root[k], b.root), 0.0) << "offset " << st.a[k] << "," << st.b[k];
      EXPECT_FALSE(breaks(b.q, break_q_of(1e-12)));
      EXPECT_NEAR(st.rest_root[k], 1.0, 4 * 0x1.0p-52);
      EXPECT_NEAR(st.length[k], std::hypot(st.xi_x[k], st.xi_y[k]), 1e-15 * st.length[k]);
      EXPECT_NEAR(st.inv_length[k] * st.length[k], 1.0, 4e-16);
    }
  }
}

TEST(BondLaw, BreaksWhenTheStretchExceedsItsCriticalValueAndPullsWithKs) {
  // The law is written in q = (l/L)^2 and L/l (law.hpp): q > (1 + s0)^2 is s > s0, and
  // (k/L) (1 - L/l) (xi + eta) is k s e. Bonds stretched 1e-6 relative on either side of
  // s0 (far beyond rounding), turned by any angle, for critical stretches from 1e-4 to 10.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Stencil st = build_stencil(0.2e-3, 3.015);
  const double k_coef = 3e17;
  for (int n = 0; n < 20000; ++n) {
    const std::size_t k = rng() % st.size();
    const double s0 = std::pow(10.0, -4.0 + 5.0 * unit(rng));
    const bool over = n % 2 == 0;
    const double stretched = s0 * (over ? 1 + 1e-6 : 1 - 1e-6), angle = 2 * std::numbers::pi * unit(rng);
    const double c = (1 + stretched) * std::cos(angle), sn = (1 + stretched) * std::sin(angle);
    const auto b = deform(st.reference(k), c * st.xi_x[k] - sn * st.xi_y[k] - st.xi_x[k],
                          sn * st.xi_x[k] + c * st.xi_y[k] - st.xi_y[k]);
    const double s = stretch(b, st.rest_root[k]);
    ASSERT_EQ(s > s0, over) << "stretch " << s << " s0 " << s0;
    EXPECT_EQ(breaks(b.q, break_q_of(s0)), over) << "stretch " << s << " s0 " << s0;
    // |F| = k s: the two forms differ by rounding only, a few ulp of 1 + s in the stretch
    // (both take a difference of numbers near 1).
    const double magnitude =
        force_per_length(k_coef * st.inv_length[k], st.rest_root[k], b.root) * std::hypot(b.ex, b.ey);
    EXPECT_NEAR(magnitude, k_coef * s, k_coef * 2e-15 * (1 + s)) << "stretch " << s;
    // And s is l/L - 1.
    EXPECT_NEAR(s, std::hypot(b.ex, b.ey) / st.length[k] - 1, 2e-15 * (1 + s));
  }
}

TEST(BondDeformation, RootIsWithinTwoUlpInsideAndOutsideTheBand) {
  // deform's L/l = q^(-1/2): a quartic in q = (l/L)^2 and one Newton step in the band (l
  // within 2.5 % of L), else inverse_sqrt. Half the samples within 2.55 % of L, half
  // within 60 %, each turned a little.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Stencil st = build_stencil(0.2e-3, 3.015);
  double worst[2] = {0, 0};  // far, near
  int count[2] = {0, 0};
  for (int n = 0; n < 200000; ++n) {
    const std::size_t k = rng() % st.size();
    const double stretched = n % 2 ? 0.0255 * unit(rng) : 0.6 * unit(rng), angle = 0.01 * unit(rng);
    const double c = (1 + stretched) * std::cos(angle) - 1, s = (1 + stretched) * std::sin(angle);
    const auto b = deform(st.reference(k), c * st.xi_x[k] - s * st.xi_y[k], s * st.xi_x[k] + c * st.xi_y[k]);
    worst[b.near] = std::max(worst[b.near], double(std::abs(b.root * std::sqrt(static_cast<long double>(b.q)) - 1.0L)));
    ++count[b.near];
    const long double l = std::sqrt(static_cast<long double>(b.ex) * b.ex + static_cast<long double>(b.ey) * b.ey);
    const double ratio = double(l / st.length[k]);
    if (std::abs(ratio - 1) < 0.0249) {
      EXPECT_TRUE(b.near) << ratio;
    }
    if (std::abs(ratio - 1) > 0.0251) {
      EXPECT_FALSE(b.near) << ratio;
    }
  }
  EXPECT_GT(count[1], 50000);
  EXPECT_GT(count[0], 50000);
  EXPECT_LE(worst[1], 2 * 0x1.0p-52);
  EXPECT_LE(worst[0], 2 * 0x1.0p-52);
}

TEST(BondDeformation, NoBondInTheBandIsInContact) {
  // The vector kernels skip the contact force of a batch whose lanes are all in deform's
  // band: that needs d < 0.975 L for every offset (d = min(0.9 L, 1.35 dx)).
  for (double ratio : {1.0, 2.015, 3.015, 4.015, 6.015}) {
    Scene scene = scenes::elastic_plate();
    scene.lattice.horizon_ratio = ratio;
    const Stencil st = build_stencil(scene.lattice.dx, ratio);
    const BondLaw law = build_law(scene, st);
    for (std::size_t k = 0; k < st.size(); ++k) {
      EXPECT_LT(law.contact_dist[k], 0.999 * std::sqrt(near_band_low) * st.length[k]);
      EXPECT_LT(law.contact_q[k], near_band_low);
    }
  }
}

TEST(BondLaw, TermsComposeForceContactAndEnergyOnce) {
  // bond_terms (law.hpp), which the scalar reference, the vector kernels and
  // strain_energy call: the force while intact, minus contact when closer than d, the
  // strain energy while intact and the contact potential while closer, from the blocks.
  Scene scene = scenes::elastic_plate();
  scene.contact.enabled = true;
  const Stencil st = build_stencil(scene.lattice.dx, scene.lattice.horizon_ratio);
  const BondLaw law = build_law(scene, st);
  for (std::size_t k = 0; k < st.size(); ++k) {
    const OffsetLaw c = offset_law(law, st, k);
    EXPECT_EQ(c.energy_coef, bond_energy_coef(law.force_coef[k], st.length[k]));
    for (const double scale : {1.01, 0.3}) {  // stretched 1 %; pushed to 0.3 L < d, in contact
      const auto d = deform(st.reference(k), (scale - 1) * st.xi_x[k], (scale - 1) * st.xi_y[k]);
      const bool close = scale < 1;
      ASSERT_EQ(in_contact(d.q, law.contact_q[k]), close);
      const double force = force_per_length(law.force_per_root[k], st.rest_root[k], d.root);
      const double push = contact_per_length(law.contact_coef[k], law.contact_ratio[k], d.root);
      const double s = stretch(d, st.rest_root[k]), gap = contact_gap(law.contact_dist[k], st.length[k], d);
      for (const bool intact : {true, false}) {
        const BondTerms<double> t = bond_terms<true, true>(c, d, intact);
        EXPECT_EQ(t.per_length, (intact ? force : 0.0) - (close ? push : 0.0)) << k;
        EXPECT_EQ(t.strain_energy, intact ? c.energy_coef * s * s : 0.0) << k;
        EXPECT_EQ(t.contact_energy, close ? contact_energy_coef(law.contact_coef[k]) * gap * gap : 0.0) << k;
        const BondTerms<double> no_contact = bond_terms<false, false>(c, d, intact);
        EXPECT_EQ(no_contact.per_length, intact ? force : 0.0) << k;
        EXPECT_EQ(no_contact.strain_energy + no_contact.contact_energy, 0.0) << k;
      }
      EXPECT_GT((bond_terms<true, true>(c, d, true).strain_energy), 0.0);
    }
  }
}
