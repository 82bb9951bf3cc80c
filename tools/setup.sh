#!/usr/bin/env bash
# Installs everything OrthoPD builds, tests and reports with, from Debian 12 packages.
# Idempotent: packages already present are left as they are.
set -euo pipefail
packages=(
  build-essential cmake git pkg-config   # compiler (with OpenMP's libgomp), build, revision stamp
  libxsimd-dev                           # SIMD kernels (xsimd 8.1)
  libtomlplusplus-dev                    # scene files (TOML)
  libcli11-dev                           # command line
  nlohmann-json3-dev                     # metrics.json, golden files
  libhdf5-dev                            # field output (fields.h5, HDF5 C API)
  libpng-dev                             # damage images (PNG)
  zlib1g-dev                             # checkpoint checksums (CRC-32)
  libboost-dev                           # ensemble statistics: Student t quantiles (Boost.Math)
  libgtest-dev libgmock-dev              # tests
  clang libclang-rt-14-dev               # fuzzing the scene loader (clang 14 and its libFuzzer)
  clang-format-14                        # tools/format.sh: one pinned version, so CI's format check agrees everywhere
  libbenchmark-dev                       # benchmarks
  python3                                # tools/ report generators
  python3-matplotlib                     # tools/plot_runs.py, montage.py, make_gallery.py (brings Pillow: GIFs)
  python3-h5py                           # reading fields.h5 in tools and the tools test tier
  python3-scipy                          # tools/separation_study.py: max flow, shortest paths on the bonds
)
# With --mpi, also Open MPI for the build with MPI (tools/build.sh --mpi); the default
# build needs no MPI. With --lammps, also LAMMPS (binary lmp; it brings Open MPI's runtime)
# for tools/lammps_peer.py, the peer in the benchmark (docs/performance.md, "Against
# LAMMPS"); nothing else uses it.
for flag in "$@"; do
  case "$flag" in
    --mpi) packages+=(libopenmpi-dev openmpi-bin) ;;
    --lammps) packages+=(lammps) ;;
    *)
      echo "usage: bash tools/setup.sh [--mpi] [--lammps]" >&2
      exit 2
      ;;
  esac
done
# Not installed here, used when present: ffmpeg (MP4s of the damage images; large) and
# ParaView's pvpython (packages paraview, python3-paraview: the XDMF test; very large).
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [ "$(id -u)" != 0 ]; then
    echo "setup: missing packages ${missing[*]}; run as root (apt-get install)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "setup: all ${#packages[@]} packages present"
