// Micro-benchmarks of the force and damage kernels on the paper's 70k plate
// (concrete-iso, 68,024 points, 940,980 bonds), one force evaluation per iteration, on a
// displacement field that stretches every bond without breaking any (so every iteration
// does the same work). Rate counter: bond updates per second (pairs per evaluation).
//
//   bench_kernels --benchmark_filter=Forces/iso    (tools/bench.sh runs them all)
//   StripWidth/dx=<mm>/w=<columns>/...             the column strips' width, on the 70k
//                                                  plate and the 1.1-million-point one
#include <benchmark/benchmark.h>

#include <omp.h>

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
// the surface correction's stiffness factor per bond.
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
};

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

void forces(benchmark::State& state, const SceneVariant* v, bench::Config c, bool energy) {
  omp_set_num_threads(int(state.range(0)));
  Model& m = model_for(*v, c);
  Fields f = loaded_field(m);
  std::vector<double> point_energy(energy ? f.size() : 0);
  for (auto _ : state) {
    const std::int64_t broke =
        compute_forces(m.kernel, m.stencil, m.law, m.bonds, f, energy ? point_energy.data() : nullptr);
    benchmark::DoNotOptimize(broke);
    benchmark::ClobberMemory();
  }
  const double pairs = double(m.bonds.pairs());
  state.counters["bond_updates_per_s"] =
      benchmark::Counter(pairs * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["pairs"] = pairs;
  state.counters["threads"] = double(state.range(0));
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
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
