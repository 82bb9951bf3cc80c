# Benchmarks (Google Benchmark): kernel micro-benchmarks and whole-scene runs.
# Run them with tools/bench.sh, which records the JSON next to the committed baseline.
find_package(benchmark REQUIRED)

foreach(name bench_kernels bench_scene)
  add_executable(${name} ${name}.cpp bench_common.cpp)
  target_link_libraries(${name} PRIVATE orthopd_core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE ORTHOPD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             ORTHOPD_REVISION="${ORTHOPD_REVISION}")
endforeach()
