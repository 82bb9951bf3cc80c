#!/usr/bin/env bash
# Runs the benchmark harness (bench/) and writes its JSON and a Markdown summary:
#   bash tools/bench.sh [OUT_DIR]      (default bench/results/<revision>)
# Compare two result folders with: python3 tools/bench_compare.py OLD_DIR NEW_DIR
# Medians of 3 repetitions; the scalar reference runs in the same process, so the
# speed-ups in the summary are ratios measured in one run. The repetitions of all the
# benchmarks are interleaved in random order, so that a phase of the machine's drifting
# speed (docs/performance.md) slows every configuration a little rather than one a lot.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
out=${1:-bench/results/$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)}
mkdir -p "$out"
common=(--benchmark_repetitions=3 --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
        --benchmark_out_format=json)
./build/bench/bench_kernels "${common[@]}" --benchmark_min_time=0.2 --benchmark_out="$out/kernels.json.part"
mv "$out/kernels.json.part" "$out/kernels.json"
./build/bench/bench_scene "${common[@]}" --benchmark_out="$out/scene.json.part"
mv "$out/scene.json.part" "$out/scene.json"
python3 tools/bench_table.py "$out" > "$out/summary.md.part"
mv "$out/summary.md.part" "$out/summary.md"
echo "bench: results in $out (summary.md)"
