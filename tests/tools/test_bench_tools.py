"""tools/bench_table.py and tools/bench_compare.py on the committed baseline: the table
script rewrites bench/baseline/summary.md exactly (docs/performance.md quotes it), and the compare
script passes the baseline against itself and flags a benchmark made 20 % slower. The A/B
statistics of orthopd_tools.stats on a small known sample, and tools/bench_ab.py --binary
on a stand-in benchmark binary: the order of its runs (each round the opposite of the last)
and the median, quartiles and range it prints.

    python3 test_bench_tools.py ORTHOPD FIXTURE REPO
"""

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks

# A stand-in for a Google Benchmark binary: the n-th call reports TIMES[n] for every
# benchmark its filter selects, and appends the filter to calls.txt beside it.
FAKE_BENCH = """#!{python}
import json, sys
from pathlib import Path
TIMES = {times}
SELECTS = {{"^A$": ["A"], "^B$": ["B"], "^AB$": ["A", "B"]}}
log = Path(__file__).with_name("calls.txt")
calls = log.read_text().split() if log.exists() else []
selected = SELECTS[sys.argv[1].removeprefix("--benchmark_filter=")]
log.write_text(" ".join(calls + [selected[0] if len(selected) == 1 else "AB"]))
print(json.dumps({{"context": {{}}, "benchmarks": [
    {{"run_name": n, "real_time": TIMES[len(calls)], "time_unit": "ms"}} for n in selected]}}))
"""


def tool(repo, name, *args):
    r = subprocess.run([sys.executable, str(Path(repo) / "tools" / name), *map(str, args)],
                       capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def check_stats(c, repo):
    sys.path.insert(0, str(Path(repo) / "tools"))
    from orthopd_tools import stats

    c.check(stats.ratios([2.0, 4.0], [1.0, 3.0]) == [0.5, 0.75], "ratios are B/A, round by round")
    s = stats.spread([8, 1, 7, 2, 6, 3, 5, 4])
    # Quartiles of 1..8, exclusive method: positions (n + 1) / 4 = 2.25 and 3 (n + 1) / 4 = 6.75.
    c.check((s.median, s.q1, s.q3, s.low, s.high) == (4.5, 2.25, 6.75, 1, 8), f"spread of 1..8: {s}")
    one = stats.spread([0.9])
    c.check((one.median, one.q1, one.q3, one.low, one.high) == (0.9,) * 5, f"spread of one round: {one}")


def check_bench_ab(c, repo, tmp):
    # The rounds' ratios 0.52, 0.4, 0.6, 0.48, sorted 0.4, 0.48, 0.52, 0.6: median 0.5,
    # quartiles (exclusive method) (3 x 0.4 + 0.48) / 4 = 0.42 and (0.52 + 3 x 0.6) / 4 = 0.58.
    times = [2.5, 1.3, 1.0, 2.5, 2.0, 1.2, 1.2, 2.5]  # calls in order: A B, B A, A B, B A
    fake = tmp / "fake_bench"
    fake.write_text(FAKE_BENCH.format(python=sys.executable, times=times))
    fake.chmod(0o755)
    rc, out, err = tool(repo, "bench_ab.py", "--binary", fake, 4, "^A$", "^B$")
    c.check(rc == 0, f"bench_ab.py --binary exits 0 ({err.strip()})")
    c.check((tmp / "calls.txt").read_text() == "A B B A A B B A", "each round in the opposite order to the last")
    rounds = [line.strip() for line in out.splitlines() if line.strip().startswith("round ")]
    c.check(rounds == ["round 1: A 2.5  B 1.3  ratio 0.520", "round 2: A 2.5  B 1  ratio 0.400",
                       "round 3: A 2  B 1.2  ratio 0.600", "round 4: A 2.5  B 1.2  ratio 0.480"],
            f"every round's times and ratio: {rounds}")
    c.check("  median ratio B/A: 0.500 (quartiles 0.420 and 0.580; rounds from 0.400 to 0.600); "
            "median times 2.5 and 1.2 ms" in out.splitlines(), f"the median, quartiles and range: {out}")
    (tmp / "calls.txt").unlink()
    rc, out, err = tool(repo, "bench_ab.py", "--binary", fake, 2, "^A$", "^AB$")
    c.check(rc != 0 and "'^AB$' selects 2 benchmarks, not 1" in err, f"a filter that selects two: {err}")


def main(orthopd, fixture, repo):
    c = Checks()
    check_stats(c, repo)
    with tempfile.TemporaryDirectory() as tmp:
        check_bench_ab(c, repo, Path(tmp))
    baseline = Path(repo) / "bench" / "baseline"
    rc, out, err = tool(repo, "bench_table.py", baseline)
    c.check(rc == 0, f"bench_table.py exits 0 ({err.strip()})")
    c.check(out == (baseline / "summary.md").read_text(), "bench_table.py reproduces bench/baseline/summary.md")
    for needed in ("**Whole run", "**Scaling", "**A plate 10,000", "**Force kernel", "**Strip width"):
        c.check(needed in out, f"the summary has its {needed[2:]} table")

    rc, out, _ = tool(repo, "bench_compare.py", baseline, baseline)
    c.check(rc == 0 and "\n0 of " in out, "the baseline against itself: nothing flagged, exit 0")

    with tempfile.TemporaryDirectory() as tmp:
        slower = Path(tmp) / "slower"
        shutil.copytree(baseline, slower)
        data = json.loads((slower / "kernels.json").read_text())
        target = next(b for b in data["benchmarks"] if b.get("aggregate_name") == "median")
        target["real_time"] *= 1.2
        (slower / "kernels.json").write_text(json.dumps(data))
        rc, out, _ = tool(repo, "bench_compare.py", baseline, slower)
        flagged = [line for line in out.splitlines() if line.endswith("<< slower")]
        c.check(rc == 1, "a benchmark 20 % slower: exit 1")
        c.check(len(flagged) == 1 and flagged[0].split()[0] in target["run_name"],
                f"exactly that benchmark is flagged ({flagged})")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
