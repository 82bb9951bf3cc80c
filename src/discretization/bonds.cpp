#include "orthopd/discretization/bonds.hpp"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <span>

#include "orthopd/discretization/crack_cut.hpp"
#include "orthopd/discretization/flaw_grid.hpp"
#include "orthopd/discretization/weibull.hpp"
#include "orthopd/law/law_single.hpp"
#include "orthopd/support/setup_progress.hpp"

namespace orthopd {

std::size_t Bonds::bytes() const {
  return neighbor.size() * sizeof(neighbor[0]) + intact.size() * sizeof(intact[0]) +
         run_start.size() * sizeof(run_start[0]) + break_q.size() * sizeof(double) +
         stiffness_scale.size() * sizeof(double) +
         (break_p_single.size() + stiffness_scale_single.size()) * sizeof(float);
}

double Bonds::run_fraction() const {
  std::size_t runs = 0;
  for (std::int32_t r : run_start) runs += r >= 0;
  return run_start.empty() ? 0.0 : double(runs) / double(run_start.size());
}

namespace {

// Every slot's neighbour; every bond intact. Returns the number of directed bonds.
std::size_t link_neighbours(Bonds& bonds, const Lattice& lat, const Stencil& st, SetupProgress& progress) {
  progress.phase("bonds");
  std::size_t directed = 0;
  for (std::size_t i = 0; i < lat.size(); ++i) {
    progress.at(i, lat.size());
    for (std::size_t k = 0; k < st.size(); ++k) {
      const std::int32_t j = lat.find(lat.ix[i] + st.a[k], lat.iy[i] + st.b[k]);
      bonds.neighbor[bonds.slot(i, k)] = j < 0 ? static_cast<std::int32_t>(i) : j;
      if (j < 0) continue;
      bonds.set_intact(i, k, true);
      ++directed;
    }
  }
  return directed;
}

// Breaks the bonds that cross a pre-existing crack. Each point tests only the cracks its
// grid cell lists (flaw_grid.hpp), every crack that can cut a bond of it: the same bonds
// as testing every crack. Returns the number of directed bonds cut.
std::size_t cut_by_cracks(Bonds& bonds, const Scene& scene, const Lattice& lat, const Stencil& st,
                          SetupProgress& progress) {
  if (scene.cracks.empty()) return 0;
  progress.phase("cracks");
  const double tol = 1e-9 * lat.dx;
  const double longest = *std::max_element(st.length.begin(), st.length.end());
  const FlawGrid grid = FlawGrid::of_cracks(scene, lat, longest, tol);
  const std::vector<CrackLine> lines(scene.cracks.begin(), scene.cracks.end());
  std::size_t cut_directed = 0;
  for (std::size_t i = 0; i < lat.size(); ++i) {
    progress.at(i, lat.size());
    const std::span<const std::int32_t> near = grid.near(lat.ix[i], lat.iy[i]);
    if (near.empty()) continue;
    const Vec2 p{lat.x[i], lat.y[i]};
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      const Vec2 q{lat.x[j], lat.y[j]};
      bool cut = false;
      for (const std::int32_t c : near) cut = cut || lines[std::size_t(c)].cuts(p, q, tol);
      if (!cut) return;
      bonds.set_intact(i, k, false);
      ++cut_directed;
    });
  }
  return cut_directed;
}

}  // namespace

Bonds build_bonds(const Scene& scene, const Lattice& lat, const Stencil& st, const BondLaw& law,
                  SetupProgress* progress_in) {
  SetupProgress quiet(false);
  SetupProgress& progress = progress_in ? *progress_in : quiet;
  Bonds bonds;
  const std::size_t n = lat.size();
  bonds.points = n;
  bonds.family = st.size();
  bonds.tiles = (n + Bonds::tile - 1) / Bonds::tile;
  const std::size_t slots = bonds.tiles * bonds.family * Bonds::tile;
  bonds.neighbor.resize(slots);
  bonds.intact.assign(bonds.tiles * bonds.family, 0);
  // Lanes past the last point point at point 0: in range for gathers, never intact.
  for (std::size_t s = 0; s < slots; ++s) bonds.neighbor[s] = 0;

  const std::size_t directed = link_neighbours(bonds, lat, st, progress);
  bonds.pair_count = directed / 2;
  bonds.run_start.assign(bonds.tiles * bonds.family, -1);
  for (std::size_t t = 0; t < n / Bonds::tile; ++t) {  // full tiles only
    for (std::size_t k = 0; k < st.size(); ++k) {
      const std::int32_t* j = &bonds.neighbor[(t * st.size() + k) * Bonds::tile];
      bool consecutive = true;
      for (std::size_t lane = 0; lane < Bonds::tile; ++lane) {
        // A lane without a bond points at its own point and breaks the run.
        consecutive = consecutive && j[lane] == j[0] + std::int32_t(lane) &&
                      j[lane] != std::int32_t(t * Bonds::tile + lane);
      }
      if (consecutive) bonds.run_start[t * st.size() + k] = j[0];
    }
  }
  bonds.cut_by_cracks = cut_by_cracks(bonds, scene, lat, st, progress) / 2;

  if (scene.material.weibull) {
    progress.phase("weibull");
    const Weibull& wb = *scene.material.weibull;
    std::vector<double> factor(n);
    for (std::size_t i = 0; i < n; ++i) factor[i] = weibull_factor(wb.m, wb.seed, lat.ix[i], lat.iy[i]);
    // Empty slots keep the offset's value, so a kernel may load them like any other. The
    // threshold is formed here once, not by every bond on every step.
    bonds.break_q.assign(slots, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      progress.at(i, n);
      for (std::size_t k = 0; k < st.size(); ++k) bonds.break_q[bonds.slot(i, k)] = law.break_q[k];
      bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
        const double mean = 0.5 * (factor[i] + factor[j]);  // symmetric in i, j
        bonds.break_q[bonds.slot(i, k)] = break_q_of(law.crit_stretch[k] * mean);
      });
    }
  }
  return bonds;
}

void add_single_precision_slots(Bonds& bonds) {
  bonds.break_p_single.resize(bonds.break_q.size());
  for (std::size_t b = 0; b < bonds.break_q.size(); ++b) bonds.break_p_single[b] = break_p_single(bonds.break_q[b]);
  bonds.stiffness_scale_single.resize(bonds.stiffness_scale.size());
  for (std::size_t b = 0; b < bonds.stiffness_scale.size(); ++b)
    bonds.stiffness_scale_single[b] = float(bonds.stiffness_scale[b]);
}

std::size_t broken_pairs(const Bonds& bonds) {
  std::size_t intact = 0;
  for (std::uint8_t byte : bonds.intact) intact += static_cast<std::size_t>(std::popcount(byte));
  return bonds.pair_count - intact / 2;
}

std::int64_t bond_reach(const Bonds& bonds) {
  std::int64_t reach = 0;
  for (std::size_t i = 0; i < bonds.points; ++i) {
    bonds.for_each_bond(
        i, [&](std::size_t, std::int32_t j) { reach = std::max(reach, std::abs(std::int64_t(j) - std::int64_t(i))); });
  }
  return reach;
}

}  // namespace orthopd
