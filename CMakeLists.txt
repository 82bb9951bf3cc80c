cmake_minimum_required(VERSION 3.25)
project(OrthoPD VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(ORTHOPD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ORTHOPD_BUILD_BENCHMARKS "Build the Google Benchmark harness (bench/)" ON)
option(ORTHOPD_MPI "Run on several processes with MPI (Open MPI from Debian; tools/build.sh --mpi)" OFF)
option(ORTHOPD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tools/build.sh --sanitize)" OFF)

# Results must not depend on whether the compiler fuses a*b+c: the golden crack times
# are compared bit for bit across machines, so contraction is off everywhere.
add_compile_options(-Wall -Wextra -ffp-contract=off)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(ORTHOPD_SANITIZE)
  # Every finding stops the process (no recovery), so a test that triggers one fails.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)   # scene files
find_package(CLI11 REQUIRED)          # command line
find_package(nlohmann_json REQUIRED)  # metrics.json, derived values, golden files
enable_language(C)                    # FindHDF5 probes its library with the C compiler
find_package(HDF5 REQUIRED COMPONENTS C)  # fields.h5 (Debian's serial libhdf5 1.10)
find_package(PNG REQUIRED)            # damage images
find_package(ZLIB REQUIRED)           # checkpoint checksums (CRC-32)
find_package(Boost 1.74 REQUIRED)     # Student t quantiles of the ensemble statistics (Boost.Math, header-only)

# Revision stamped into metrics.json and golden files.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE ORTHOPD_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT ORTHOPD_REVISION)
  set(ORTHOPD_REVISION "unknown")
endif()

file(GLOB ORTHOPD_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*/*.cpp)  # one folder per layer (docs/layout.md)
# One communicator (communicator.hpp): MPI_COMM_WORLD, or one rank in a build without MPI.
if(ORTHOPD_MPI)
  list(REMOVE_ITEM ORTHOPD_SOURCES ${CMAKE_SOURCE_DIR}/src/discretization/communicator_serial.cpp)
else()
  list(REMOVE_ITEM ORTHOPD_SOURCES ${CMAKE_SOURCE_DIR}/src/discretization/communicator_mpi.cpp)
endif()
add_library(orthopd_core STATIC ${ORTHOPD_SOURCES})

# The force kernel is built once per x86 instruction set and chosen at run time, so one
# binary runs the widest set of whatever machine it lands on (simd_isa.hpp). Only these
# files get the flags: nothing else may use instructions the CPU might lack.
# The integrator's loops select with conditional expressions; GCC vectorises those only when
# it may assume floating-point operations do not trap (the values are the same bits).
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/solvers/integrator.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
find_package(xsimd REQUIRED)  # header-only use: its xtl link dependency is not needed
target_include_directories(orthopd_core PRIVATE $<TARGET_PROPERTY:xsimd,INTERFACE_INCLUDE_DIRECTORIES>)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_definitions(orthopd_core PRIVATE ORTHOPD_X86_KERNELS=1)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/kernels/forces_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/kernels/forces_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512bw;-Wno-maybe-uninitialized")  # GCC 12 header: _mm512_sqrt_pd
else()
  target_compile_definitions(orthopd_core PRIVATE ORTHOPD_X86_KERNELS=0)
endif()
target_include_directories(orthopd_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
# Private headers are named by their layer: #include "kernels/force_kernels.hpp".
target_include_directories(orthopd_core PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(orthopd_core PRIVATE
  ORTHOPD_REVISION="${ORTHOPD_REVISION}" ORTHOPD_VERSION="${PROJECT_VERSION}")
target_link_libraries(orthopd_core PUBLIC OpenMP::OpenMP_CXX hdf5::hdf5
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json PNG::PNG ZLIB::ZLIB Boost::headers)
if(ORTHOPD_MPI)
  find_package(MPI REQUIRED COMPONENTS C)  # the C API, from C++
  target_link_libraries(orthopd_core PRIVATE MPI::MPI_C)
  target_compile_definitions(orthopd_core PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)  # no C++ bindings
endif()

add_executable(orthopd apps/orthopd/main.cpp)
target_link_libraries(orthopd PRIVATE orthopd_core CLI11::CLI11 nlohmann_json::nlohmann_json)

if(ORTHOPD_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(ORTHOPD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
