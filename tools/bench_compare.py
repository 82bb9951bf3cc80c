#!/usr/bin/env python3
"""Compares two benchmark result folders (or JSON files) from tools/bench.sh and flags
every benchmark whose median time grew by more than the threshold (default 10 %).
Exit status 1 when one did, so a script or CI job can stop on a regression.

    python3 tools/bench_compare.py bench/baseline bench/results/<revision> [--threshold 0.10]
"""
import argparse
import sys
from pathlib import Path

from orthopd_tools.bench import TO_MS, is_benchmark_file, medians


def load(path):
    """Plain benchmark name -> median time in ms, over a folder's Google Benchmark files or one
    file (the folder's other JSON, such as tools/lammps_peer.py's lammps.json, is not)."""
    files = [path] if path.is_file() else [f for f in sorted(path.glob("*.json")) if is_benchmark_file(f)]
    out = {}
    for f in files:
        for name, b in medians(f)[1].items():
            out[name] = b["real_time"] * TO_MS[b["time_unit"]]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--threshold", type=float, default=0.10, help="relative slow-down flagged (default 0.10)")
    args = ap.parse_args()
    old, new = load(args.old), load(args.new)
    common = sorted(set(old) & set(new))
    if not common:
        sys.exit("bench_compare: no benchmark in common")
    flagged = 0
    print(f"{'benchmark':70s} {'old [ms]':>10s} {'new [ms]':>10s} {'change':>8s}")
    for name in common:
        change = new[name] / old[name] - 1.0
        mark = ""
        if change > args.threshold:
            mark = "  << slower"
            flagged += 1
        print(f"{name:70s} {old[name]:10.3f} {new[name]:10.3f} {change:+8.1%}{mark}")
    for name in sorted(set(old) ^ set(new)):
        print(f"{name:70s} only in {'old' if name in old else 'new'}")
    print(f"\n{flagged} of {len(common)} benchmarks more than {args.threshold:.0%} slower")
    sys.exit(1 if flagged else 0)


if __name__ == "__main__":
    main()
