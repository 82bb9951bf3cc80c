#pragma once
// What the benchmarks share: the paper's 70k plate, the kernel configurations they
// compare, and the run context written into every JSON result.

#include <string>
#include <vector>

#include "orthopd/model/model.hpp"

namespace orthopd::bench {

// A scene from scenes/, with overrides ("time.end=2e-5").
Scene paper_scene(const std::string& name, const std::vector<std::string>& overrides = {});

// A kernel configuration: instruction set, storage order (and its strip width in
// column-strip order).
struct Config {
  Isa isa;
  PointOrder order;
  std::string name;                  // "avx512/per-point/strips"
  std::int32_t max_strip_width = 0;  // 0: the model's choice (per_point_strip_columns)
};

// Every configuration this CPU runs: the scalar reference, and each vector build in
// Morton, row-major and column-strip order (the default, last).
std::vector<Config> configs();

Model build(const Scene& scene, const Config& config);

// Revision, CPU model and instruction sets, recorded in the JSON context.
void add_context();

}  // namespace orthopd::bench
