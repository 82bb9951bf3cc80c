"""tools/make_results.py on hand-made run folders with known answers: the Weibull row from an
ensemble summary, and the "Differences and their reasons" rows computed from series.csv,
fields.h5, breaks.csv, another Weibull reading of summary.csv and a section 5.2 plate's check run;
a scene the paper gives no values for in the table "Scenes beyond the paper" alone.

    python3 test_make_results.py ORTHOPD FIXTURE REPO
"""

import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

from common import Checks

US = 1e-6
SCENE = """name = "{name}"
[material]
model = "improved-isotropic"
[loading]
grips = "top-bottom"
mode = "edge-velocity"
velocity = 33.0
ramp = 5e-7
[time]
end = 22e-6
"""

# A scene the paper gives no values for (PAPER has no concrete-30): fibers at 30 deg.
FIBER_SCENE = SCENE.replace('model = "improved-isotropic"', 'model = "improved-orthotropic"\ntheta = 30.0') + \
    '[lattice]\norientation = "fibers"\n'


def metrics(t_flaw, t_fail, n_11_3):
    path = {"at": t_fail or 22e-6, "broken_by_stretch": 10, "direction_deg": 0.0, "alignment": 0.9,
            "damage_y_rms_m": 1e-3, "damage_x_rms_m": 1e-2}
    return {"complete": True, "status": "complete", "revision": "abc", "version": "0.1.0",
            "t_init_flaw": t_flaw, "t_init": 5e-6, "t_edge": None, "t_fail": t_fail,
            "damage_points_at": [{"t": 11.3 * US, "damage_points": n_11_3}], "crack_path": path,
            "bond_updates_per_s": 1e9, "loop_s": 1.0, "wall_s": 1.0, "threads": 1, "points": 2000,
            "bonds": 1, "steps": 1}


def series(folder):
    """100 damage points from 5 us (edge damage), from the crack start at 8 us 30 more a sample."""
    with (folder / "series.csv").open("w") as f:
        f.write("t,broken_bonds,damage_points,grip_force,kinetic_energy,strain_energy,grip_work\n")
        for k in range(131):
            t = k * 1e-7
            n = 0 if k < 50 else 100 if k < 80 else 100 + 30 * (k - 80)
            f.write(f"{t!r},0,{n},0,0,0,0\n")


def fields(folder):
    """A snapshot at 11.3 us: 1000 points at phi 0.7, 330 at 0.45, 170 at 0.4, 500 at 0.1."""
    phi = np.array([0.7] * 1000 + [0.45] * 330 + [0.4] * 170 + [0.1] * 500)
    with h5py.File(folder / "fields.h5", "w") as f:
        f["snapshot_times"] = np.array([11.3 * US])
        f["points/xy"] = np.zeros((len(phi), 2))
        f["points"].attrs["dx"] = 2e-4
        f["snapshots/000000/damage"] = phi
        f.attrs["complete"] = 1
        f.attrs["scene"] = "stand-in"


def make_run(root, name, m, scene=SCENE):
    folder = root / "runs" / name
    folder.mkdir(parents=True)
    (folder / "metrics.json").write_text(json.dumps(m))
    (folder / "scene.toml").write_text(scene.format(name=name))
    (root / "scenes" / f"{name}.toml").write_text(scene.format(name=name))
    series(folder)
    fields(folder)


def summary(path):
    cols = ["scene", "m", "seeds", "metric", "unit", "n", "mean", "sd", "median", "min", "max",
            "ci95_low", "ci95_high", "never_share"]
    # As tools/ensembles.py writes it: a `reading` column ("mean": the scenes as they are) and
    # each reading's mean critical stretch.
    cols += ["reading", "s_mean"]
    rows = [["concrete-iso-m10", 10, 32, "t_fail", "s", 28, 19e-6, 1e-6, 19e-6, 15e-6, 22e-6, 18.4e-6, 19.6e-6, 0.125,
             "mean", 0.02],
            ["concrete-iso-m10", 10, 32, "damage_points_at_11.3us", "count", 32, 3900, 50, 3900, 3800, 4000,
             3880, 3920, 0.0, "mean", 0.02],
            ["concrete-iso-m10", 10, 32, "t_fail", "s", 32, 10.15e-6, 1e-6, 10e-6, 9e-6, 11e-6, 9.9e-6,
             10.4e-6, 0.0, "scale", 0.019]]
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        w.writerows(rows)


def breaks(path):
    with path.open("w") as f:
        f.write("scene,variant,t_init_flaw,t_fail,n_11_3\n")
        f.write("concrete-iso,paper,8e-06,1.13e-05,1000\nconcrete-iso,dt 2e-8,8.1e-06,1.13e-05,1000\n"
                "concrete-iso,dt 5e-8,8.3e-06,1.13e-05,1000\n")


def make_page(root, repo):
    (root / "scenes").mkdir()
    make_run(root, "concrete-iso", metrics(8.0 * US, 11.3 * US, 1000))
    make_run(root, "concrete-iso-m10", metrics(8.0 * US, 19.2 * US, 3700))
    make_run(root, "plate-hole-0", metrics(5.5 * US, None, 10))
    beyond = metrics(8.4 * US, 13.3 * US, 1260)
    beyond["crack_path"]["direction_deg"] = 25.0
    make_run(root, "concrete-30", beyond, FIBER_SCENE)
    check = root / "runs" / "plate-hole-0-30us"  # a check run: in runs/, not a scene of its own
    check.mkdir()
    (check / "metrics.json").write_text(json.dumps(metrics(5.5 * US, 24.0 * US, 10)))
    (check / "scene.toml").write_text(SCENE.format(name="plate-hole-0"))
    summary(root / "summary.csv")
    breaks(root / "breaks.csv")
    cmd = [sys.executable, "tools/make_results.py", "--runs", str(root / "runs"), "--scenes", str(root / "scenes"),
           "--out", str(root / "results.md"), "--ensembles", str(root / "summary.csv"),
           "--breaks", str(root / "breaks.csv")]
    r = subprocess.run(cmd, cwd=repo, capture_output=True, text=True)
    return r, (root / "results.md").read_text() if r.returncode == 0 else ""


def row_of(page, scene, quantity):
    for line in page.splitlines():
        if line.startswith(f"| {scene} | {quantity} |"):
            return line
    return ""


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    with tempfile.TemporaryDirectory() as tmp:
        r, page = make_page(Path(tmp), repo)
        c.check(r.returncode == 0, f"make_results.py on the stand-in runs: {r.stderr[-800:]}")
    c.check("| concrete-iso-m10 | — | 8.00 | 5.00 | — | never | 10.10 | 19.00 (+8.90 us) [18.40, 19.60], 28/32, "
            "never 12 % | 3800 | 3900 (+2.6 %) [3880, 3920], 32/32 |" in page,
            "the Weibull row is the ensemble's mean [interval], n/seeds, never share")
    start = row_of(page, "concrete-iso", "crack starts at the flaw")
    c.check("| 8.80 us | 8.00 us | -0.80 us |" in start, f"the start row: {start}")
    c.check("time step 1e-8 s to 5e-8 s (edge-damage.md): 8.00 to 8.30 us" in start, "the dt spread")
    c.check("No other reading of the paper applies here, and no check tried reproduces it: closest is the time "
            "step of the dt 5e-8 run, 8.30 us (-0.50 us from the paper)." in start,
            f"the conclusion names the closest check: {start}")
    c.check(row_of(page, "concrete-iso", "failure") == "", "a match within one sample has no row")
    plate = row_of(page, "plate-hole-0", "failure")
    c.check("the same loading run to 30 us (plate-hole-0-30us): 24.00 us" in plate, f"a plate's longer run: {plate}")
    count = row_of(page, "concrete-iso", "damage points at 11.3 us")
    c.check("the count reaches 1330 at 12.10 us (+0.80 us from 11.3 us)" in count, f"time to reach: {count}")
    c.check("a damage threshold in [0.400, 0.450) instead of 0.5 gives 1330 points at 11.3 us (phi > 0.5: 1000)"
            in count, "the threshold from the snapshot")
    c.check("100 of the 1000 points (10.0 %) were damaged before the crack started at the flaw" in count
            and "without them 900" in count, "the edge-damage share from series.csv")
    c.check("Matching needs counting at 12.10 us instead of 11.3 us or a damage threshold of 0.400 to 0.450."
            in count, f"the count's conclusion says what matching needs: {count}")
    fail = row_of(page, "concrete-iso-m10", "failure")
    c.check("ensemble: 95 % interval of the mean 18.40 us to 19.60 us, seeds from 15.00 us to 22.00 us; "
            "12 % of the seeds never reach it (separation.md: plates that are not separated)" in fail, f"the ensemble spread: {fail}")
    c.check("Reproduced within one sample or 10 % by the Weibull reading 'scale' (ensembles.md) (10.15 us)." in fail,
            "another Weibull reading of summary.csv that reproduces the paper is named")
    c.check(row_of(page, "concrete-iso-m10", "damage points at 11.3 us") == "",
            "the ensemble mean within 10 % has no row, though the seed-1 run is 2.6 % off")
    beyond_section(c, page)
    return c.done()


def beyond_section(c, page):
    """A scene without paper values: its own table of OrthoPD's figures, in no table against the paper."""
    _, _, beyond = page.partition("## Scenes beyond the paper")
    beyond = beyond.split("\n## ", 1)[0]
    c.check("[fiber-angle.md](fiber-angle.md)" in beyond and "`python3 tools/fiber_sweep.py`" in beyond,
            "the section links the fiber-angle page and names its command")
    c.check("| concrete-30 | 30 | fibers | 8.40 | 5.00 | never | 13.30 | 1260 | 25.0 | 0.90 | yes (5.0 deg off) |"
            in beyond, f"the row of concrete-30: {beyond}")
    before = page.partition("## Scenes beyond the paper")[0].partition("## Throughput")[0]
    c.check("| concrete-30 |" not in before and "Other scenes" not in before,
            "concrete-30 is in no table against the paper (times, differences, crack paths)")
    c.check("| concrete-30 | 1.000e+09 |" in page.partition("## Throughput")[2], "concrete-30 has its throughput row")


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
