"""tools/fiber_sweep.py on a stand-in solver that runs nothing: the fiber offsets of a lattice
turned by a known angle; the differences it prints; the eleven runs it asks for (the sweep on
the lattice turned with the fibers, the isotropic plate, the other lattice at 0 and 45 deg);
the page built from their hand-made metrics.json and derived.json (a sweep row, the isotropic
row, the side-by-side table of the two lattices and its differences, the sentences that read
them); --reuse running nothing again; --report-only with a run missing refused, naming it.

    python3 test_fiber_sweep.py ORTHOPD FIXTURE REPO
"""

import csv
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks

# Writes metrics.json, derived.json and scene.toml from the scene and its --set values only:
# the lattice turns as docs/model.md section 4's fiber offsets and lattice.orientation say, and
# each metric is a known function of theta and of the fiber family (axis or diagonal bonds).
STAND_IN = r'''#!{python}
import json, math, os, sys, tomllib
from pathlib import Path
args = sys.argv[1:]
scene = tomllib.loads(Path(args[1]).read_text())
out = Path(args[args.index("--out") + 1])
sets = dict(args[i + 1].split("=", 1) for i, a in enumerate(args) if a == "--set")
iso = scene["material"]["model"] != "improved-orthotropic"
theta = None if iso else float(sets.get("material.theta", scene["material"].get("theta", 0.0)))
orientation = sets.get("lattice.orientation", '"axes"').strip('"')
if iso:
    rotation, diagonal = 0.0, False
elif orientation == "fibers":
    rotation, diagonal = theta - 90.0 * math.floor(theta / 90.0 + 0.5), False
elif orientation == "fibers-diagonal":
    rotation, diagonal = {{0.0: 45.0, 45.0: 0.0}}[theta], True
else:
    rotation, diagonal = 0.0, theta == 45.0
us = 1e-6
t = 0.0 if iso else theta
S = 5.3698e-14 if diagonal else 7.272e-14
derived = {{"points": 68024 if rotation == 0 else 68022, "c0_N_per_m6": 4.6269e23,
           "c_a_N_per_m6": 0.0 if iso else 2.5044e23 * 7.272e-14 / S, "fiber_offsets": 0 if iso else 4 if diagonal else 6,
           "fiber_sum_S_m4": 0.0 if iso else S}}
if rotation != 0:
    derived["lattice_rotation_deg"] = rotation
turned = rotation != 0
m = {{"complete": True, "status": "complete", "scene": scene["name"], "revision": "stand-in", "threads": 2,
     "t_break": 1e-6 if turned else 2.5e-6, "t_break_where": [34.6e-3, 19.3e-3] if turned else [-34.9e-3, -15.6e-3],
     "t_init": 4e-6, "t_init_flaw": 8e-6 + (0.3e-6 if diagonal else 0.0), "t_edge": 10e-6 + t * 0.02e-6,
     "t_fail": None if t == 90 else 12e-6 + t * 0.1e-6 + (1e-6 if diagonal else 0.0),
     "damage_points_at": [{{"t": 7.5e-6, "damage_points": 100}}, {{"t": 8.8e-6, "damage_points": 200}},
                          {{"t": 1.13e-05, "damage_points": int(2000 - 10 * t - (500 if diagonal else 0))}}],
     "damage_points_final": 3000, "broken_bonds_final": 50000,
     "crack_path": {{"at": 2e-5, "broken_by_stretch": 100, "direction_deg": 177.7 if iso else (t + 5.0) % 180.0,
                    "alignment": 0.4, "damage_x_rms_m": 0.02, "damage_y_rms_m": 0.005}},
     "points": derived["points"], "bonds": 940000, "loop_s": 2.0, "wall_s": 2.1}}
material = 'model = "improved-isotropic"' if iso else f'model = "improved-orthotropic"\ntheta = {{theta}}'
out.mkdir(parents=True, exist_ok=True)
(out / "metrics.json").write_text(json.dumps(m))
(out / "derived.json").write_text(json.dumps(derived))
(out / "scene.toml").write_text(f"""name = "{{scene['name']}}"
[plate]
width = 70e-3
height = 40e-3
[lattice]
dx = 0.2e-3
horizon_ratio = 3.015
{{'' if iso else f'orientation = "{{orientation}}"'}}
[material]
{{material}}
[loading]
grips = "top-bottom"
""")
with open(os.environ["CALLS"], "a") as log:
    log.write(" ".join(args[1:]) + "\n")
'''


def check_units(c, sweep):
    family = sweep.fiber_family
    c.check(family(3.015, 0.0, 0.0) == [(1, 0), (2, 0), (3, 0)], f"0 deg, axis-aligned: {family(3.015, 0.0, 0.0)}")
    c.check(family(3.015, 0.0, 45.0) == [(1, 1), (2, 2)], "45 deg on the axis-aligned lattice: the diagonal bonds")
    c.check(family(3.015, -45.0, 45.0) == [(0, 1), (0, 2), (0, 3)], "45 deg, lattice turned by -45: its j axis")
    c.check(family(3.015, 45.0, 0.0) == [(-1, 1), (-2, 2)], "0 deg, lattice turned by 45: a diagonal")
    c.check(family(3.015, 30.0, 30.0) == [(1, 0), (2, 0), (3, 0)] and family(3.015, -30.0, 60.0) == [(0, 1), (0, 2), (0, 3)],
            "30 and 60 deg on the lattice turned with them: its i and j axes")
    c.check(family(3.015, 0.0, 30.0) == [], "30 deg on the axis-aligned lattice: no offset")
    c.check(sweep.diff_time(12e-6, 11.4e-6) == "-0.60" and sweep.diff_time(None, None) == "both never"
            and sweep.diff_time(12e-6, None) == "12.00 / never", "time differences, never included")
    c.check(sweep.diff_count(200, 150) == "-50 (-25.0 %)" and sweep.diff_count(0, 5) == "+5"
            and sweep.diff_count(None, 5) == "—", "count differences")
    c.check(sweep.unwrapped(178.3, 0.0) == 178.3 - 180.0 and sweep.unwrapped(10.0, 90.0) == 10.0
            and sweep.unwrapped(5.0, 90.0) == 5.0 and sweep.unwrapped(170.0, 30.0) == -10.0,
            "the crack direction within 90 deg of theta")
    names = [r.name for r in sweep.RUNS]
    c.check(len(names) == len(set(names)) == 11, f"eleven runs, each once: {names}")


def check_calls(c, calls):
    c.check(len(calls) == 11, f"eleven runs: {len(calls)}")
    for theta in (0, 15, 30, 45, 60, 75, 90):
        c.check(any(f"/theta-{theta} " in line and f'--set material.theta={theta} --set lattice.orientation="fibers"'
                    in line and line.startswith("scenes/concrete-0.toml") for line in calls),
                f"theta {theta} on concrete-0 with the lattice turned with the fibers")
    c.check(any(line.startswith("scenes/concrete-iso.toml") and "--set" not in line for line in calls),
            "the isotropic plate as it is")
    c.check(any('material.theta=0 --set lattice.orientation="fibers-diagonal"' in line for line in calls)
            and any('material.theta=45 --set lattice.orientation="axes"' in line for line in calls)
            and any('material.theta=0 --set lattice.orientation="axes"' in line for line in calls),
            "the other lattice at 0 and 45 deg")
    c.check(all("--threads 2 --no-images --no-fields" in line for line in calls), "2 threads, no images or fields")


def check_page(c, text, docs):
    c.check("<!-- Generated by tools/fiber_sweep.py: do not edit by hand. -->" in text
            and "Generated by `python3 tools/fiber_sweep.py --threads 2`: 11 runs" in text,
            "the page names its generator and the command")
    c.check("| 30 | 30 | 68022 | (1, 0), (2, 0), (3, 0) | 1.00 | grip (34.6, 19.3) | 8.00 | 10.60 | 15.00 | 1700 | 35.0 "
            "| 5.0 | 0.40 |" in text, "the sweep row at 30 deg")
    c.check("| 90 | 0 | 68024 | (0, 1), (0, 2), (0, 3) | 2.50 | free edge (-34.9, -15.6) | 8.00 | 11.80 | never |"
            in text, "the sweep row at 90 deg: the axis-aligned lattice, t_fail never")
    c.check("| isotropic | 0 | 68024 | none | 2.50 | free edge (-34.9, -15.6) | 8.00 | 10.00 | 12.00 | 2000 | 177.7 "
            "| 2.3 (from +x) | 0.40 |" in text, "the isotropic row")
    c.check("| fiber offsets (derived.json fiber_offsets) | 6 | 4 | -2 | 6 | 4 | -2 |" in text,
            "the fiber offsets of the two families, from derived.json")
    c.check("| fiber offsets (half of them) | (1, 0), (2, 0), (3, 0) | (-1, 1), (-2, 2) |  | (0, 1), (0, 2), (0, 3) | "
            "(1, 1), (2, 2) |  |" in text, "the offsets of each lattice")
    c.check("| fiber micromodulus c_a (N/m^6) | 2.5044e+23 | 3.3916e+23 | +35.4 % |" in text, "c_a and its difference")
    c.check("| t_fail (us) | 12.00 | 13.00 | +1.00 | 16.50 | 17.50 | +1.00 |" in text,
            "t_fail side by side, diagonal - axis")
    c.check("| damage points at 11.3 us | 2000 | 1500 | -500 (-25.0 %) | 1550 | 1050 | -500 (-32.3 %) |" in text,
            "the damage points side by side")
    c.check("| lattice turned (deg) | 0 | 45 |  | -45 | 0 |  |" in text, "each lattice's turn, from derived.json")
    c.check("the two runs give the same metrics.json results" in text, "at 0 deg axes and fibers are the same run")
    c.check("the largest gap of t_init_flaw, t_edge and t_fail is 1.00 us (t_fail)" in text, "the largest gap")
    c.check("The crack direction lies within 15 deg of the fibers at theta = 0, 15, 30, 45, 60, 75, 90 deg." in text,
            "the reading of the crack direction")
    c.check("Failure (t_fail) runs from 12.00 us (theta = 0 deg) to 19.50 us (theta = 75 deg); the isotropic plate's "
            "is 12.00 us. It never happens at theta = 90 deg." in text, "the reading of t_fail")
    c.check("in a grip zone at theta = 15, 30, 45, 60, 75 deg" in text, "where the first bond breaks")
    with (docs / "fiber-angle" / "sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    c.check(len(rows) == 11 and rows[2]["name"] == "theta-30" and rows[2]["t_fail"] == "1.5e-05",
            f"sweep.csv: a row per run ({len(rows)})")
    c.check((docs / "fiber-angle" / "metrics.png").stat().st_size > 10000, "the plot")


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    sys.path.insert(0, str(Path(repo) / "tools"))
    import fiber_sweep

    check_units(c, fiber_sweep)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        stand_in = tmp / "orthopd"
        stand_in.write_text(STAND_IN.format(python=sys.executable))
        stand_in.chmod(0o755)
        env = dict(os.environ, ORTHOPD=str(stand_in), CALLS=str(tmp / "calls.log"))
        cmd = [sys.executable, str(Path(repo) / "tools" / "fiber_sweep.py"), "--runs", str(tmp / "runs"),
               "--docs", str(tmp / "docs")]
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        c.check(r.returncode == 0, f"fiber_sweep.py on the stand-in: {r.stdout[-800:]}{r.stderr[-800:]}")
        if r.returncode != 0:
            return c.done()
        calls = (tmp / "calls.log").read_text().splitlines()
        check_calls(c, calls)
        text = (tmp / "docs" / "fiber-angle.md").read_text()
        check_page(c, text, tmp / "docs")
        again = subprocess.run(cmd + ["--reuse"], capture_output=True, text=True, env=env)
        c.check(again.returncode == 0 and len((tmp / "calls.log").read_text().splitlines()) == len(calls)
                and (tmp / "docs" / "fiber-angle.md").read_text() == text,
                f"--reuse runs nothing again and writes the same page: {again.stderr[-300:]}")
        (tmp / "runs" / "theta-60" / "metrics.json").unlink()
        bad = subprocess.run(cmd + ["--report-only"], capture_output=True, text=True, env=env)
        c.check(bad.returncode == 1 and "theta-60: no complete metrics.json" in bad.stderr
                and len((tmp / "calls.log").read_text().splitlines()) == len(calls),
                f"--report-only runs nothing and names the missing run: {bad.stderr[-300:]}")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
