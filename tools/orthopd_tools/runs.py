"""Reading OrthoPD's run folders (metrics.json, scene.toml, series.csv, load_deflection.csv,
fields.h5), and the orthopd binary the tools run."""

import csv
import json
import os
import subprocess
import time
import tomllib
from pathlib import Path

from orthopd_tools.markdown import write_atomic
from orthopd_tools.repo import REPO


class RunError(Exception):
    """A run folder that lacks a file, or holds one that cannot be read."""


def orthopd_binary():
    """The solver: $ORTHOPD when set, else build/orthopd of this repository."""
    return Path(os.environ.get("ORTHOPD", REPO / "build" / "orthopd"))


def read_columns(path, missing, empty):
    """A CSV file with a header as a dict of columns (floats); RunError with the file and the
    given reasons when it is missing or has no rows."""
    if not path.is_file():
        raise RunError(f"{path}: missing ({missing})")
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise RunError(f"{path}: {empty}")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def read_series(run):
    """series.csv of a run folder as a dict of columns (floats)."""
    return read_columns(Path(run) / "series.csv", f"is {run} a run folder?", "no samples")


def read_metrics(run):
    """metrics.json of a run folder, or None when the run left none (it died)."""
    path = Path(run) / "metrics.json"
    if not path.is_file():
        return None
    return json.loads(path.read_text())


def read_complete_metrics(run):
    """metrics.json of a run that completed; None when it is missing, unreadable or partial."""
    try:
        m = json.loads((Path(run) / "metrics.json").read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return m if m.get("complete") is True else None


def read_scene(run):
    """The resolved scene.toml a run folder holds."""
    return tomllib.loads((Path(run) / "scene.toml").read_text())


def read_load_deflection(run):
    """load_deflection.csv of a quasi-static run folder as a dict of columns (floats), and its
    scene.toml (the beam's geometry and material)."""
    cols = read_columns(Path(run) / "load_deflection.csv", f"is {run} the run folder of a quasi-static scene?",
                        "no converged increment")
    return cols, read_scene(run)


def run_label(run, metrics):
    """The scene's name, with "(partial)" for a run that did not complete."""
    name = metrics.get("scene", Path(run).name) if metrics else Path(run).name
    return name if metrics and metrics.get("complete") else f"{name} (partial)"


def read_snapshot(run, time):
    """The damage of the fields.h5 snapshot nearest to `time` (s): a dict of the reference
    positions xy, the damage phi, dx, the snapshot's time, the scene and whether the run
    completed."""
    import h5py  # Debian's python3-h5py; only fields.h5 needs it
    import numpy as np

    path = Path(run) / "fields.h5"
    if not path.is_file():
        raise RunError(f"{path}: missing (the scene's [output] asks for no fields)")
    with h5py.File(path, "r") as f:
        times = f["snapshot_times"][:]
        if len(times) == 0:
            raise RunError(f"{path}: no snapshots")
        k = int(np.argmin(np.abs(times - time)))
        group = f"snapshots/{k:06d}"
        if "damage" not in f[group]:
            raise RunError(f"{path}: the snapshots hold no damage (output.fields)")
        return {"xy": f["points/xy"][:], "phi": f[group]["damage"][:], "dx": float(f["points"].attrs["dx"]),
                "t": float(times[k]), "complete": int(f.attrs["complete"]), "scene": f.attrs["scene"]}


def run_recorded(cmd, out, reuse, label):
    """Runs the orthopd command `cmd` (whose run folder is `out`) from the repository root and
    records the command and its wall time in out/study.json, for the studies that rerun only
    what changed: with `reuse`, a folder whose metrics.json is complete and whose study.json
    holds the same command is kept and nothing runs. RunError with the command's last output
    when it fails."""
    record = Path(out) / "study.json"
    if reuse and record.is_file() and read_complete_metrics(out):
        if json.loads(record.read_text()).get("command") == cmd[1:]:
            return
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
    if r.returncode != 0:
        raise RunError(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr[-2000:]}")
    wall = time.monotonic() - t0
    write_atomic(record, json.dumps({"command": cmd[1:], "wall_s": wall}, indent=2) + "\n")
    print(f"{label}: {out}: {wall:.1f} s", flush=True)
