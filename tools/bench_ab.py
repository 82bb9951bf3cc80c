#!/usr/bin/env python3
"""Interleaved A/B benchmarks on this machine, for a VM whose speed drifts within minutes
(docs/performance.md): A and B run alternately, ROUNDS times, each run one repetition and each
round in the opposite order to the last, so that the two runs of a round are seconds apart
and see the same speed. Prints every round's times and, per benchmark, the median and
quartiles of the rounds' B/A time ratios, their range and the median times.

    python3 tools/bench_ab.py OLD_REV NEW_REV [ROUNDS] [BENCH] [FILTER]
        two revisions (A = OLD_REV, B = NEW_REV), BENCH of each built in a temporary git
        worktree; every benchmark FILTER selects is compared with itself
      ROUNDS  default 12
      BENCH   bench_kernels (default) or bench_scene
      FILTER  a --benchmark_filter, default '^Forces/iso/avx512/per-point/strips/[12]'

    python3 tools/bench_ab.py --binary BINARY ROUNDS FILTER_A FILTER_B
        two configurations of one build (orders, thread counts, kernel builds), e.g.
        --binary build/bench/bench_scene 10 'Scene/concrete-iso/avx512/per-point/strips/2'
        'Scene/concrete-iso/avx512/per-point/row-major/2'; each filter selects one benchmark
"""
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from orthopd_tools import bench, stats
from orthopd_tools.repo import REPO

DEFAULT_FILTER = "^Forces/iso/avx512/per-point/strips/[12]"


def alternate(arms, rounds, single=False):
    """Runs the two arms (binary, filter) alternately; per arm, per round, what bench.run
    gives. single: each filter must select one benchmark."""
    results = ([], [])
    for r in range(rounds):
        for k in ((0, 1) if r % 2 == 0 else (1, 0)):
            runs = bench.run(*arms[k])
            if single and len(runs) != 1:
                sys.exit(f"bench_ab: '{arms[k][1]}' selects {len(runs)} benchmarks, not 1")
            results[k].append(runs)
    return results


def report(label, unit, tags, a_times, b_times):
    print(f"{label} [{unit}]")
    for r, (a, b) in enumerate(zip(a_times, b_times)):
        print(f"  round {r + 1}: {tags[0]} {a:.4g}  {tags[1]} {b:.4g}  ratio {b / a:.3f}")
    s = stats.spread(stats.ratios(a_times, b_times))
    print(f"  median ratio {tags[1]}/{tags[0]}: {s.median:.3f} (quartiles {s.q1:.3f} and {s.q3:.3f}; "
          f"rounds from {s.low:.3f} to {s.high:.3f}); median times {statistics.median(a_times):.4g} and "
          f"{statistics.median(b_times):.4g} {unit}")


def git(*args):
    return subprocess.run(["git", *map(str, args)], cwd=REPO, check=True, stdout=subprocess.PIPE,
                          text=True).stdout.strip()


def build(rev, work, target):
    """BENCH built at rev in a worktree under work: the path of the binary."""
    tree = work / rev
    git("worktree", "add", "--detach", "--quiet", tree, rev)
    log = work / f"{rev}.log"
    with log.open("w") as f:
        for cmd in (["cmake", "-S", tree, "-B", tree / "build", "-DCMAKE_BUILD_TYPE=Release"],
                    ["cmake", "--build", tree / "build", f"-j{os.cpu_count() or 1}", "--target", target]):
            if subprocess.run(list(map(str, cmd)), stdout=f, stderr=subprocess.STDOUT).returncode != 0:
                print("\n".join(log.read_text().splitlines()[-30:]))
                sys.exit(1)
    print(f"ab: built {target} at {rev}", flush=True)
    return tree / "build" / "bench" / target


def revisions(args):
    if not 2 <= len(args) <= 5:
        sys.exit(__doc__)
    old, new = git("rev-parse", "--short=12", args[0]), git("rev-parse", "--short=12", args[1])
    rounds = int(args[2]) if len(args) > 2 else 12
    target = args[3] if len(args) > 3 else "bench_kernels"
    flt = args[4] if len(args) > 4 else DEFAULT_FILTER
    work = Path(tempfile.mkdtemp())
    try:
        binaries = [build(rev, work, target) for rev in (old, new)]
        a, b = alternate([(binaries[0], flt), (binaries[1], flt)], rounds)
    finally:
        for rev in (old, new):
            subprocess.run(["git", "worktree", "remove", "--force", str(work / rev)], cwd=REPO,
                           stderr=subprocess.DEVNULL)
        shutil.rmtree(work, ignore_errors=True)
    for name, (_, unit) in a[0].items():
        report(name, unit, (old, new), [r[name][0] for r in a], [r.get(name, (float("nan"),))[0] for r in b])


def one_build(args):
    if len(args) != 4:
        sys.exit(__doc__)
    binary, rounds, fa, fb = args[0], int(args[1]), args[2], args[3]
    a, b = alternate([(binary, fa), (binary, fb)], rounds, single=True)
    unit = next(iter(a[0].values()))[1]
    report(f"A = {fa}, B = {fb}", unit, ("A", "B"), [next(iter(r.values()))[0] for r in a],
           [next(iter(r.values()))[0] for r in b])


def main(argv):
    try:
        if argv and argv[0] == "--binary":
            one_build(argv[1:])
        else:
            revisions(argv)
    except subprocess.CalledProcessError as e:
        sys.exit(f"bench_ab: {' '.join(map(str, e.cmd))} failed (exit {e.returncode})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
