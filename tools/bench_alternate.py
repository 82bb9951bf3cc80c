#!/usr/bin/env python3
"""Two benchmarks of one build, alternated: the A/B of two configurations (layouts, orders,
kernel builds) on a VM whose speed drifts within minutes (README, "Speed").

    python3 tools/bench_alternate.py BINARY ROUNDS FILTER_A FILTER_B
    e.g. python3 tools/bench_alternate.py build/bench/bench_scene 10 \\
           'Scene/concrete-iso/avx512/pairs/strips/2' 'Scene/concrete-iso/avx512/per-point/row-major/2'

Each round runs both once (one repetition each), in the opposite order to the last round,
so the two runs of a round are seconds apart; prints the median and quartiles of the
rounds' B/A time ratios and each one's median time. Each filter must select one benchmark.
"""
import json
import statistics
import subprocess
import sys


def run(binary, benchmark_filter):
    out = subprocess.run([binary, f"--benchmark_filter={benchmark_filter}", "--benchmark_format=json"],
                         capture_output=True, text=True, check=True).stdout
    runs = json.loads(out)["benchmarks"]
    if len(runs) != 1:
        sys.exit(f"bench_alternate: '{benchmark_filter}' selects {len(runs)} benchmarks, not 1")
    return runs[0]["real_time"], runs[0]["time_unit"]


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    binary, rounds, a, b = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    times = {a: [], b: []}
    for r in range(rounds):
        for f in ((a, b) if r % 2 == 0 else (b, a)):
            t, unit = run(binary, f)
            times[f].append(t)
    ratios = [y / x for x, y in zip(times[a], times[b])]
    q = statistics.quantiles(ratios, n=4) if rounds > 1 else [ratios[0]] * 3
    print(f"{b} / {a}: median ratio {statistics.median(ratios):.3f} (quartiles {q[0]:.3f} and {q[2]:.3f}; "
          f"{rounds} rounds); median times {statistics.median(times[a]):.4g} and {statistics.median(times[b]):.4g} {unit}")


if __name__ == "__main__":
    main()
