#!/usr/bin/env bash
# Interleaved A/B of two revisions on this machine, for a VM whose speed drifts within
# minutes (README, "Speed"): builds the benchmarks of each revision in a temporary git
# worktree, then runs them alternately, ROUNDS times, each run one repetition and each
# round in the opposite order to the last, so that the two runs of a round are seconds
# apart and see the same speed; prints every round's times and, per benchmark, the
# median and quartiles of the rounds' NEW/OLD ratios.
#
#   bash tools/bench_ab.sh OLD_REV NEW_REV [ROUNDS] [BENCH] [FILTER]
#     ROUNDS  default 12
#     BENCH   bench_kernels (default) or bench_scene
#     FILTER  a --benchmark_filter, default '^Forces/iso/avx512/pairs/strips/[12]'
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { sed -n 2,12p "$0" >&2; exit 2; }
old=$(git rev-parse --short=12 "$1") new=$(git rev-parse --short=12 "$2")
rounds=${3:-12} bench=${4:-bench_kernels} filter=${5:-'^Forces/iso/avx512/pairs/strips/[12]'}
work=$(mktemp -d)
cleanup() {
  for rev in "$old" "$new"; do git worktree remove --force "$work/$rev" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

for rev in "$old" "$new"; do
  git worktree add --detach --quiet "$work/$rev" "$rev"
  cmake -S "$work/$rev" -B "$work/$rev/build" -DCMAKE_BUILD_TYPE=Release > "$work/$rev.log" 2>&1
  cmake --build "$work/$rev/build" -j"$(nproc)" --target "$bench" >> "$work/$rev.log" 2>&1 ||
    { tail -30 "$work/$rev.log"; exit 1; }
  echo "ab: built $bench at $rev"
done

for round in $(seq 1 "$rounds"); do
  order="$old $new"
  [ $((round % 2)) -eq 0 ] && order="$new $old"
  for rev in $order; do
    "$work/$rev/build/bench/$bench" --benchmark_filter="$filter" --benchmark_format=json > "$work/$rev.$round.json"
  done
done

python3 - "$work" "$old" "$new" "$rounds" <<'EOF'
import json, statistics, sys
work, old, new, rounds = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])

def times(path):
    return {b["run_name"]: (b["real_time"], b["time_unit"]) for b in json.load(open(path))["benchmarks"]}

runs = {rev: [times(f"{work}/{rev}.{r}.json") for r in range(1, rounds + 1)] for rev in (old, new)}
for name in runs[old][0]:
    unit = runs[old][0][name][1]
    print(f"{name} [{unit}]")
    ratios = []
    for r in range(rounds):
        a, b = runs[old][r][name][0], runs[new][r].get(name, (float("nan"),))[0]
        ratios.append(b / a)
        print(f"  round {r + 1}: {old} {a:.4g}  {new} {b:.4g}  ratio {b / a:.3f}")
    q = statistics.quantiles(ratios, n=4) if rounds > 1 else [ratios[0]] * 3
    print(f"  median ratio {new}/{old}: {statistics.median(ratios):.3f} "
          f"(quartiles {q[0]:.3f} and {q[2]:.3f}; rounds from {min(ratios):.3f} to {max(ratios):.3f})")
EOF
