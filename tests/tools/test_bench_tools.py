"""tools/bench_table.py and tools/bench_compare.py on the committed baseline: the table
script rewrites bench/baseline/summary.md exactly (the README quotes it), and the compare
script passes the baseline against itself and flags a benchmark made 20 % slower.

    python3 test_bench_tools.py ORTHOPD FIXTURE REPO
"""

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks


def tool(repo, name, *args):
    r = subprocess.run([sys.executable, str(Path(repo) / "tools" / name), *map(str, args)],
                       capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def main(orthopd, fixture, repo):
    c = Checks()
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
