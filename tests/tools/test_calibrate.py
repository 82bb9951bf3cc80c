"""tools/calibrate.py and orthopd_tools.calibration: one calibration per section of the paper,
described by data (its scene, the paper's numbers mapped to OrthoPD's metrics, its grid); the
score of each against hand-made metrics (a metric that never happened adds 1); the sensitivity's
neighbouring velocities; and the page the script writes with both calibrations, run on a
stand-in solver that writes a metrics.json whose crack times depend on the loading (each
section's grid, its best loading and the runs at -+ 5 % beside it; --reuse running nothing
again).

    python3 test_calibrate.py ORTHOPD FIXTURE REPO
"""

import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks

# A solver that runs nothing: its metrics.json matches the paper exactly at one loading per
# scene and drifts away from it with the velocity; every call is logged.
STAND_IN = r'''#!{python}
import json, os, sys, tomllib
from pathlib import Path
args = sys.argv[1:]
scene = tomllib.loads(Path(args[1]).read_text())["name"]
out = Path(args[args.index("--out") + 1])
sets = dict(args[i + 1].split("=", 1) for i, a in enumerate(args) if a == "--set")
mode, v, ramp = sets["loading.mode"], float(sets["loading.velocity"]), float(sets["loading.ramp"])
best = {{"concrete-iso": ("edge-velocity", 33.0, 5e-7), "plate-crack-0": ("strain-rate", 55.0, 0.0)}}[scene]
f = 1.0 + abs(v - best[1]) / best[1] + (0.0 if mode == best[0] else 0.5) + abs(ramp - best[2]) * 1e5
m = {{"complete": True, "revision": "stand-in", "version": "0", "t_end": 2e-05,
      "t_init_flaw": (8.8e-6 if scene == "concrete-iso" else 5.5e-6) * f,
      "t_edge": None if v > 90 else 14e-6 * f, "t_fail": 11.3e-6 * f,
      "damage_points_at": [{{"t": 1.13e-05, "damage_points": round(1330 * f)}}]}}
out.mkdir(parents=True, exist_ok=True)
(out / "metrics.json").write_text(json.dumps(m))
with open(os.environ["CALLS"], "a") as log:
    log.write(" ".join(args) + "\n")
'''


def check_scores(c, calibration):
    s52, s6 = calibration.SECTION_5_2, calibration.SECTION_6
    score, terms = calibration.score_of(s52, {"t_init_flaw": 6.6e-6, "t_edge": 12.6e-6})
    c.check(math.isclose(terms[0], 0.2) and math.isclose(terms[1], 0.1)
            and math.isclose(score, 0.3), f"5.2: |6.6 - 5.5| / 5.5 + |12.6 - 14| / 14 = {terms}")
    score, terms = calibration.score_of(s52, {"t_init_flaw": 5.5e-6, "t_edge": None,
                                              "t_fail": 14e-6})
    c.check(terms == (0.0, 1.0) and score == 1.0, f"5.2: t_edge never adds 1, t_fail unused: {terms}")
    metrics = {"t_init_flaw": 8.8e-6, "t_fail": 11.3e-6 * 1.5,
               "damage_points_at": [{"t": 11.3e-6, "damage_points": 665}]}
    score, terms = calibration.score_of(s6, metrics)
    c.check(terms[0] == 0.0 and math.isclose(terms[1], 0.5) and math.isclose(terms[2], 0.5),
            f"6: initiation, failure and the count at 11.3 us: {terms}")
    score, terms = calibration.score_of(s6, {"t_init_flaw": 8.8e-6, "t_fail": 11.3e-6})
    c.check(terms == (0.0, 0.0, 1.0), f"6: a count not sampled adds 1: {terms}")
    c.check(calibration.neighbours(s52, "strain-rate", 55.0, 0.0)
            == [("strain-rate", 52.25, 0.0), ("strain-rate", 57.75, 0.0)], "-+ 5 % of 55 m/s")


def check_data(c, calibration, paper, repo):
    names = [cal.name for cal in calibration.CALIBRATIONS]
    c.check(names == ["section-6", "section-5.2"], f"one calibration per section: {names}")
    for cal in calibration.CALIBRATIONS:
        scene = Path(repo) / cal.scene
        c.check(scene.is_file() and scene.stem == cal.paper, f"{cal.name}: scene {cal.scene}")
        for key in cal.targets:
            c.check(key in paper.PAPER[cal.paper] and key in calibration.METRIC_OF,
                    f"{cal.name}: target {key} is the paper's and has an OrthoPD metric")
        c.check(len(set(cal.grid)) == len(cal.grid) >= 3, f"{cal.name}: a grid without repeats")
    c.check(calibration.SECTION_5_2.targets == ("start", "edge"), "5.2: start -> t_init_flaw, edge -> t_edge")
    c.check(calibration.METRIC_OF["start"][0] == "t_init_flaw" and calibration.METRIC_OF["edge"][0] == "t_edge"
            and calibration.METRIC_OF["fail"][0] == "t_fail", "the metrics of start, edge, fail")


def check_page(c, repo, tmp):
    stand_in = Path(tmp) / "orthopd"
    stand_in.write_text(STAND_IN.format(python=sys.executable))
    stand_in.chmod(0o755)
    env = dict(os.environ, ORTHOPD=str(stand_in), CALLS=str(Path(tmp) / "calls.log"))
    runs, out = Path(tmp) / "runs", Path(tmp) / "calibration.md"
    cmd = [sys.executable, str(Path(repo) / "tools" / "calibrate.py"), "--runs", str(runs), "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    c.check(r.returncode == 0, f"calibrate.py on the stand-in: {r.stdout[-800:]}{r.stderr[-800:]}")
    if r.returncode != 0:
        return
    text = out.read_text()
    calls = (Path(tmp) / "calls.log").read_text().splitlines()
    c.check(len(calls) == 12 + 2 + 14 + 2, f"both grids and two neighbours each: {len(calls)} runs")
    s6, _, s52 = text.partition("## Section 5.2: plate-crack-0")
    c.check("## Section 6: concrete-iso" in s6 and s52, "the page has both sections")
    c.check("**edge-velocity, 33 m/s each grip, ramp 0.5 us**: score 0.000" in s6, "section 6's best")
    c.check("**strain-rate, 55 m/s each grip, ramp 0 us**: score 0.000" in s52, "section 5.2's best")
    c.check("| -5 % | strain-rate | 52.25 | 0 |" in s52 and "| +5 % | strain-rate | 57.75 | 0 |" in s52
            and "| **best** | strain-rate | 55 | 0 |" in s52, "section 5.2's sensitivity beside its best")
    c.check("| -5 % | edge-velocity | 31.35 | 0.5 |" in s6 and "| +5 % | edge-velocity | 34.65 | 0.5 |" in s6,
            "section 6's sensitivity")
    c.check("| crack reaches the boundary | 14.00 us | sec. 5.2, Fig. 9c | t_edge |" in s52
            and "t_fail" not in s52.split("### Grid")[0], "section 5.2's targets: start and edge only")
    c.check("never" in s52 and "+ 1.000" in s52, "a t_edge that never happened adds 1")
    c.check("--set time.end=16e-6" in s6 and "time.end" not in s52, "section 6's own setting only there")
    c.check(all("--set time.end=16e-6" in line for line in calls if "concrete-iso" in line),
            "section 6 runs to 16 us")
    again = subprocess.run(cmd + ["--reuse"], capture_output=True, text=True, env=env)
    calls_after = (Path(tmp) / "calls.log").read_text().splitlines()
    c.check(again.returncode == 0 and len(calls_after) == len(calls) and out.read_text() == text,
            f"--reuse runs nothing again and writes the same page: {len(calls_after)}")
    only = subprocess.run(cmd + ["--only", "section-6", "--grid", "edge-velocity:30:0"], capture_output=True,
                          text=True, env=env)
    c.check(only.returncode == 0 and "Section 5.2" not in out.read_text()
            and "--only section-6 --grid edge-velocity:30:0" in out.read_text(),
            f"--only with --grid: one section, and the page says how it was made: {only.stderr[-300:]}")
    bad = subprocess.run(cmd + ["--grid", "edge-velocity:30:0"], capture_output=True, text=True, env=env)
    c.check(bad.returncode == 2 and "--only" in bad.stderr, f"--grid without --only refused: {bad.stderr}")


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    sys.path.insert(0, str(Path(repo) / "tools"))
    from orthopd_tools import calibration, paper
    check_scores(c, calibration)
    check_data(c, calibration, paper, repo)
    with tempfile.TemporaryDirectory() as tmp:
        check_page(c, repo, tmp)
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
