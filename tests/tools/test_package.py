"""tools/ as a package and its scripts: every script imports the shared code from
tools/orthopd_tools as an ordinary package (no sys.path or importlib tricks, no script
imported by another), and each one starts as `python3 tools/NAME.py` from the repository
root: its usage comes back with exit 0.

    python3 test_package.py ORTHOPD FIXTURE REPO
"""

import re
import subprocess
import sys
from pathlib import Path

from common import Checks

# Scripts with an argparse --help; the others are run by their own tests (bench_table,
# bench_ab, compare_runs by the MPI tier) or compute on start (fit_near_inverse).
WITH_HELP = ["bench_compare", "calibrate", "ensembles", "lammps_peer", "make_gallery", "make_results", "make_stability",
             "montage", "mpi_scaling", "plot_runs", "study"]


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    tools = Path(repo) / "tools"
    scripts = sorted(tools.glob("*.py"))
    names = {p.stem for p in scripts}
    for script in scripts + sorted((tools / "orthopd_tools").glob("*.py")):
        text = script.read_text()
        c.check(not re.search(r"\bsys\.path\b|\bimportlib\b|__import__", text),
                f"{script.name}: no path tricks")
        imported = set(re.findall(r"^\s*(?:import|from)\s+(\w+)", text, flags=re.M))
        c.check(not imported & names, f"{script.name} imports no script ({imported & names})")
        c.check(re.fullmatch(r"[a-z0-9_]+\.py", script.name) is not None, f"{script.name}: a snake_case name")
    for name in WITH_HELP:
        r = subprocess.run([sys.executable, f"tools/{name}.py", "--help"], cwd=repo, capture_output=True, text=True)
        c.check(r.returncode == 0 and "usage:" in r.stdout, f"python3 tools/{name}.py --help: {r.stderr[-500:]}")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
