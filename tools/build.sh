#!/usr/bin/env bash
# Configures and builds OrthoPD (Release) in build/.
#   --sanitize   instead: the same with AddressSanitizer and UndefinedBehaviorSanitizer
#                (every finding fatal), without the benchmarks, in build-asan/
#   --mpi        instead: with MPI (Open MPI; tools/setup.sh --mpi installs it), without
#                the benchmarks, in build-mpi/ (its mpi tier runs mpirun -np 1, 2, 4)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build
options=(-DCMAKE_BUILD_TYPE=Release)
if [ "${1:-}" = "--sanitize" ]; then
  dir=build-asan
  options+=(-DORTHOPD_SANITIZE=ON -DORTHOPD_BUILD_BENCHMARKS=OFF)
elif [ "${1:-}" = "--mpi" ]; then
  dir=build-mpi
  options+=(-DORTHOPD_MPI=ON -DORTHOPD_BUILD_BENCHMARKS=OFF)
elif [ -n "${1:-}" ]; then
  echo "usage: bash tools/build.sh [--sanitize | --mpi]" >&2
  exit 2
fi
cmake -S . -B "$dir" "${options[@]}" > "$dir.log" 2>&1 || { cat "$dir.log"; exit 1; }
cmake --build "$dir" -j"$(nproc)" >> "$dir.log" 2>&1 || { tail -50 "$dir.log"; exit 1; }
echo "build: ok ($dir/orthopd)"
