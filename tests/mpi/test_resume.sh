#!/usr/bin/env bash
# MPI tier: a run on 2 ranks with checkpoints, stopped by a SIGINT that only one rank
# receives, stops on every rank at the same step with a checkpoint; resumed on 4 ranks, it
# ends with the results of an uninterrupted one-process run, to the last bit.
#   test_resume.sh ORTHOPD MPIEXEC PYTHON COMPARE_RUNS SCENE WORKDIR
set -euo pipefail
orthopd=$1 mpiexec=$2 python=$3 compare=$4 scene=$5 work=$6
rm -rf "$work"
mkdir -p "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
end=$("$orthopd" info "$scene" | "$python" -c 'import json,sys; d=json.load(sys.stdin); print(d["dt_s"]*d["steps"])')
out=(--no-images --set 'output.fields=["displacement","velocity","damage"]'
     --set "output.snapshot_interval=$("$python" -c "print($end / 4)")"
     --checkpoint-interval "$("$python" -c "print($end / 20)")")
OMP_NUM_THREADS=2 "$orthopd" run "$scene" --out "$work/one" "${out[@]}" > "$work/one.log" 2>&1

"$mpiexec" -np 2 -x OMP_NUM_THREADS=1 "$orthopd" run "$scene" --out "$work/split" "${out[@]}" \
  > "$work/split.log" 2>&1 &
launcher=$!
# The first checkpoint shows the run under way; then one rank (not the launcher) is told to stop.
for _ in $(seq 600); do
  [ -f "$work/split/checkpoint.bin" ] && break
  sleep 0.05
done
rank=$(pgrep -n -f -- "--out $work/split" | head -1)
[ -n "$rank" ] && [ "$rank" != "$launcher" ] || { echo "no rank process found"; cat "$work/split.log"; exit 1; }
kill -INT "$rank"
code=0
wait "$launcher" || code=$?
cat "$work/split.log"
if [ "$code" = 0 ]; then
  echo "the run ended before the signal reached it: nothing was tested"; exit 1
fi
grep -q '"complete": false' "$work/split/metrics.json" || { echo "metrics.json should be partial"; exit 1; }
grep -q 'stopped by SIGINT' "$work/split/metrics.json" || { echo "metrics.json should say the run was stopped"; exit 1; }
[ -f "$work/split/checkpoint.bin" ] || { echo "the stop wrote no checkpoint"; exit 1; }

"$mpiexec" -np 4 -x OMP_NUM_THREADS=1 "$orthopd" run --resume "$work/split" > "$work/resume.log" 2>&1 ||
  { cat "$work/resume.log"; exit 1; }
[ ! -f "$work/split/checkpoint.bin" ] || { echo "a complete run keeps no checkpoint"; exit 1; }
"$python" "$compare" "$work/one" "$work/split"
