#pragma once
// What the benchmarks share: the paper's 70k plate, the kernel configurations they
// compare, and the run context written into every JSON result.

#include <string>
#include <vector>

#include "orthopd/model.hpp"

namespace orthopd::bench {

// A scene from scenes/, with overrides ("time.end=2e-5").
Scene paper_scene(const std::string& name, const std::vector<std::string>& overrides = {});

// A kernel configuration: instruction set, bond layout and storage order.
struct Config {
  Isa isa;
  bool pairs;
  PointOrder order;
  std::string name;  // "avx512/pairs/row-major"
};

// Every configuration this CPU runs: the scalar reference, and each vector build in the
// per-point layout (Morton and row-major order) and the pair layout (row-major).
std::vector<Config> configs();

Model build(const Scene& scene, const Config& config);

// Revision, CPU model and instruction sets, recorded in the JSON context.
void add_context();

}  // namespace orthopd::bench
