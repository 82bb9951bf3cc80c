// Every build of the force and damage kernels (SSE2, AVX2, AVX-512: those this CPU runs)
// against the scalar reference, on a field that stretches bonds past their critical
// stretch and pushes points into contact: forces, broken bonds, energies and damage must
// be the same bits, on the axis-aligned lattice and on one turned with the fibers, in double
// and in mixed precision (each build against the scalar reference of its precision).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <tuple>

#include "orthopd/discretization/decomposition.hpp"
#include "orthopd/kernels/forces.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/observers/damage.hpp"
#include "orthopd/observers/energy.hpp"
#include "../common/bitwise.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
using orthopd::test_support::same_bits;
using orthopd::test_support::ThreadCount;

namespace {

struct Variant {
  bool contact, weibull, surface = false;
  bool turned = false;  // orthotropic, fibers at 30 deg on the lattice turned with them
};

Scene kernel_scene(const Variant& v, Precision precision = Precision::double_precision) {
  Scene s = scenes::elastic_plate(20e-3, 20e-3, 0.5e-3);
  s.numerics.precision = precision;
  if (v.turned) s = scenes::on_turned_lattice(s);
  s.holes.push_back({{4e-3, 3e-3}, 2.2e-3});
  s.cracks.push_back({{-6e-3, -4e-3}, {-1e-3, -2e-3}});
  s.material.s_m0 = s.material.s_a0 = 2e-3;
  if (v.weibull) s.material.weibull = Weibull{5.0, 11};
  if (v.surface) s.material.surface_correction = SurfaceCorrection::energy;
  s.contact.enabled = v.contact;
  return s;
}

// A stretch of about the critical stretch plus noise of a third of dx: some bonds break,
// some pairs come closer than the contact distance.
Fields deformed_field(const Model& m, unsigned seed) {
  Fields f(m.lattice.size());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> noise(-0.33 * m.lattice.dx, 0.33 * m.lattice.dx);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f.ux[i] = 2e-3 * m.lattice.x[i] + (i % 7 == 0 ? noise(rng) : 1e-3 * noise(rng));
    f.uy[i] = -1e-3 * m.lattice.y[i] + (i % 11 == 0 ? noise(rng) : 1e-3 * noise(rng));
  }
  return f;
}

// Pairs closer than their contact distance.
int close_pairs(const Model& m, const Fields& f) {
  int close = 0;
  for (std::size_t i = 0; i < m.bonds.points; ++i) {
    m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      const auto b = deform(m.stencil.reference(k), f.ux[j] - f.ux[i], f.uy[j] - f.uy[i]);
      close += m.stencil.forward[k] && in_contact(b.q, m.law.contact_q[k]);
    });
  }
  return close;
}

class KernelBuilds : public ::testing::TestWithParam<std::tuple<Isa, Precision>> {};

struct Layout {
  PointOrder order;
  std::int32_t strip_width;
  int threads;
  const char* name;
};

// Morton, row-major and strip order on 1 to 3 threads: the 40-column plate in strips of
// 16 and of 12 columns (a strip edge inside a tile) puts many bonds across strip edges.
const Layout layouts[] = {{PointOrder::morton, 0, 2, "Morton"},
                          {PointOrder::row_major, 0, 1, "row-major, 1 thread"},
                          {PointOrder::row_major, 0, 2, "row-major, 2 threads"},
                          {PointOrder::row_major, 0, 3, "row-major, 3 threads"},
                          {PointOrder::column_strips, 16, 2, "strips of 16"},
                          {PointOrder::column_strips, 12, 3, "strips of 12, 3 threads"},
                          {PointOrder::column_strips, 0, 2, "default strips, 2 threads"}};

TEST_P(KernelBuilds, GiveTheScalarReferenceBitForBit) {
  const auto [isa, precision] = GetParam();
  if (!isa_available(isa)) GTEST_SKIP() << to_string(isa) << " is not available on this CPU or build";
  for (const Layout& layout : layouts)
    for (const Variant v : {Variant{false, false}, Variant{true, false}, Variant{false, true}, Variant{true, true},
                            Variant{false, false, true}, Variant{true, false, true}, Variant{true, true, true},
                            Variant{true, true, false, true}, Variant{true, true, true, true}}) {
      for (const bool energy : {false, true}) {
        SCOPED_TRACE(std::string(layout.name) + ", contact " + (v.contact ? "on" : "off") + ", weibull " +
                     (v.weibull ? "on" : "off") + ", surface correction " + (v.surface ? "on" : "off") + ", energy " +
                     (energy ? "on" : "off") + (v.turned ? ", turned lattice" : ""));
        const ThreadCount threads(layout.threads);
        const Model base = build_model(kernel_scene(v, precision), layout.order, Isa::scalar, layout.strip_width);
        ASSERT_NE(base.lattice.size() % Bonds::tile, 0u) << "the scene should exercise a partial tile";
        if (layout.order == PointOrder::morton) {
          EXPECT_LT(base.bonds.run_fraction(), 0.1);  // Morton order rarely puts 8 neighbours in a row
        } else {
          // Rows of tiles make most neighbour sets runs: fewer in narrow strips, whose edges
          // break them (0.47 in strips of 16 columns, 0.31 of 10), and on the turned lattice,
          // whose rows end at the plate's jagged outline (0.24 in strips of 12).
          EXPECT_GT(base.bonds.run_fraction(), base.lattice.strip_width >= 32 ? 0.5 : v.turned ? 0.2 : 0.25);
        }
        Model ref = base, fast = base;
        fast.kernel.isa = isa;
        Fields f_ref = deformed_field(base, 3), f_fast = f_ref;
        std::vector<double> e_ref(f_ref.size()), e_fast(f_ref.size());
        const std::int64_t broke_ref =
            compute_forces(ref.kernel, ref.stencil, ref.law, ref.bonds, f_ref, energy ? e_ref.data() : nullptr);
        const std::int64_t broke_fast =
            compute_forces(fast.kernel, fast.stencil, fast.law, fast.bonds, f_fast, energy ? e_fast.data() : nullptr);
        EXPECT_GT(broke_ref, 50);
        if (v.contact) {
          EXPECT_GT(close_pairs(ref, f_ref), 20);
        }
        EXPECT_EQ(broke_fast, broke_ref);
        EXPECT_EQ(fast.bonds.intact, ref.bonds.intact);
        EXPECT_TRUE(same_bits(f_fast.fx, f_ref.fx));
        EXPECT_TRUE(same_bits(f_fast.fy, f_ref.fy));
        if (energy) {
          EXPECT_TRUE(same_bits(e_fast, e_ref));
          // The energy the kernel sums in double precision is the one energy.hpp defines.
          if (precision == Precision::double_precision) {
            EXPECT_EQ(exact_sum(e_ref).value(), strain_energy(ref, f_ref));
          }
        }
        std::vector<double> phi_ref, phi_fast;
        compute_damage(ref, phi_ref);
        compute_damage(fast, phi_fast);
        EXPECT_TRUE(same_bits(phi_fast, phi_ref));
        EXPECT_GT(*std::max_element(phi_ref.begin(), phi_ref.end()), 0.0);
      }
    }
}

TEST_P(KernelBuilds, GiveTheSameBitsRankByRank) {
  // A run on several MPI ranks (decomposition.hpp) computes each rank's tiles with only
  // its own bond bits and its own and its ghosts' displacements: here every other point's
  // displacement is NaN and every other tile's bits are flipped while a rank computes, and
  // the ranks' results put together must be the one-process result.
  const auto [isa, precision] = GetParam();
  if (!isa_available(isa)) GTEST_SKIP() << to_string(isa) << " is not available on this CPU or build";
  for (const Layout& layout : layouts)
    for (const int ranks : {2, 3, 5})
      for (const Variant v :
           {Variant{true, true, false}, Variant{true, true, true}, Variant{true, true, false, true}}) {
        SCOPED_TRACE(std::string(layout.name) + ", " + std::to_string(ranks) + " ranks, surface correction " +
                     (v.surface ? "on" : "off") + (v.turned ? ", turned lattice" : ""));
        const ThreadCount threads(layout.threads);
        Model ref = build_model(kernel_scene(v, precision), layout.order, Isa::scalar, layout.strip_width);
        Model fast = ref;
        fast.kernel.isa = isa;
        Fields f_ref = deformed_field(ref, 5), f_split = f_ref;
        std::vector<double> e_ref(f_ref.size()), e_split(f_ref.size(), -1.0);
        const std::int64_t broke_ref = compute_forces(ref.kernel, ref.stencil, ref.law, ref.bonds, f_ref, e_ref.data());
        std::vector<std::uint8_t> bits_split = fast.bonds.intact;
        std::int64_t broke_split = 0;
        const std::size_t K = fast.bonds.family;
        for (int r = 0; r < ranks; ++r) {
          const Decomposition d = decompose(fast.bonds, ranks, r);
          Model rank_model = fast;
          Fields f = f_split;
          std::vector<bool> known(f.size(), false);
          for (std::size_t i = d.point_begin; i < d.point_end; ++i) known[i] = true;
          for (const Decomposition::Peer& p : d.peers)
            for (std::int32_t j : p.recv) known[std::size_t(j)] = true;
          for (std::size_t i = 0; i < f.size(); ++i)
            if (!known[i]) f.ux[i] = f.uy[i] = std::nan("");
          for (std::size_t b = 0; b < rank_model.bonds.intact.size(); ++b)
            if (b / K < d.tiles.begin || b / K >= d.tiles.end) rank_model.bonds.intact[b] ^= 0xff;
          std::vector<double> e(f.size(), -1.0);
          broke_split += compute_forces(rank_model.kernel, rank_model.stencil, rank_model.law, rank_model.bonds, f,
                                        e.data(), d.tiles);
          for (std::size_t i = d.point_begin; i < d.point_end; ++i) {
            f_split.fx[i] = f.fx[i];
            f_split.fy[i] = f.fy[i];
            e_split[i] = e[i];
          }
          for (std::size_t b = d.tiles.begin * K; b < d.tiles.end * K; ++b) bits_split[b] = rank_model.bonds.intact[b];
        }
        EXPECT_GT(broke_ref, 50);
        EXPECT_EQ(broke_split, broke_ref);
        EXPECT_EQ(bits_split, ref.bonds.intact);
        EXPECT_TRUE(same_bits(f_split.fx, f_ref.fx));
        EXPECT_TRUE(same_bits(f_split.fy, f_ref.fy));
        EXPECT_TRUE(same_bits(e_split, e_ref));
      }
}

TEST_P(KernelBuilds, CarryANonFiniteDisplacementIntoTheForce) {
  // The integrator detects a failing run from its forces: a NaN must not be masked.
  const auto [isa, precision] = GetParam();
  if (!isa_available(isa)) GTEST_SKIP() << to_string(isa) << " is not available on this CPU or build";
  Model m = build_model(kernel_scene({true, false}, precision), PointOrder::morton, isa);
  Fields f(m.lattice.size());
  const std::int32_t i = m.lattice.find(m.lattice.nx / 2, 2);
  f.ux[i] = std::nan("");
  compute_forces(m.kernel, m.stencil, m.law, m.bonds, f);
  EXPECT_TRUE(std::isnan(f.fx[i]));
  m.bonds.for_each_bond(i, [&](std::size_t, std::int32_t j) { EXPECT_TRUE(std::isnan(f.fx[j])) << j; });
}

TEST(KernelArrays, Are64ByteAligned) {
  // A tile's 8 doubles are one cache line only if the arrays start on one
  // (aligned_vector.hpp); std::vector's allocations of these sizes start 16 bytes past one.
  const Model m = build_model(kernel_scene({true, true}), PointOrder::row_major, Isa::scalar);
  const Fields f(m.lattice.size());
  auto offset = [](const void* p) { return reinterpret_cast<std::uintptr_t>(p) % 64; };
  for (const FieldArray* a : {&f.ux, &f.uy, &f.vx, &f.vy, &f.fx, &f.fy}) EXPECT_EQ(offset(a->data()), 0u);
  EXPECT_EQ(offset(m.bonds.neighbor.data()), 0u);
  ASSERT_FALSE(m.bonds.break_q.empty());
  EXPECT_EQ(offset(m.bonds.break_q.data()), 0u);
}

INSTANTIATE_TEST_SUITE_P(Isa, KernelBuilds,
                         ::testing::Combine(::testing::Values(Isa::sse2, Isa::avx2, Isa::avx512),
                                            ::testing::Values(Precision::double_precision, Precision::mixed)),
                         [](const auto& info) {
                           return std::string(to_string(std::get<0>(info.param))) +
                                  (std::get<1>(info.param) == Precision::mixed ? "_mixed" : "");
                         });

}  // namespace
