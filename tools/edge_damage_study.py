#!/usr/bin/python3
"""What breaks the first bonds away from the flaws, and why the time of that first break moves
with the time step: writes docs/edge-damage.md and docs/edge-damage/*.

    python3 tools/edge_damage_study.py [--threads 2] [--runs runs/edge-damage] [--reuse]
                                       [--variant NAME=key=value[;key=value] ...]

Two sets of runs of the section 6 plates, each a variant of the paper scene (VARIANTS below:
the time step, the grip ramp, the grip-layer depth; --variant adds one, e.g. a surface
correction):

  probe   scenes/concrete-iso.toml with bonds that cannot break (s0 = 1) and displacement
          snapshots every 0.25 us to 7 us: the largest bond stretch, over s0 = 0.02, in the
          free-edge layer, in the interior away from the flaws and in the grip corners, at
          every snapshot (from fields.h5, the stretch of every bond of the family)
  breaks  scenes/concrete-{iso,0,45}.toml and one Weibull draw (concrete-iso-m10): where and when the first
          bond breaks, t_init, the flaw metrics and the damage points before the flaw starts
          and at 11.3 us

--reuse keeps a run whose folder holds a complete metrics.json made by the same command.
"""

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import h5py
import numpy as np

from orthopd_tools.markdown import table, us, write_atomic
from orthopd_tools.paper import DAMAGE_AT, US, damage_points_at
from orthopd_tools.plates import where_class
from orthopd_tools.plotting import plt, save
from orthopd_tools.repo import REPO
from orthopd_tools.runs import RunError, orthopd_binary, read_complete_metrics, read_scene, read_series, run_recorded

S0 = 0.02  # concrete-iso's critical stretch
PROBE_SCENE = "scenes/concrete-iso.toml"
BREAK_SCENES = ["scenes/concrete-iso.toml", "scenes/concrete-0.toml", "scenes/concrete-45.toml",
                "scenes/concrete-iso-m10.toml"]
PROBE_END = 7e-6
PROBE_INTERVAL = 2.5e-7
DELTA_ISO = 3.015 * 0.2e-3  # the section 6 plates' horizon (m)

# name -> the --set overrides of the paper scene (which has dt = 1e-8 s, ramp 0.5 us, grips delta deep).
VARIANTS = {
    "paper": [],
    "dt 2e-8": ["time.dt=2e-8"],
    "dt 2.5e-8": ["time.dt=2.5e-8"],
    "dt 5e-8": ["time.dt=5e-8"],
    "ramp 0": ["loading.ramp=0"],
    "ramp 1 us": ["loading.ramp=1e-6"],
    "ramp 2 us": ["loading.ramp=2e-6"],
    "grip 1 row": ["loading.grip_depth=0.1e-3"],
    "grip 2 delta": [f"loading.grip_depth={2 * DELTA_ISO:.6g}"],
    "surface energy": ['material.surface_correction="energy"'],
}


class StudyError(Exception):
    pass


def run(out, scene, sets, threads, reuse, fields):
    cmd = [str(orthopd_binary()), "run", scene, "--out", str(out), "--threads", str(threads), "--no-images"]
    if not fields:
        cmd.append("--no-fields")
    for s in sets:
        cmd += ["--set", s]
    run_recorded(cmd, out, reuse, "edge-damage")


# ---- the probe: bond stretch per region from the snapshots ----------------------------------


def family_offsets(ratio):
    """Half the family's lattice offsets (a, b) with b > 0 or (b = 0, a > 0): each pair once."""
    r = int(math.floor(ratio))
    return [(a, b) for a in range(-r, r + 1) for b in range(0, r + 1)
            if (b > 0 or a > 0) and a * a + b * b <= ratio * ratio]


def largest_stretch(u, dx, offsets):
    """Per lattice site, the largest stretch of its bonds (NaN-free: -inf where no point)."""
    ny, nx = u.shape[:2]
    top = np.full((ny, nx), -np.inf)
    for a, b in offsets:
        i0, i1 = max(0, -a), nx - max(0, a)
        near, far = u[0:ny - b, i0:i1], u[b:ny, i0 + a:i1 + a]
        length = math.hypot(a, b) * dx
        s = (np.hypot(a * dx + far[..., 0] - near[..., 0], b * dx + far[..., 1] - near[..., 1]) - length) / length
        s = np.where(np.isnan(s), -np.inf, s)
        top[0:ny - b, i0:i1] = np.maximum(top[0:ny - b, i0:i1], s)
        top[b:ny, i0 + a:i1 + a] = np.maximum(top[b:ny, i0 + a:i1 + a], s)
    return top


def regions(nx, ny, dx, delta, grip_depth):
    """Masks of the lattice: free-edge layer (within delta of x = +-35 mm, outside the grip
    zones), interior band (8 to 14 mm from the centre in x: clear of the hole and the
    cracks), grip zones (within grip_depth + delta of y = +-20 mm)."""
    x = (np.arange(nx) - (nx - 1) / 2) * dx
    y = (np.arange(ny) - (ny - 1) / 2) * dx
    X, Y = np.meshgrid(x, y)
    hx, hy = nx * dx / 2, ny * dx / 2
    grip = np.abs(Y) >= hy - grip_depth - delta
    edge = (np.abs(X) >= hx - delta) & ~grip
    interior = (np.abs(X) >= 8e-3) & (np.abs(X) <= 14e-3) & ~grip
    return {"edge": edge, "interior": interior, "grip": grip}, X, Y


def probe_series(run_dir, grip_depth):
    with h5py.File(Path(run_dir) / "fields.h5") as f:
        pts = f["points"]
        nx, ny, dx = int(pts.attrs["nx"]), int(pts.attrs["ny"]), float(pts.attrs["dx"])
        ix, iy = pts["ix"][:], pts["iy"][:]
        ratio = float(f["scene"].attrs["lattice.horizon_ratio"])
        masks, X, Y = regions(nx, ny, dx, ratio * dx, grip_depth)
        offsets = family_offsets(ratio)
        rows = []
        for name in sorted(f["snapshots"]):
            g = f["snapshots"][name]
            u = np.full((ny, nx, 2), np.nan)
            u[iy, ix] = g["displacement"][:]
            s = largest_stretch(u, dx, offsets)
            row = {"t": float(g.attrs["time"])}
            for region, mask in masks.items():
                v = np.where(mask, s, -np.inf)
                k = np.unravel_index(np.argmax(v), v.shape)
                row[region] = float(v[k]) / S0 if np.isfinite(v[k]) else 0.0
                row[region + "_y_mm"] = float(Y[k]) * 1e3
            rows.append(row)
    return rows


def probe(args):
    out = {}
    for name, sets in VARIANTS.items():
        folder = args.runs / "probe" / slug(name)
        run(folder, PROBE_SCENE, sets + ["material.s0=1", f"time.end={PROBE_END}", "metrics.damage_at=[]",
                                          'output.fields=["displacement"]',
                                          f"output.snapshot_interval={PROBE_INTERVAL}"], args.threads,
            args.reuse, fields=True)
        out[name] = probe_series(folder, grip_depth_of(sets))
    return out


def grip_depth_of(sets):
    for s in sets:
        if s.startswith("loading.grip_depth="):
            return float(s.split("=", 1)[1])
    return DELTA_ISO


def slug(name):
    return name.replace(" ", "-").replace(".", "p")


# ---- the breaking runs -----------------------------------------------------------------------


def damage_before(series, t):
    """Damage points at the last sample before t (None when t is None)."""
    if t is None:
        return None
    n = [d for tt, d in zip(series["t"], series["damage_points"]) if tt < t - 1e-12]
    return int(n[-1]) if n else 0


def breaks(args):
    rows = []
    for scene_path in BREAK_SCENES:
        for name, sets in VARIANTS.items():
            folder = args.runs / "breaks" / Path(scene_path).stem / slug(name)
            run(folder, scene_path, sets, args.threads, args.reuse, fields=False)
            m = read_complete_metrics(folder)
            scene = read_scene(folder)
            series = read_series(folder)
            rows.append({
                "scene": Path(scene_path).stem, "variant": name, "t_break": m["t_break"],
                "where": where_class(scene, m["t_break_where"]) if m.get("t_break_where") else None,
                "where_mm": m.get("t_break_where"), "t_init": m["t_init"], "t_init_flaw": m["t_init_flaw"],
                "t_edge": m["t_edge"], "t_fail": m["t_fail"],
                "before_flaw": damage_before(series, m["t_init_flaw"]), "n_11_3": damage_points_at(m, DAMAGE_AT),
                "loop_s": m["loop_s"]})
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--runs", type=Path, default=Path("runs/edge-damage"))
    p.add_argument("--docs", type=Path, default=Path("docs"))
    p.add_argument("--reuse", action="store_true")
    p.add_argument("--variant", action="append", default=[],
                   help="NAME=key=value[;key=value]: one more variant of the paper scene")
    args = p.parse_args(argv)
    args.runs = args.runs if args.runs.is_absolute() else REPO / args.runs
    args.docs = args.docs if args.docs.is_absolute() else REPO / args.docs
    for v in args.variant:
        name, _, sets = v.partition("=")
        if not sets:
            p.error(f"--variant {v}: expected NAME=key=value[;key=value]")
        VARIANTS[name] = sets.split(";")
    try:
        probes = probe(args)
        rows = breaks(args)
    except (StudyError, RunError) as e:
        sys.exit(f"edge-damage: {e}")
    write_atomic(args.runs / "study-data.json", json.dumps({"probe": probes, "breaks": rows}, indent=1) + "\n")
    report(probes, rows, args)


# ---- the page --------------------------------------------------------------------------------

FLAW_METRICS = ("t_init_flaw", "t_edge", "t_fail")
SAMPLE = 1e-7  # the paper scenes' sampling interval


def shift(t, ref):
    if t is None or ref is None:
        return "" if t is ref else " (was never)" if ref is None else " (now never)"
    d = (t - ref) / US
    return "" if abs(d) < 1e-9 else f" ({d:+.1f})"


def first_at_or_above(rows, key):
    return next((r["t"] for r in rows if r[key] >= 1.0), None)


def probe_table(probes):
    out = []
    for name, rows in probes.items():
        peak = max(rows, key=lambda r: r["edge"])
        out.append([name, f"{peak['edge']:.4f}", us(first_at_or_above(rows, "edge")),
                    f"{max(r['interior'] for r in rows):.4f}", f"{max(r['grip'] for r in rows):.4f}",
                    us(first_at_or_above(rows, "grip"))])
    return "\n".join(table(["variant", "free edge: peak s/s0", "first >= s0 (us)", "interior: peak s/s0", "grip zone: peak s/s0",
                  "first >= s0 (us)"], out))


def break_table(rows, scene):
    mine = [r for r in rows if r["scene"] == scene]
    ref = next(r for r in mine if r["variant"] == "paper")
    out = []
    for r in mine:
        moved = [k for k in FLAW_METRICS if not same_within_sample(r[k], ref[k])]
        out.append([r["variant"], us(r["t_break"]), r["where"] or "",
                    ", ".join(f"{v * 1e3:.1f}" for v in r["where_mm"]) if r["where_mm"] else "", us(r["t_init"]),
                    *(us(r[k]) + shift(r[k], ref[k]) for k in FLAW_METRICS),
                    "yes" if not moved else "no: " + ", ".join(moved), r["before_flaw"], r["n_11_3"]])
    return "\n".join(table(["variant", "first bond (us)", "where", "at (mm)", "t_init (us)", "t_init_flaw (us)", "t_edge (us)",
                  "t_fail (us)", "flaw metrics within one sample", "damage points before the flaw starts",
                  "damage points at 11.3 us"], out))


def same_within_sample(t, ref):
    if t is None or ref is None:
        return t is ref
    return abs(t - ref) <= SAMPLE + 1e-12


def plot(probes, out):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    groups = [("time step and surface correction", ["paper", "dt 2e-8", "dt 2.5e-8", "dt 5e-8", "surface energy"], None),
              ("the time step, near s0", ["paper", "dt 2e-8", "dt 2.5e-8", "dt 5e-8"], (3.0, 7.0, 0.97, 1.005)),
              ("grip ramp and grip depth", ["paper", "ramp 0", "ramp 1 us", "ramp 2 us", "grip 1 row", "grip 2 delta"],
               None)]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    color = {name: colors[i % len(colors)] for i, name in enumerate(VARIANTS)}
    for ax, (title, names, zoom) in zip(axes, groups):
        for name in (n for n in names if n in probes):
            rows = probes[name]
            ax.plot([r["t"] / US for r in rows], [r["edge"] for r in rows], marker=".", color=color[name],
                    label=f"{name}: free edge")
        rows = probes["paper"]
        ax.plot([r["t"] / US for r in rows], [r["interior"] for r in rows], "k--", label="paper: interior")
        ax.axhline(1.0, color="red", lw=0.8)
        if zoom:
            ax.set_xlim(zoom[0], zoom[1])
            ax.set_ylim(zoom[2], zoom[3])
        ax.set_xlabel("t (us)")
        ax.set_title(title)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("largest bond stretch / s0 (bonds cannot break)")
    fig.suptitle("concrete-iso: the loading front's largest bond stretch in the free-edge layer")
    save(fig, out)


def write_csvs(probes, rows, folder):
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / "probe.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["variant", "t_s", "free_edge_peak_over_s0", "free_edge_peak_y_mm", "interior_peak_over_s0",
                    "grip_peak_over_s0"])
        for name, series in probes.items():
            for r in series:
                w.writerow([name, f"{r['t']:.6g}", f"{r['edge']:.5f}", f"{r['edge_y_mm']:.2f}", f"{r['interior']:.5f}",
                            f"{r['grip']:.5f}"])
    keys = ["scene", "variant", "t_break", "where", "t_init", *FLAW_METRICS, "before_flaw", "n_11_3", "loop_s"]
    with (folder / "breaks.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys + ["where_x_m", "where_y_m"])
        for r in rows:
            w.writerow([r[k] if r[k] is not None else "" for k in keys] + list(r["where_mm"] or ["", ""]))


def report(probes, rows, args):
    folder = args.docs / "edge-damage"
    write_csvs(probes, rows, folder)
    plot(probes, folder / "edge-stretch.png")
    variants = "\n".join(f"| {name} | {' '.join(f'`--set {s}`' for s in sets) or '(the scene as committed)'} |"
                         for name, sets in VARIANTS.items())
    scenes = "\n\n".join(f"### {Path(s).stem}\n\n" + break_table(rows, Path(s).stem) for s in BREAK_SCENES)
    text = f"""# The early damage at the free edges and grips

<!-- Generated by tools/edge_damage_study.py: do not edit by hand. -->

Generated by `python3 tools/edge_damage_study.py --threads {args.threads}` (50 runs, 17 minutes on 2 cores that were shared with other work; each run's wall time is in its `study.json`);
the runs are in `runs/edge-damage/`, the figures in [edge-damage/](edge-damage/) (`probe.csv`, `breaks.csv`).
What it means: docs/model.md section 11, "The first broken bonds".

## Variants

Each is the paper scene with these overrides:

| variant | overrides |
|---|---|
{variants}

## Probe: the loading front's stretch, with bonds that cannot break

`scenes/concrete-iso.toml` with `material.s0=1` (no bond breaks) and displacement snapshots
every {PROBE_INTERVAL / US:.2f} us to {PROBE_END / US:.0f} us. At each snapshot, the largest stretch of any bond of the
family, divided by the scene's s0 = {S0}: in the free-edge layer (points within delta of x = +-35 mm,
outside the grip zones), in an interior band clear of the flaws (8 mm <= |x| <= 14 mm) and in the grip
zones (within the grip depth + delta of y = +-20 mm). Behind the front the interior carries the plane
wave's v/c = 33 / 2318 = 0.0142 = 0.71 s0.

{probe_table(probes)}

![largest bond stretch in the free-edge layer against time](edge-damage/edge-stretch.png)

## Breaking runs

Times in us; in brackets the shift from the paper settings. *Where* classifies the first broken
bond's midpoint: *grip* within the grip depth + delta of a gripped edge, *free edge* within delta of
the other edges, *flaw* within 2 delta of a hole or crack, else *interior*. *Flaw metrics within one
sample*: t_init_flaw, t_edge and t_fail each within {SAMPLE / US:.1f} us of the paper settings' run.
*Damage points before the flaw starts*: at the last sample before t_init_flaw, so none of them
comes from a flaw.

{scenes}
"""
    write_atomic(args.docs / "edge-damage.md", text)
    print(f"edge-damage: wrote {args.docs / 'edge-damage.md'}")


if __name__ == "__main__":
    main()
