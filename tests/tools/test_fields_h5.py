"""fields.h5 and fields.xmf read back with Debian's python3-h5py, independently of the C++
wrapper: the layout, the reference positions, the grips' prescribed motion, the damage
counts against series.csv and metrics.json, and the XDMF references.

    python3 test_fields_h5.py ORTHOPD FIXTURE
"""

import csv
import json
import math
import sys
import tempfile
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np

from common import Checks, run_fixture


def main(orthopd, fixture):
    c = Checks()
    with tempfile.TemporaryDirectory() as tmp:
        run = run_fixture(orthopd, fixture, Path(tmp) / "run")
        scene = tomllib.loads((run / "scene.toml").read_text())
        metrics = json.loads((run / "metrics.json").read_text())
        with (run / "series.csv").open(newline="") as f:
            series = list(csv.DictReader(f))
        f = h5py.File(run / "fields.h5", "r")

        c.check(f.attrs["format"] == "orthopd-fields" and f.attrs["format_version"] == 1, "format attributes")
        c.check(f.attrs["complete"] == 1 and f.attrs["status"] == "complete", "complete run")
        c.check(f.attrs["scene_hash"] == metrics["scene_hash"], "scene hash as in metrics.json")
        c.check(tomllib.loads(f.attrs["scene_toml"]) == scene, "scene_toml is the resolved scene.toml")
        c.check(json.loads(f.attrs["metrics_json"]) == metrics, "metrics_json is metrics.json")
        c.check(f["scene"].attrs["plate.width"] == scene["plate"]["width"], "/scene attributes")
        c.check(f["scene"].attrs["output.fields"] == "displacement, damage, velocity", "/scene output.fields")

        # Points: cell centres of the lattice, row-major (iy, then ix), holes none here.
        xy, ix, iy = f["points/xy"][:], f["points/ix"][:], f["points/iy"][:]
        n = int(f.attrs["points"])
        dx, W, H = scene["lattice"]["dx"], scene["plate"]["width"], scene["plate"]["height"]
        nx, ny = round(W / dx), round(H / dx)
        c.check(n == nx * ny == len(xy) == metrics["points"], f"{n} points, {nx} x {ny} lattice")
        c.check(np.allclose(xy[:, 0], -W / 2 + (ix + 0.5) * dx, rtol=0, atol=1e-12 * W), "x of the cell centres")
        c.check(np.allclose(xy[:, 1], -H / 2 + (iy + 0.5) * dx, rtol=0, atol=1e-12 * H), "y of the cell centres")
        site = iy.astype(np.int64) * nx + ix
        c.check(bool(np.all(np.diff(site) > 0)), "points in row-major lattice order")
        c.check(np.array_equal(f["points/vertex"][:], np.arange(n)), "Polyvertex connectivity 0 .. n-1")

        # Snapshots at 0, 1, 2, 2.5, 3, 4 us (interval and snapshot_at merged, in time order).
        times = f["snapshot_times"][:]
        c.check(np.allclose(times, [0, 1e-6, 2e-6, 2.5e-6, 3e-6, 4e-6], rtol=1e-12, atol=0), f"snapshot times {times}")
        groups = sorted(f["snapshots"])
        c.check(len(groups) == len(times) == f.attrs["snapshots"], "one group per snapshot")
        delta = scene["lattice"]["horizon_ratio"] * dx
        top = xy[:, 1] >= H / 2 - delta
        bottom = xy[:, 1] <= -H / 2 + delta
        v = scene["loading"]["velocity"]
        counts = {}
        for k, g in enumerate(groups):
            s = f["snapshots"][g]
            t = s.attrs["time"]
            u, phi, vel = s["displacement"][:], s["damage"][:], s["velocity"][:]
            c.check(u.shape == (n, 2) and vel.shape == (n, 2) and phi.shape == (n,), f"{g} shapes")
            c.check(t == times[k] and s.attrs["step"] == f["snapshot_steps"][k], f"{g} time and step")
            # The grips move at +-v from t = 0 (no ramp in the fixture).
            c.check(np.allclose(u[top, 1], v * t, rtol=1e-12, atol=1e-18), f"{g}: top grip at v t")
            c.check(np.allclose(u[bottom, 1], -v * t, rtol=1e-12, atol=1e-18), f"{g}: bottom grip at -v t")
            c.check(np.allclose(vel[top, 1], v), f"{g}: top grip velocity v")
            c.check(bool(np.all((phi >= 0) & (phi <= 1))), f"{g}: damage in [0, 1]")
            counts[round(t * 1e9)] = int(np.sum(phi > 0.5))
        c.check(counts[0] == metrics["damage_points_initial"], "damage points at t = 0 as in metrics.json")
        for d in metrics["damage_points_at"]:
            c.check(counts.get(round(d["t"] * 1e9)) == d["damage_points"], f"damage points at {d['t']} as in metrics.json")
        c.check(counts[4000] > counts[0], "the fixture breaks")

        # The series: series.csv's columns (written there with 10 digits).
        c.check(len(f["series/t"]) == len(series), "one series entry per sample")
        for col in ("t", "broken_bonds", "damage_points", "grip_force", "kinetic_energy", "strain_energy", "grip_work"):
            want = np.array([float(r[col]) for r in series])
            # equal_nan: the energies are nan between energy samples (docs/model.md section 13).
            c.check(np.allclose(f["series"][col][:], want, rtol=1e-9, atol=1e-300, equal_nan=True),
                    f"series/{col} = series.csv")
        by_t = {round(t * 1e9): int(d) for t, d in zip(f["series/t"][:], f["series/damage_points"][:])}
        c.check(all(by_t[k] == counts[k] for k in counts if k in by_t), "snapshot damage points = series")

        # The XDMF sidecar: one grid per snapshot, every reference resolves with its shape.
        root = ET.parse(run / "fields.xmf").getroot()
        grids = root.findall("./Domain/Grid/Grid")
        c.check(len(grids) == len(groups), "one XDMF grid per snapshot")
        c.check([float(gr.find("Time").get("Value")) for gr in grids] == list(times), "XDMF times")
        for item in root.iter("DataItem"):
            name, path = item.text.split(":", 1)
            dims = tuple(int(x) for x in item.get("Dimensions").split())
            c.check(name == "fields.h5" and path in f and f[path].shape == dims, f"XDMF reference {item.text}")
        c.check(root.find("./Domain/Grid/Grid/Topology").get("TopologyType") == "Polyvertex", "Polyvertex topology")

        images = sorted(p.name for p in (run / "images").glob("*.png"))
        c.check(images == ["damage-000.000us.png", "damage-002.000us.png", "damage-004.000us.png"], f"images {images}")
        f.close()
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
