#!/usr/bin/env bash
# Interleaved A/B of two revisions on this machine, for a VM whose speed drifts within
# minutes (README, "Speed"): builds the benchmarks of each revision in a temporary git
# worktree, then runs them alternately, ROUNDS times, so that both see the same drift, and
# prints every round's medians and, per benchmark, the median of the rounds' NEW/OLD ratios.
#
#   bash tools/bench_ab.sh OLD_REV NEW_REV [ROUNDS] [BENCH] [FILTER]
#     ROUNDS  default 5
#     BENCH   bench_kernels (default) or bench_scene
#     FILTER  a --benchmark_filter, default '^Forces/iso/avx512/pairs/strips/[12]'
#
# Each run is Google Benchmark's --benchmark_repetitions=3; a round's value is its median.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { sed -n 2,12p "$0" >&2; exit 2; }
old=$(git rev-parse --short=12 "$1") new=$(git rev-parse --short=12 "$2")
rounds=${3:-5} bench=${4:-bench_kernels} filter=${5:-'^Forces/iso/avx512/pairs/strips/[12]'}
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
  for rev in "$old" "$new"; do
    "$work/$rev/build/bench/$bench" --benchmark_filter="$filter" --benchmark_repetitions=3 \
      --benchmark_report_aggregates_only=true --benchmark_format=json > "$work/$rev.$round.json"
  done
done

python3 - "$work" "$old" "$new" "$rounds" <<'EOF'
import json, statistics, sys
work, old, new, rounds = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])

def medians(path):
    out = {}
    for b in json.load(open(path))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            out[b["run_name"]] = (b["real_time"], b["time_unit"])
    return out

runs = {rev: [medians(f"{work}/{rev}.{r}.json") for r in range(1, rounds + 1)] for rev in (old, new)}
for name in runs[old][0]:
    unit = runs[old][0][name][1]
    print(f"{name} [{unit}]")
    ratios = []
    for r in range(rounds):
        a, b = runs[old][r][name][0], runs[new][r].get(name, (float("nan"),))[0]
        ratios.append(b / a)
        print(f"  round {r + 1}: {old} {a:.4g}  {new} {b:.4g}  ratio {b / a:.3f}")
    print(f"  median ratio {new}/{old}: {statistics.median(ratios):.3f} "
          f"(rounds from {min(ratios):.3f} to {max(ratios):.3f})")
EOF
