#!/usr/bin/env bash
# Makes docs/separation/<scene>.png: a scene's damage images at the sample before t_fail and
# at t_fail, side by side (docs/separation.md, docs/model.md section 13).
#
#   bash tools/make-separation-images.sh [SCENE] [--threads N]    SCENE: default concrete-iso-m10
#
# Runs the scene twice into runs/separation/: once for its t_fail (metrics.json), once with
# images at t_fail - metrics.interval and t_fail; then pastes them with tools/montage.py.
set -euo pipefail
cd "$(dirname "$0")/.."
scene="concrete-iso-m10"
threads=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --threads) threads="${2:?--threads needs a number}"; shift 2 ;;
    *) scene="$1"; shift ;;
  esac
done
python=/usr/bin/python3
cmake --build build --target orthopd > /dev/null
out="runs/separation/$scene"
./build/orthopd run "scenes/$scene.toml" --out "$out-times" --threads "$threads" --no-images --no-fields > /dev/null
read -r before at < <("$python" -c "
import json, sys
m = json.load(open('$out-times/metrics.json'))
if m['t_fail'] is None: sys.exit('make-separation-images: $scene does not fail (t_fail null)')
print(repr(m['t_fail'] - m['sampling_interval']), repr(m['t_fail']))")
rm -rf "$out"
./build/orthopd run "scenes/$scene.toml" --out "$out" --threads "$threads" --no-fields \
  --set "output.image_at=[$before, $at]" > /dev/null
mkdir -p docs/separation
PYTHONPATH=tools "$python" tools/montage.py "$out" --columns 2 --out "docs/separation/$scene.png"
echo "docs/separation/$scene.png: t = $before s and t_fail = $at s"
