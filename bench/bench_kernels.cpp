// Micro-benchmarks of the force and damage kernels on the paper's 70k plate
// (concrete-iso, 68,024 points, 940,980 bonds), one force evaluation per iteration, on a
// displacement field that stretches every bond without breaking any (so every iteration
// does the same work). Rate counter: bond updates per second (pairs per evaluation); the
// force benchmarks also give the time per point, the share of neighbour sets loaded as one
// vector (Bonds::run_fraction) and the model's bytes per bond, for plates whose points differ.
//
//   bench_kernels --benchmark_filter=Forces/iso    (tools/bench.sh runs them all)
//   Forces/fiber-30-turned/...                     the lattice turned by 30 deg with the
//                                                  fibers (concrete-30, 68,022 points),
//                                                  against Forces/fiber-45 and Forces/fiber,
//                                                  the same plate on the axis-aligned lattice
//   Forces/iso-mixed/..., weibull-mixed, fiber-mixed  numerics.precision = "mixed" (docs/model.md
//                                                  section 19), against Forces/iso, ...
//   Gathers/scattered|whole-tiles/...              concrete-0 with sets gathered instead of
//                                                  loaded, down to concrete-30's run fraction
//   StripWidth/dx=<mm>/w=<columns>/...             the column strips' width, on the 70k
//                                                  plate and the 1.1-million-point one
#include <benchmark/benchmark.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>

#include "orthopd/kernels/forces.hpp"
#include "orthopd/observers/damage.hpp"
#include "bench_common.hpp"

using namespace orthopd;

namespace {

// The scene variants a kernel specialises for: the homogeneous isotropic plate with and
// without contact, Weibull critical stretch per bond, fibers (orthotropic, theta = 0), and
// the surface correction's stiffness factor per bond. Then the fibers at 30 deg on the
// lattice turned with them (docs/model.md section 18: the same kernel, its box's sites
// outside the plate not stored) and at 45 deg on the axis-aligned lattice, the same plate.
struct SceneVariant {
  const char* name;
  const char* scene;
  std::vector<std::string> overrides;
};
const SceneVariant variants[] = {
    {"iso", "concrete-iso", {}},
    {"iso-no-contact", "concrete-iso", {"contact.enabled=false"}},
    {"weibull", "concrete-iso-m10", {}},
    {"fiber", "concrete-0", {}},
    {"iso-surface", "concrete-iso", {"material.surface_correction=\"energy\""}},
    {"fiber-45", "concrete-45", {}},
    {"fiber-30-turned", "concrete-30", {}},
    {"iso-mixed", "concrete-iso", {"numerics.precision=\"mixed\""}},
    {"weibull-mixed", "concrete-iso-m10", {"numerics.precision=\"mixed\""}},
    {"fiber-mixed", "concrete-0", {"numerics.precision=\"mixed\""}},
};

const SceneVariant& variant(const std::string& name) {
  return *std::find_if(std::begin(variants), std::end(variants), [&](const SceneVariant& v) { return v.name == name; });
}

// 0.1 % stretch along y plus noise: every bond loaded, none past s0 = 0.02.
Fields loaded_field(const Model& m) {
  Fields f(m.lattice.size());
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> noise(-1e-3 * m.lattice.dx, 1e-3 * m.lattice.dx);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f.ux[i] = noise(rng);
    f.uy[i] = 1e-3 * m.lattice.y[i] + noise(rng);
  }
  return f;
}

// Models are built once per (variant, configuration) and reused across threads counts.
Model& model_for(const SceneVariant& v, const bench::Config& c) {
  static std::map<std::string, std::unique_ptr<Model>> cache;
  const std::string key = std::string(v.name) + "|" + c.name + "|" + std::to_string(c.max_strip_width);
  auto it = cache.find(key);
  if (it == cache.end()) {
    it = cache.emplace(key, std::make_unique<Model>(bench::build(bench::paper_scene(v.scene, v.overrides), c))).first;
  }
  return *it->second;
}

void time_forces(benchmark::State& state, Model& m, bool energy) {
  omp_set_num_threads(int(state.range(0)));
  Fields f = loaded_field(m);
  std::vector<double> point_energy(energy ? f.size() : 0);
  for (auto _ : state) {
    const std::int64_t broke =
        compute_forces(m.kernel, m.stencil, m.law, m.bonds, f, energy ? point_energy.data() : nullptr);
    benchmark::DoNotOptimize(broke);
    benchmark::ClobberMemory();
  }
  const double pairs = double(m.bonds.pairs()), points = double(m.lattice.size());
  state.counters["bond_updates_per_s"] =
      benchmark::Counter(pairs * double(state.iterations()), benchmark::Counter::kIsRate);
  // Seconds per point and evaluation (the inverse of a rate): plates of slightly different
  // point counts compare by it.
  state.counters["s_per_point"] = benchmark::Counter(points * double(state.iterations()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["pairs"] = pairs;
  state.counters["points"] = points;
  state.counters["neighbour_runs"] = m.bonds.run_fraction();
  state.counters["bytes_per_bond"] = double(m.bytes()) / pairs;
  state.counters["threads"] = double(state.range(0));
}

void forces(benchmark::State& state, const SceneVariant* v, bench::Config c, bool energy) {
  time_forces(state, model_for(*v, c), energy);
}

// What gathers cost by themselves: concrete-0 (the same points, bonds and law) with more of
// its (tile, offset) sets gathered instead of loaded, down to the turned plate's run
// fraction; either sets one by one, scattered, or every offset of whole tiles, as where a
// turned plate's tiles cross the ends of its rows. The forces are the same bits.
enum class Gathers { scattered, whole_tiles };

// A fixed pseudo-random order of the sets or tiles (splitmix64's finaliser).
std::uint64_t mixed(std::uint64_t x) {
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

void gather_more(Bonds& bonds, double run_fraction, Gathers how) {
  const std::size_t K = bonds.family, sets = bonds.run_start.size();
  std::int64_t excess = 0;
  for (std::int32_t r : bonds.run_start) excess += r >= 0;
  excess -= std::int64_t(std::ceil(run_fraction * double(sets)));
  const std::size_t units = how == Gathers::scattered ? sets : sets / K;
  std::vector<std::size_t> order(units);
  for (std::size_t u = 0; u < units; ++u) order[u] = u;
  std::sort(order.begin(), order.end(), [](std::size_t a, std::size_t b) { return mixed(a) < mixed(b); });
  for (std::size_t n = 0; n < units && excess > 0; ++n) {
    const std::size_t first = how == Gathers::scattered ? order[n] : order[n] * K;
    for (std::size_t s = first; s < first + (how == Gathers::scattered ? 1 : K); ++s) {
      excess -= bonds.run_start[s] >= 0;
      bonds.run_start[s] = -1;
    }
  }
}

void gathers(benchmark::State& state, Gathers how, bench::Config c) {
  static std::map<std::pair<Gathers, std::string>, std::unique_ptr<Model>> cache;
  std::unique_ptr<Model>& m = cache[{how, c.name}];
  if (!m) {
    m = std::make_unique<Model>(model_for(variant("fiber"), c));
    gather_more(m->bonds, model_for(variant("fiber-30-turned"), c).bonds.run_fraction(), how);
  }
  time_forces(state, *m, false);
}

void damage(benchmark::State& state, bench::Config c) {
  omp_set_num_threads(int(state.range(0)));
  Model& m = model_for(variants[0], c);
  std::vector<double> phi;
  for (auto _ : state) {
    compute_damage(m, phi);
    benchmark::DoNotOptimize(phi.data());
  }
  state.counters["bond_updates_per_s"] =
      benchmark::Counter(double(m.bonds.pairs()) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["threads"] = double(state.range(0));
}

}  // namespace

int main(int argc, char** argv) {
  bench::add_context();
  for (const bench::Config& c : bench::configs()) {
    for (const SceneVariant& v : variants) {
      benchmark::RegisterBenchmark(("Forces/" + std::string(v.name) + "/" + c.name).c_str(), forces, &v, c, false)
          ->Arg(1)
          ->Arg(2)
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    }
    benchmark::RegisterBenchmark(("ForcesWithEnergy/iso/" + c.name).c_str(), forces, &variants[0], c, true)
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("Damage/iso/" + c.name).c_str(), damage, c)
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
  // Strip widths for the widest build in column strips (w=0: the model's choice): narrow
  // strips break more neighbour runs at their edges, wide ones spread a horizon's rows
  // past the cache. The 70k plate is 350 columns wide, the 1.1M one 1,400.
  const bench::Config widest = bench::configs().back();
  static const SceneVariant fine[] = {{"dx=0.2e-3", "concrete-iso", {}},
                                      {"dx=0.05e-3", "concrete-iso", {"lattice.dx=0.05e-3"}}};
  for (const SceneVariant& v : fine) {
    for (const std::int32_t w : {0, 64, 128, 256, 512, 1024}) {
      bench::Config c = widest;
      c.max_strip_width = w;
      c.name += "/w=" + std::to_string(w);
      benchmark::RegisterBenchmark(
          ("StripWidth/" + std::string(v.name) + "/w=" + std::to_string(w) + "/" + widest.name).c_str(), forces, &v, c,
          false)
          ->Arg(2)
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
  for (const auto& [name, how] : {std::pair{"scattered", Gathers::scattered}, {"whole-tiles", Gathers::whole_tiles}}) {
    benchmark::RegisterBenchmark(("Gathers/" + std::string(name) + "/" + widest.name).c_str(), gathers, how, widest)
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
