// Whole-scene benchmarks: the time loop of a full run (forces, integration, damage and
// metrics; no files written), timed by the run itself (RunResult::loop_s).
//
//   Scene/concrete-iso/<config>/<threads>   2,000 steps of the paper's 70k plate
//   Scaling/dx=<mm>/<config>/<threads>      200 steps at dx = 0.5, 0.2, 0.1, 0.05 mm
//                                           (11,200 to 1.1 million lattice sites)
//   WidePlate/10000x100/<config>/<threads>  200 steps of a 2 m x 20 mm plate, per point
//   Sampling/concrete-iso/dt=<s>/every=<n>/<config>/2  the 70k plate to 20 us at dt =
//                                           1e-8 and 5e-8 s (metrics.interval 1e-7 s: 10
//                                           and 2 steps a sample) and at 0.9 dt_crit sampled
//                                           every step, each also sampled only at the end
//                                           (every=end): what sampling costs, with the
//                                           energies tracked as `orthopd run` tracks them
//                                           (docs/performance.md, "Sampling")
//   Fibers/concrete-<theta>/<config>/<threads>  2,000 steps of the 70k plate with fibers:
//                                           at 30 deg on the lattice turned with them
//                                           (68,022 points), at 45 and 0 deg on the
//                                           axis-aligned one (68,024)
//   Mixed/concrete-iso/<config>/<threads>   Scene/concrete-iso in mixed precision
//                                           (numerics.precision = "mixed")
//   TimeToSolution/concrete-iso/<setting>/<config>/2  the whole paper run (22 us) at the
//                                           paper's dt, at 2.5e-8 s (mixed) and at 5e-8 s, in
//                                           double and mixed
//
// Counters: ms per step, bond updates per second (pairs x steps / loop time), point
// steps per second, ns per point-step, bytes per bond of the whole model, and the share
// of neighbour sets loaded as one vector (Bonds::run_fraction).
#include <benchmark/benchmark.h>

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "orthopd/solvers/run.hpp"
#include "bench_common.hpp"

using namespace orthopd;

namespace {

void report(benchmark::State& state, const Model& m, const RunResult& r) {
  const double steps = double(r.steps), points = double(m.lattice.size());
  state.counters["ms_per_step"] = 1e3 * r.loop_s / steps;
  state.counters["bond_updates_per_s"] = double(m.bonds.pairs()) * steps / r.loop_s;
  state.counters["point_steps_per_s"] = points * steps / r.loop_s;
  state.counters["ns_per_point_step"] = 1e9 * r.loop_s / (points * steps);
  state.counters["points"] = points;
  state.counters["strip_columns"] = double(m.lattice.strip_width);  // 0 in Morton order
  state.counters["bytes_per_bond"] = double(m.bytes()) / double(m.bonds.pairs());
  state.counters["neighbour_runs"] = m.bonds.run_fraction();
  state.counters["forces_share"] = r.phases.forces / r.loop_s;
  state.counters["sampling_share"] = r.phases.sampling(r.steps) / r.loop_s;  // docs/performance.md, "Sampling"
  state.counters["threads"] = double(state.range(0));
}

void run_scene_of(benchmark::State& state, const Scene& scene, const bench::Config& c, bool track_energy) {
  omp_set_num_threads(int(state.range(0)));
  for (auto _ : state) {
    Model m = bench::build(scene, c);  // a fresh model each time: runs break bonds
    RunOptions quiet;
    quiet.log = false;
    quiet.track_energy = track_energy;
    const RunResult r = run_model(m, quiet);
    state.SetIterationTime(r.loop_s);
    report(state, m, r);
  }
}

void run_scene(benchmark::State& state, Scene scene, bench::Config c) { run_scene_of(state, scene, c, false); }
// As `orthopd run` does, the strain energy tracked at the energy samples.
void run_scene_with_energy(benchmark::State& state, Scene scene, bench::Config c) {
  run_scene_of(state, scene, c, true);
}

// x with `digits` significant digits, as a scene value or a benchmark name.
std::string number(double x, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*g", digits, x);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  bench::add_context();
  const Scene plate = bench::paper_scene("concrete-iso", {"time.end=2e-5"});
  // The reference, every storage order of the widest build, and the default column strips
  // of the others (bench_kernels compares every configuration kernel by kernel).
  const std::vector<bench::Config> all = bench::configs();
  const Isa widest = all.back().isa;
  for (const bench::Config& c : all) {
    if (c.isa != Isa::scalar && c.isa != widest && c.order != PointOrder::column_strips) continue;
    benchmark::RegisterBenchmark(("Scene/concrete-iso/" + c.name).c_str(), run_scene, plate, c)
        ->Arg(1)
        ->Arg(2)
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kSecond);
  }
  // Scaling, for the widest build: row-major order and the default column strips.
  for (const char* dx : {"0.5e-3", "0.2e-3", "0.1e-3", "0.05e-3"}) {
    const Scene s = bench::paper_scene("concrete-iso", {std::string("lattice.dx=") + dx, "time.end=2e-6",
                                                        "metrics.damage_at=[1e-6]", "output.image_at=[1e-6]"});
    for (const bench::Config& c : all) {
      if (c.isa != widest || c.order == PointOrder::morton) continue;
      benchmark::RegisterBenchmark(("Scaling/dx=" + std::string(dx) + "/" + c.name).c_str(), run_scene, s, c)
          ->Arg(2)
          ->Iterations(1)
          ->UseManualTime()
          ->Unit(benchmark::kSecond);
    }
  }
  // A plate 10,000 columns wide (2 m x 20 mm at dx = 0.2 mm, 1 million points): wider
  // than the kernel's strip budget (forces.hpp: per_point_strip_columns), so the
  // default strips are narrower than row-major order's one strip.
  const Scene wide = bench::paper_scene("concrete-iso", {"plate.width=2.0", "plate.height=20e-3", "time.end=2e-6",
                                                         "metrics.damage_at=[1e-6]", "output.image_at=[]"});
  for (const bench::Config& c : all) {
    if (c.isa != widest || c.order == PointOrder::morton) continue;
    benchmark::RegisterBenchmark(("WidePlate/10000x100/" + c.name).c_str(), run_scene, wide, c)
        ->Arg(2)
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kSecond);
  }
  // Sampling at any dt, for the default build: 10, 2 and 1 steps a sample (the last at 0.9
  // dt_crit, which divides no 1e-7 s interval), and one sample at the end of the same run.
  const double dt_crit = bench::build(plate, all.back()).dt_crit;
  const std::pair<double, int> cadences[] = {{1e-8, 10}, {5e-8, 2}, {0.9 * dt_crit, 1}};
  for (const auto& [dt, every] : cadences) {
    const std::int64_t steps = std::int64_t(std::ceil(2e-5 / dt - 1e-9));
    for (const std::int64_t n : {std::int64_t(every), steps}) {
      const Scene s = bench::paper_scene("concrete-iso", {"time.end=2e-5", "time.dt=" + number(dt, 17),
                                                          "metrics.interval=" + number(double(n) * dt, 17)});
      const std::string name = "Sampling/concrete-iso/dt=" + number(dt, 3) +
                               "/every=" + (n == steps ? std::string("end") : std::to_string(n)) + "/" +
                               all.back().name;
      benchmark::RegisterBenchmark(name.c_str(), run_scene_with_energy, s, all.back())
          ->Arg(2)
          ->Iterations(1)
          ->UseManualTime()
          ->Unit(benchmark::kSecond);
    }
  }
  // The turned lattice's cost (docs/performance.md, "A turned lattice"): the default build on the fiber plates, turned
  // (concrete-30) and not (concrete-45, concrete-0). Not under Scene/: that table is concrete-iso's.
  for (const char* name : {"concrete-30", "concrete-45", "concrete-0"}) {
    const bench::Config& c = all.back();
    benchmark::RegisterBenchmark(("Fibers/" + std::string(name) + "/" + c.name).c_str(), run_scene,
                                 bench::paper_scene(name, {"time.end=2e-5"}), c)
        ->Arg(1)
        ->Arg(2)
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kSecond);
  }
  // Mixed precision (docs/model.md section 19): the 2,000 steps of Scene/, and the whole
  // paper run at the paper's step, at 2.5e-8 s and at 5e-8 s (docs/accuracy.md says what each
  // costs in accuracy).
  const bench::Config& fastest = all.back();
  benchmark::RegisterBenchmark(("Mixed/concrete-iso/" + fastest.name).c_str(), run_scene,
                               bench::paper_scene("concrete-iso", {"time.end=2e-5", "numerics.precision=\"mixed\""}),
                               fastest)
      ->Arg(1)
      ->Arg(2)
      ->Iterations(1)
      ->UseManualTime()
      ->Unit(benchmark::kSecond);
  const std::pair<const char*, std::vector<std::string>> settings[] = {
      {"paper", {}},
      {"mixed", {"numerics.precision=\"mixed\""}},
      {"dt=2.5e-8-mixed", {"time.dt=2.5e-8", "numerics.precision=\"mixed\""}},
      {"dt=5e-8", {"time.dt=5e-8"}},
      {"dt=5e-8-mixed", {"time.dt=5e-8", "numerics.precision=\"mixed\""}}};
  for (const auto& [name, sets] : settings) {
    benchmark::RegisterBenchmark(("TimeToSolution/concrete-iso/" + std::string(name) + "/" + fastest.name).c_str(),
                                 run_scene, bench::paper_scene("concrete-iso", sets), fastest)
        ->Arg(2)
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kSecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
