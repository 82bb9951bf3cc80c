"""The time-step and precision grid of tools/study.py's timestep part: which scenes, which dt
and precisions, the run folders, running them (side by side) and reading each back as a row.

The reference of a scene is its run at dt = 1e-8 s (the paper's) in double precision. The dt
grid is the steps that divide the sampling interval (a dt that does not is refused, docs/model.md
section 12), at most 0.9 dt_crit, dt_crit from the reference's derived.json; one step below
the reference's, 5e-9 s, checks the reference itself: a metric that moves as much from 1e-8
to 5e-9 s as from 1e-8 to 2e-8 s has not converged at the paper's dt. Such finer runs are
never candidates of the choice (timestep_choice.py)."""

import concurrent.futures
import json
import math
import subprocess
import time
from pathlib import Path

from orthopd_tools.markdown import write_atomic
from orthopd_tools.plates import where_class
from orthopd_tools.repo import REPO, shown
from orthopd_tools.runs import RunError, read_complete_metrics, read_scene

REFERENCE_DT = 1e-8
REFERENCE_PRECISION = "double"
PRECISIONS = ["double", "mixed"]
STEPS_PER_SAMPLE = [20, 10, 5, 4, 3, 2, 1]  # dt = interval / k: 5e-9, 1e-8, 2e-8, 2.5e-8, 3.3e-8, 5e-8, 1e-7 s
DT_CRIT_LIMIT = 0.9

# The paper's sections of the dynamic scenes (docs/scenes.md): title, scenes. concrete-30 and
# concrete-60 are beyond the paper; the beam (section 5.1) is quasi-static, with no time step.
SECTIONS = [
    ("5.2", "orthotropic plates with a crack or a hole, loaded along x",
     ["plate-crack-0", "plate-crack-45", "plate-hole-0", "plate-hole-45"]),
    ("6.1", "isotropic concrete and its Weibull variants",
     ["concrete-iso", "concrete-iso-m10", "concrete-iso-m20", "concrete-iso-m30"]),
    ("6.2", "concrete with 0 deg fibers and its Weibull variants",
     ["concrete-0", "concrete-0-m10", "concrete-0-m20", "concrete-0-m30"]),
    ("6.3", "concrete with 45 deg fibers and its Weibull variants",
     ["concrete-45", "concrete-45-m10", "concrete-45-m20", "concrete-45-m30"]),
]
SCENES = [name for _, _, names in SECTIONS for name in names]


def section_of(scene):
    return next(number for number, _, names in SECTIONS if scene in names)


def dt_grid(dt_crit, interval):
    """The dt of the grid, smallest first: interval / k for k of STEPS_PER_SAMPLE at or below
    0.9 dt_crit, and the largest step below 0.9 dt_crit that divides the interval."""
    top = DT_CRIT_LIMIT * dt_crit
    largest = interval / math.ceil(interval / top - 1e-9)
    return sorted({interval / k for k in STEPS_PER_SAMPLE if interval / k <= top * (1 + 1e-12)} | {largest})


def is_finer(dt):
    """A run below the reference's dt: a check of the reference, not a setting to choose."""
    return dt < REFERENCE_DT * (1 - 1e-9)


def setting_sets(dt, precision):
    """The --set overrides of a setting. Double passes no precision key: the scene's default,
    so its runs stay the same command (and --reuse keeps them) whether or not the solver
    knows numerics.precision."""
    sets = [f"time.dt={dt!r}"]
    if precision != "double":
        sets.append(f'numerics.precision="{precision}"')
    return sets


def folder(runs, scene, dt, precision):
    return Path(runs) / f"timestep-{scene}-dt{dt:.4g}-{precision}"


def scene_file(scene):
    return REPO / "scenes" / f"{scene}.toml"


def run_one(orthopd, scene, dt, precision, runs, threads, jobs, reuse):
    """Runs one setting into its folder, unless --reuse finds it there complete with the same
    scene, overrides and threads (the key of study.json: not the folder's path, so a runs
    folder moved or copied is still reused). The folder."""
    out = folder(runs, scene, dt, precision)
    key = {"scene": shown(scene_file(scene)), "sets": setting_sets(dt, precision), "threads": threads}
    record = out / "study.json"
    if reuse and record.is_file() and read_complete_metrics(out):
        if json.loads(record.read_text()).get("key") == key:
            return out
    cmd = [str(orthopd), "run", key["scene"], "--out", shown(out), "--threads", str(threads), "--no-images",
           "--no-fields"]
    for s in key["sets"]:
        cmd += ["--set", s]
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
    wall = time.monotonic() - t0
    if r.returncode != 0:
        raise RunError(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout[-1500:]}{r.stderr[-1500:]}")
    write_atomic(record, json.dumps({"command": cmd[1:], "key": key, "wall_s": wall, "jobs": jobs},
                                    indent=2) + "\n")
    print(f"study: {shown(out)}: {wall:.1f} s", flush=True)
    return out


def run_all(jobs, tasks):
    """Runs the (function, args) tasks, `jobs` at a time. On a failure the tasks not started
    are dropped and the failure is raised once the running ones have finished (no run is left
    half-written by it)."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(fn, *args) for fn, args in tasks]
        try:
            return [f.result() for f in futures]
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise


def check_precisions(orthopd, precisions):
    """RunError, before anything runs, when the solver refuses a precision asked for."""
    for p in precisions:
        if p == "double":
            continue
        cmd = [str(orthopd), "info", shown(scene_file(SCENES[0])), "--set", setting_sets(REFERENCE_DT, p)[1]]
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
        if r.returncode != 0:
            raise RunError(f"{' '.join(cmd[1:])}: this orthopd refuses precision {p!r} ({r.stderr.strip()[-300:]}); "
                           "--precisions double runs the double half alone")


def run_grid(orthopd, runs, scenes, precisions, threads, jobs, reuse):
    """The references first (their derived.json gives dt_crit), then every other setting."""
    run_all(jobs, [(run_one, (orthopd, s, REFERENCE_DT, REFERENCE_PRECISION, runs, threads, jobs, reuse))
                   for s in scenes])
    tasks = []
    for s in scenes:
        derived = json.loads((folder(runs, s, REFERENCE_DT, REFERENCE_PRECISION) / "derived.json").read_text())
        interval = read_complete_metrics(folder(runs, s, REFERENCE_DT, REFERENCE_PRECISION))["sampling_interval"]
        for dt in dt_grid(derived["dt_crit_s"], interval):
            for p in precisions:
                if (dt, p) != (REFERENCE_DT, REFERENCE_PRECISION):
                    tasks.append((run_one, (orthopd, s, dt, p, runs, threads, jobs, reuse)))
    # The longest runs (smallest dt) first: two jobs then end together.
    tasks.sort(key=lambda t: t[1][2])
    run_all(jobs, tasks)


def read_rows(runs, scenes):
    """Every run of the grid found complete under runs, as rows; a scene without its
    reference is left out (returned in the second list)."""
    rows, missing = [], []
    for s in scenes:
        ref = folder(runs, s, REFERENCE_DT, REFERENCE_PRECISION)
        if not read_complete_metrics(ref):
            missing.append(s)
            continue
        derived = json.loads((ref / "derived.json").read_text())
        interval = read_complete_metrics(ref)["sampling_interval"]
        for dt in dt_grid(derived["dt_crit_s"], interval):
            for p in PRECISIONS:
                out = folder(runs, s, dt, p)
                if read_complete_metrics(out) and (out / "study.json").is_file():
                    rows.append(read_row(out, s, dt, p))
    return rows, missing


def run_precision(metrics, derived):
    """The precision a run reports, where it reports one; None if it does not."""
    return metrics.get("precision") or derived.get("precision") or derived.get("kernel", {}).get("precision")


def read_row(out, scene, dt, precision):
    """One run as a row of the study: its setting, loop time and metrics."""
    metrics = read_complete_metrics(out)
    derived = json.loads((out / "derived.json").read_text())
    record = json.loads((out / "study.json").read_text())
    reported = run_precision(metrics, derived)
    if reported is not None and reported != precision:
        raise RunError(f"{shown(out)}: the run reports precision {reported!r}, its folder says {precision!r}")
    if abs(metrics["dt"] - dt) > 1e-9 * dt:
        raise RunError(f"{shown(out)}: the run's dt = {metrics['dt']} s, its folder says {dt} s")
    where = metrics.get("t_break_where")
    return {"scene": scene, "section": section_of(scene), "dt_s": dt, "dt_over_dt_crit": dt / metrics["dt_crit"],
            "precision": precision, "steps": metrics["steps"], "sample_every": derived["sample_every_steps"],
            "loop_s": metrics["loop_s"], "wall_s": record["wall_s"], "threads": metrics["threads"],
            "jobs": record.get("jobs", 1),
            "t_break": metrics["t_break"], "t_break_where": None if where is None else where_class(read_scene(out), where),
            "t_init": metrics["t_init"], "t_init_flaw": metrics.get("t_init_flaw"), "t_edge": metrics.get("t_edge"),
            "t_fail": metrics["t_fail"],
            "damage": {round(d["t"] * 1e9): d["damage_points"] for d in metrics["damage_points_at"]},
            "direction_deg": metrics.get("crack_path", {}).get("direction_deg"),
            "max_energy_ratio": metrics.get("max_energy_ratio")}
