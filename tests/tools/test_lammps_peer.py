"""tools/lammps_peer.py end to end, where LAMMPS is installed (bash tools/setup.sh --lammps);
skipped (exit 77, CTest's skip) and saying so where lmp is not on PATH. Two short rounds of
LAMMPS peri/pmb and OrthoPD on the concrete-iso plate: both ran the plate's 68,024 points for
the steps asked (the tool checks LAMMPS's "Loop time" line and OrthoPD's metrics.json), no
bond broke, and the JSON's figures are its rounds' medians and ratios. On 2 MPI ranks where
mpirun is there too, else on 1.

    python3 test_lammps_peer.py ORTHOPD FIXTURE REPO
"""

import json
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from common import SKIP, Checks


def main(orthopd, fixture, repo):
    del fixture
    if shutil.which("lmp") is None:
        print("SKIPPED: lmp not found (Debian's lammps: bash tools/setup.sh --lammps)")
        return SKIP
    threads = 2 if shutil.which("mpirun") else 1
    c = Checks()
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "peer.json"
        cmd = [sys.executable, "tools/lammps_peer.py", "--rounds", "2", "--steps", "20", "--threads", str(threads),
               "--orthopd", orthopd, "--orthopd-set", 'numerics.precision="mixed"', "--json", str(out)]
        r = subprocess.run(cmd, cwd=repo, capture_output=True, text=True)
        c.check(r.returncode == 0, f"{' '.join(cmd)}: exit {r.returncode}\n{r.stdout}{r.stderr}")
        if r.returncode != 0:
            return c.done()
        print(r.stdout)
        j = json.loads(out.read_text())
        lm, op = j["lammps"]["ms_per_step"], j["orthopd"]["ms_per_step"]
        c.check(len(lm) == len(op) == 2 and min(lm + op) > 0, f"two rounds of each: {lm}, {op}")
        c.check(j["plate"]["points"] == 68024 and j["plate"]["bonds"] == 940980, f"the plate: {j['plate']}")
        c.check(j["steps"] == 20 and j["threads"] == threads and j["rounds"] == 2, "steps, threads, rounds")
        c.check(j["lammps"]["median_ms_per_step"] == statistics.median(lm)
                and j["orthopd"]["median_ms_per_step"] == statistics.median(op), "medians of the rounds")
        ratios = sorted(b / a for a, b in zip(op, lm))
        c.check(abs(j["ratio_lammps_over_orthopd"]["median"] - statistics.median(ratios)) < 1e-12
                and j["ratio_lammps_over_orthopd"]["low"] == ratios[0], f"ratios: {j['ratio_lammps_over_orthopd']}")
        c.check(not j["bonds_broke"], "no bond broke")
        c.check("median ratio LAMMPS/OrthoPD" in r.stdout and r.stdout.count("  round ") == 2, "the report")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
