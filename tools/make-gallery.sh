#!/usr/bin/env bash
# Makes docs/gallery.md and docs/gallery/*.png: OrthoPD's damage images of every paper case
# at the paper's figure times, beside the paper's captions (tools/make_gallery.py).
#
#   bash tools/make-gallery.sh [--threads N] [--runs DIR] [--skip-runs]
#
# Builds the solver (build/, as tools/build.sh configured it), runs the 16 paper scenes into
# runs/gallery/ (about 10 minutes on 2 cores) and writes the page. --skip-runs remakes the
# page from the runs already there.
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian's python3 has python3-matplotlib and python3-h5py (tools/setup.sh); another
# python3 earlier on PATH (pyenv, a venv) may not.
python=""
for candidate in python3 /usr/bin/python3; do
  if command -v "$candidate" > /dev/null && "$candidate" -c "import matplotlib, PIL" 2> /dev/null; then
    python="$candidate"
    break
  fi
done
if [[ -z "$python" ]]; then
  echo "make-gallery: no python3 with matplotlib (bash tools/setup.sh installs python3-matplotlib)" >&2
  exit 1
fi
if [[ ! -d build ]]; then
  echo "make-gallery: no build/ folder (bash tools/build.sh)" >&2
  exit 1
fi
cmake --build build --target orthopd > /dev/null
exec "$python" tools/make_gallery.py "$@"
