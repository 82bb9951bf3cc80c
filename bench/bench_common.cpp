#include "bench_common.hpp"

#include <benchmark/benchmark.h>

#include <fstream>

#include "orthopd/kernels/simd_isa.hpp"
#include "orthopd/scene/scene_loader.hpp"

namespace orthopd::bench {

Scene paper_scene(const std::string& name, const std::vector<std::string>& overrides) {
  std::vector<Override> parsed;
  for (const std::string& o : overrides) parsed.push_back(parse_override(o));
  return load_scene(std::string(ORTHOPD_SOURCE_DIR) + "/scenes/" + name + ".toml", parsed);
}

std::vector<Config> configs() {
  std::vector<Config> out{{Isa::scalar, PointOrder::row_major, "scalar/reference/row-major"}};
  for (Isa isa : available_isas()) {
    if (isa == Isa::scalar) continue;
    const std::string n = to_string(isa);
    out.push_back({isa, PointOrder::morton, n + "/per-point/morton"});
    out.push_back({isa, PointOrder::row_major, n + "/per-point/row-major"});
    out.push_back({isa, PointOrder::column_strips, n + "/per-point/strips"});
  }
  return out;
}

Model build(const Scene& scene, const Config& config) {
  return build_model(scene, config.order, config.isa, config.max_strip_width);
}

void add_context() {
  benchmark::AddCustomContext("orthopd_revision", ORTHOPD_REVISION);
  std::string isas;
  for (Isa isa : available_isas()) isas += std::string(isas.empty() ? "" : ",") + to_string(isa);
  benchmark::AddCustomContext("orthopd_isas", isas);
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      benchmark::AddCustomContext("cpu_model", line.substr(line.find(':') + 2));
      break;
    }
  }
}

}  // namespace orthopd::bench
