#!/usr/bin/env bash
# Runs the paper's scenes and writes docs/results.md.
#
#   bash tools/run-paper-scenes.sh [--only PATTERN] [--threads N]
#
# Runs `build/orthopd run scenes/<name>.toml --out runs/<name>` for every scene in scenes/,
# then the other reading of the section 6 fiber angle (theta from the load axis):
# concrete-0 with material.theta = 90 into runs/concrete-0-from-load and concrete-45 with
# material.theta = 135 into runs/concrete-45-from-load; then the section 5.2 plates' checks
# (runs/<plate>-30us, runs/<plate>-section6-loading); then tools/make_results.py.
# Every section 6 run (concrete-*) also writes a damage snapshot at 11.3 us (fields.h5), from
# which tools/make_results.py reads the damage threshold that would give the paper's count.
# Builds nothing (build first: cmake --build build --target orthopd). Stops at the first
# failing run with its exit code; each run's output is in runs/<name>.log.
#
#   --only PATTERN   only the runs whose name matches the shell glob PATTERN
#                    ('concrete-iso*', plate-crack-0, concrete-45-from-load)
#   --threads N      OpenMP threads of each run (default: orthopd's, all cores)
#   --runs DIR       folder of the runs (default: runs)
#   --results FILE   the page tools/make_results.py writes (default: docs/results.md)
#   --set KEY=VALUE  passed to every run (repeatable), for quick checks: such runs are not the
#                    paper's scenes, so their page goes to DIR/results.md unless --results says
#                    otherwise. Paper scenes need their damage times inside a shortened run:
#                    --set time.end=2e-6 --set 'metrics.damage_at=[]' --set 'output.snapshot_at=[]'
# The solver is build/orthopd, or $ORTHOPD when set. Relative paths are from the repository root.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }

only="" threads="" runs="runs" results="" sets=()
while (($#)); do
  case "$1" in
    --only) only="${2:?--only needs a pattern}"; shift 2 ;;
    --threads) threads="${2:?--threads needs a number}"; shift 2 ;;
    --runs) runs="${2:?--runs needs a folder}"; shift 2 ;;
    --results) results="${2:?--results needs a file}"; shift 2 ;;
    --set) sets+=(--set "${2:?--set needs key=value}"); shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) echo "run-paper-scenes: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [[ -n "$threads" && ! "$threads" =~ ^[1-9][0-9]*$ ]]; then
  echo "run-paper-scenes: --threads must be a positive integer, not '$threads'" >&2
  exit 2
fi
if [[ -z "$results" ]]; then
  if ((${#sets[@]})); then results="$runs/results.md"; else results="docs/results.md"; fi
fi

bin="${ORTHOPD:-build/orthopd}"
if [[ ! -x "$bin" ]]; then
  echo "run-paper-scenes: $bin is not built (cmake --build build --target orthopd)" >&2
  exit 1
fi

# name|scene file|extra --set values of that run, separated by ';'
snapshot='output.fields=["damage"];output.snapshot_at=[11.3e-6]'  # the paper's count time (sec. 6.4)
jobs=()
while read -r name; do
  if [[ "$name" == concrete-* ]]; then jobs+=("$name|scenes/$name.toml|$snapshot"); else jobs+=("$name|scenes/$name.toml|"); fi
done < <(for scene in scenes/*.toml; do basename "$scene" .toml; done | LC_ALL=C sort)
jobs+=("concrete-0-from-load|scenes/concrete-0.toml|material.theta=90.0;$snapshot")
jobs+=("concrete-45-from-load|scenes/concrete-45.toml|material.theta=135.0;$snapshot")
# The section 5.2 plates' checks (PLATE_CHECKS in tools/make_results.py): the same loading run
# longer, and the section 6 loading.
for plate in plate-crack-0 plate-crack-45 plate-hole-0 plate-hole-45; do
  jobs+=("$plate-30us|scenes/$plate.toml|time.end=30e-6")
  jobs+=("$plate-section6-loading|scenes/$plate.toml|loading.mode=edge-velocity;loading.velocity=33.0;loading.ramp=5e-7;time.end=30e-6")
done

selected=()
for job in "${jobs[@]}"; do
  name="${job%%|*}"
  # shellcheck disable=SC2053  # $only is a glob on purpose
  if [[ -z "$only" || "$name" == $only ]]; then selected+=("$job"); fi
done
if ((${#selected[@]} == 0)); then
  echo "run-paper-scenes: no run matches --only '$only'" >&2
  exit 2
fi

# One line of the run's results, read from its metrics.json.
summary() {
  python3 - "$1" <<'EOF' 2>/dev/null || true
import json, sys
m = json.load(open(sys.argv[1]))
us = lambda t: "never" if t is None else f"{t * 1e6:.2f} us"
print(f"t_init_flaw {us(m['t_init_flaw'])}, t_edge {us(m['t_edge'])}, t_fail {us(m['t_fail'])}")
EOF
}

count=${#selected[@]} i=0
for job in "${selected[@]}"; do
  IFS='|' read -r name scene extra <<<"$job"
  i=$((i + 1))
  out="$runs/$name"
  log="$runs/$name.log"  # beside the run folder: OrthoPD writes only into a folder of its own
  mkdir -p "$runs"
  cmd=("$bin" run "$scene" --out "$out")
  [[ -n "$threads" ]] && cmd+=(--threads "$threads")
  if [[ -n "$extra" ]]; then
    IFS=';' read -ra extras <<<"$extra"
    for value in "${extras[@]}"; do cmd+=(--set "$value"); done
  fi
  ((${#sets[@]})) && cmd+=("${sets[@]}")
  start=$SECONDS
  rc=0
  "${cmd[@]}" >"$log" 2>&1 || rc=$?
  if ((rc != 0)); then
    echo "[$i/$count] $name: FAILED (exit $rc) after $((SECONDS - start)) s; $log:" >&2
    tail -n 5 "$log" | sed 's/^/    /' >&2
    exit "$rc"
  fi
  echo "[$i/$count] $name: ok in $((SECONDS - start)) s: $(summary "$out/metrics.json")"
done

# The reasons of the differences read fields.h5 with h5py: Debian's python3 has it
# (tools/setup.sh); another python3 earlier on PATH (pyenv, a venv) may not.
python=python3
python3 -c "import h5py" 2>/dev/null || python=/usr/bin/python3
"$python" tools/make_results.py --runs "$runs" --out "$results"
