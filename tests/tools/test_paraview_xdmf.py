"""ParaView opens fields.xmf as a time series of points with their fields: point count,
time steps and arrays, with each of its XDMF readers. Skipped (CTest SKIP_RETURN_CODE 77)
where pvpython (Debian package python3-paraview, with paraview) is not installed.

    python3 test_paraview_xdmf.py ORTHOPD FIXTURE
"""

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from common import SKIP, run_fixture

# Runs inside pvpython: prints what each reader sees as one JSON line.
PVSCRIPT = r"""
import json, sys
from paraview import simple
out = {}
for name in ("XDMFReader", "Xdmf3ReaderS"):
    reader = getattr(simple, name)
    r = reader(FileNames=[sys.argv[1]]) if name == "XDMFReader" else reader(FileName=[sys.argv[1]])
    times = list(r.TimestepValues)
    seen = []
    for t in times:
        r.UpdatePipeline(t)
        d = simple.servermanager.Fetch(r)
        pd = d.GetPointData()
        arrays = {pd.GetArrayName(i): pd.GetArray(i).GetNumberOfTuples() for i in range(pd.GetNumberOfArrays())}
        phi = pd.GetArray("damage")
        seen.append({"points": d.GetNumberOfPoints(), "cells": d.GetNumberOfCells(), "arrays": arrays,
                     "damage_max": phi.GetRange()[1]})
    out[name] = {"times": times, "steps": seen}
print("RESULT " + json.dumps(out))
"""


def main(orthopd, fixture):
    pvpython = shutil.which("pvpython")
    if not pvpython:
        print("SKIPPED: pvpython not found (Debian packages paraview and python3-paraview; not in tools/setup.sh: large)")
        return SKIP
    with tempfile.TemporaryDirectory() as tmp:
        run = run_fixture(orthopd, fixture, Path(tmp) / "run")
        script = Path(tmp) / "open.py"
        script.write_text(PVSCRIPT)
        r = subprocess.run([pvpython, "--force-offscreen-rendering", str(script), str(run / "fields.xmf")],
                           capture_output=True, text=True, timeout=300)
        lines = [l for l in r.stdout.splitlines() if l.startswith("RESULT ")]
        if r.returncode != 0 or not lines:
            print(f"pvpython failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
            return 1
        got = json.loads(lines[-1][len("RESULT "):])
        import h5py
        with h5py.File(run / "fields.h5", "r") as f:
            n = int(f.attrs["points"])
            times = [float(t) for t in f["snapshot_times"][:]]
            damage_max = [float(f["snapshots"][g]["damage"][:].max()) for g in sorted(f["snapshots"])]
    failures = 0
    for reader, res in got.items():
        problems = []
        if [round(t * 1e12) for t in res["times"]] != [round(t * 1e12) for t in times]:
            problems.append(f"time steps {res['times']}, want {times}")
        for k, step in enumerate(res["steps"]):
            if step["points"] != n or step["cells"] != n:
                problems.append(f"step {k}: {step['points']} points, {step['cells']} cells, want {n}")
            if {a: step["arrays"].get(a) for a in ("displacement", "damage", "velocity")} != dict.fromkeys(
                    ("displacement", "damage", "velocity"), n):
                problems.append(f"step {k}: arrays {step['arrays']}")
            if abs(step["damage_max"] - damage_max[k]) > 1e-12:
                problems.append(f"step {k}: max damage {step['damage_max']}, want {damage_max[k]}")
        print(f"{reader}: {len(res['times'])} time steps of {n} points" + ("" if not problems else ": " + "; ".join(problems)))
        failures += bool(problems)
    print(f"{len(got) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
