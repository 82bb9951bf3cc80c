#!/usr/bin/env bash
# MPI tier: one scene run on one process and with mpirun -np 1, 2 and 4 (oversubscribed on
# a 2-core machine) must give the same metrics, series and fields to the last bit.
#   test_identity.sh ORTHOPD MPIEXEC PYTHON COMPARE_RUNS SCENE WORKDIR [RUN OPTIONS...]
# The single-process run uses 2 OpenMP threads and the ranks 1 each, so thread counts
# differ too. Fields (displacement, velocity, damage) are written five times a run, and the
# scene's damage images at their times (each rank paints its own points' pixels). A
# run that fails (RUN OPTIONS such as an unstable dt) must fail the same way everywhere:
# the same exit code and the same partial results.
set -euo pipefail
orthopd=$1 mpiexec=$2 python=$3 compare=$4 scene=$5 work=$6
shift 6
rm -rf "$work"
mkdir -p "$work"
out=(--set 'output.fields=["displacement","velocity","damage","intact_bonds"]' "$@")
end=$("$orthopd" info "$scene" "$@" | "$python" -c 'import json,sys; d=json.load(sys.stdin); print(d["dt_s"]*d["steps"])')
out+=(--set "output.snapshot_interval=$("$python" -c "print($end / 4)")")
# Open MPI refuses root unless told, and more ranks than cores unless oversubscribed.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
code_one=0
OMP_NUM_THREADS=2 "$orthopd" run "$scene" --out "$work/one" "${out[@]}" > "$work/one.log" 2>&1 || code_one=$?
echo "one process: exit code $code_one"
status=0
for n in 1 2 4; do
  code=0
  "$mpiexec" -np "$n" -x OMP_NUM_THREADS=1 "$orthopd" run "$scene" --out "$work/np$n" "${out[@]}" \
    > "$work/np$n.log" 2>&1 || code=$?
  if [ "$code" != "$code_one" ]; then
    echo "mpirun -np $n: exit code $code, one process $code_one:"; cat "$work/np$n.log"; status=1; continue
  fi
  "$python" "$compare" "$work/one" "$work/np$n" || status=1
done
exit $status
