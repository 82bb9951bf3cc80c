#!/usr/bin/python3
"""Plots of OrthoPD runs, read from the run folders' own files (series.csv, metrics.json,
fields.h5), with Debian's python3-matplotlib (and python3-h5py for fields.h5).

    tools/plot_runs.py damage RUN [RUN ...] --out damage.png     damage points against time (paper Fig. 20)
    tools/plot_runs.py force RUN [RUN ...] --out force.png       grip reaction force against time
    tools/plot_runs.py fig20 RUNS_DIR --out fig20.png            Fig. 20 (a, b, c) from RUNS_DIR/concrete-*
    tools/plot_runs.py snapshot RUN --time 11.3e-6 --out s.png   damage of one fields.h5 snapshot
    tools/plot_runs.py beam RUN [RUN ...] --out fig7.png         load against free-end deflection
                                                                 beside Eq. 30 (paper Fig. 7)

A RUN is a run folder (runs/concrete-iso). A run that did not complete (metrics.json
"complete": false, or no metrics.json) is plotted and labelled "(partial)".

A RUN of `beam` is the run folder of a quasi-static scene (scenes/quasi-static/), read from
its load_deflection.csv; Eq. 30 is drawn for the beam of its scene.toml.

Plots fed by other tools: plot_error_vs_wall_time(ax, points, ...) (tools/study.py).
"""

import argparse
import csv
import json
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

US = 1e-6

# The paper's damage-point counts at 11.3 us (sec. 6.4, Fig. 20), drawn as markers beside
# OrthoPD's curves. They are the paper's reported values, the same as tools/make_results.py.
PAPER_DAMAGE_AT_11_3 = {
    "concrete-iso": 1330, "concrete-iso-m10": 3800, "concrete-iso-m20": 1920,
    "concrete-iso-m30": 1740, "concrete-0": 84, "concrete-45": 168,
}

FIG20_PANELS = [
    ("(a) isotropic", ["concrete-iso", "concrete-iso-m10", "concrete-iso-m20", "concrete-iso-m30"]),
    ("(b) 0 deg fibers", ["concrete-0", "concrete-0-m10", "concrete-0-m20", "concrete-0-m30"]),
    ("(c) 45 deg fibers", ["concrete-45", "concrete-45-m10", "concrete-45-m20", "concrete-45-m30"]),
]


class RunError(Exception):
    pass


# ---- reading a run ------------------------------------------------------------------------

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


def read_load_deflection(run):
    """load_deflection.csv of a quasi-static run folder as a dict of columns (floats), and its
    scene.toml (the beam's geometry and material)."""
    cols = read_columns(Path(run) / "load_deflection.csv", f"is {run} the run folder of a quasi-static scene?",
                        "no converged increment")
    return cols, tomllib.loads((Path(run) / "scene.toml").read_text())


def run_label(run, metrics):
    name = metrics.get("scene", Path(run).name) if metrics else Path(run).name
    return name if metrics and metrics.get("complete") else f"{name} (partial)"


# ---- plots of runs ------------------------------------------------------------------------

def plot_damage_points(ax, runs, paper_markers=True):
    """Damage points (phi > 0.5) against time, one curve per run (paper Fig. 20)."""
    for run in runs:
        s, m = read_series(run), read_metrics(run)
        line, = ax.plot([t / US for t in s["t"]], s["damage_points"], label=run_label(run, m))
        name = m.get("scene") if m else None
        if paper_markers and name in PAPER_DAMAGE_AT_11_3:
            ax.plot([11.3], [PAPER_DAMAGE_AT_11_3[name]], "x", color=line.get_color(), markersize=8)
        if m and m.get("t_fail") is not None:
            ax.axvline(m["t_fail"] / US, color=line.get_color(), linestyle=":", linewidth=0.8)
    ax.set_xlabel("t (us)")
    ax.set_ylabel("damage points (phi > 0.5)")
    ax.grid(True, alpha=0.3)


def plot_grip_force(ax, runs):
    """Reaction force of the +axis grip against time, one curve per run."""
    for run in runs:
        s, m = read_series(run), read_metrics(run)
        ax.plot([t / US for t in s["t"]], [f / 1e3 for f in s["grip_force"]], label=run_label(run, m))
    ax.set_xlabel("t (us)")
    ax.set_ylabel("grip force (kN)")
    ax.grid(True, alpha=0.3)


def plot_fig20(runs_dir, out):
    """The paper's Fig. 20 from OrthoPD's runs: damage points of the section 6 plates,
    homogeneous and Weibull m = 10, 20, 30, one panel per material. Runs missing from
    runs_dir are left out of their panel (and said so)."""
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True, dpi=80)
    missing = []
    for ax, (title, names) in zip(axes, FIG20_PANELS):
        present = [Path(runs_dir) / n for n in names if (Path(runs_dir) / n / "series.csv").is_file()]
        missing += [n for n in names if Path(runs_dir) / n not in present]
        plot_damage_points(ax, present)
        ax.set_title(title)
        if present:
            ax.legend(fontsize=7, loc="upper left")
    axes[0].text(0.99, 0.02, "x: paper at 11.3 us\ndotted: OrthoPD t_fail", transform=axes[0].transAxes,
                 ha="right", va="bottom", fontsize=7)
    fig.tight_layout()
    save(fig, out)
    return missing


# ---- fields.h5 ----------------------------------------------------------------------------

def plot_snapshot(ax, run, time):
    """Damage of the fields.h5 snapshot nearest to `time` (s), points at their reference
    positions. Returns the snapshot's time."""
    import h5py  # Debian's python3-h5py; only this plot needs it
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
        xy, phi = f["points/xy"][:], f[group]["damage"][:]
        dx = float(f["points"].attrs["dx"])
        complete = int(f.attrs["complete"])
        scene = f.attrs["scene"]
    size = (72 * dx / (xy[:, 0].max() - xy[:, 0].min() + dx) * ax.figure.get_figwidth()) ** 2
    sc = ax.scatter(xy[:, 0] * 1e3, xy[:, 1] * 1e3, c=phi, s=max(size, 0.1), marker="s", cmap="inferno_r",
                    vmin=0, vmax=1, linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{scene}  t = {times[k] / US:.2f} us" + ("" if complete else " (run incomplete)"))
    ax.figure.colorbar(sc, ax=ax, label="damage", shrink=0.8)
    return float(times[k])


# ---- hooks for data that other work produces ---------------------------------------------

def beam_deflection_eq30(F, L, H, thickness, E, nu=1.0 / 3.0, kappa=2.0 / 3.0):
    """Deflection (m, downward positive) of the free end of a cantilever under an end load F
    (N): paper Eq. 30, u = F (L^3 / (3 E I) + L / (kappa G A)), I = h H^3 / 12, A = h H,
    G = E / (2 (1 + nu)), kappa = 2/3 as in docs/model.md section 14."""
    inertia = thickness * H ** 3 / 12.0
    area = thickness * H
    shear = E / (2.0 * (1.0 + nu))
    return F * (L ** 3 / (3.0 * E * inertia) + L / (kappa * shear * area))


def plot_beam_load_deflection(ax, loads, deflections, label, L=1.2, H=0.3, thickness=1.0, E=19e9,
                              nu=1.0 / 3.0, eq30=True):
    """Load against free-end deflection of a beam run (paper Fig. 7), beside Eq. 30 for the
    same beam (defaults: the paper's section 5.1 beam). loads in N, deflections in m
    (downward positive), both measured by the beam solver: this function draws, it does
    not compute them."""
    if len(loads) != len(deflections) or not loads:
        raise ValueError("plot_beam_load_deflection: loads and deflections must be equal, non-empty lists")
    ax.plot([d * 1e3 for d in deflections], [f / 1e3 for f in loads], "o-", label=label)
    if not eq30:
        return
    top = max(loads)
    fs = [top * k / 50 for k in range(51)]
    ax.plot([beam_deflection_eq30(f, L, H, thickness, E, nu) * 1e3 for f in fs], [f / 1e3 for f in fs], "k--",
            label="Eq. 30 (Timoshenko)")
    ax.set_xlabel("free-end deflection (mm)")
    ax.set_ylabel("load (kN)")
    ax.grid(True, alpha=0.3)
    ax.legend()


def plot_error_vs_wall_time(ax, points, label=None, marker="o", color=None):
    """Error against wall time, one series joined in the order given: points is a list of
    dicts with 'label' (written beside its marker), 'wall_s' and 'error' (a relative error,
    > 0), as a convergence study measures them; label names the series in the legend."""
    if not points:
        raise ValueError("plot_error_vs_wall_time: no points")
    for p in points:
        if not (p["wall_s"] > 0 and p["error"] > 0):
            raise ValueError(f"plot_error_vs_wall_time: {p['label']}: wall_s and error must be > 0 (log axes)")
    ax.loglog([p["wall_s"] for p in points], [p["error"] for p in points], "-", marker=marker, color=color,
              label=label)
    for p in points:
        ax.annotate(p["label"], (p["wall_s"], p["error"]), textcoords="offset points", xytext=(3, 3), fontsize=7,
                    color=color)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("relative error")
    ax.grid(True, which="both", alpha=0.3)


def plot_beam_runs(ax, runs):
    """Fig. 7 from quasi-static run folders: each run's curve, and Eq. 30 once for the beam of
    the first (the runs of one figure share their beam)."""
    first = None
    for run in runs:
        cols, scene = read_load_deflection(run)
        beam = (scene["plate"]["width"], scene["plate"]["height"], scene["plate"]["thickness"],
                scene["material"]["E"])
        if first is not None and beam != first:
            raise RunError(f"{run}: a different beam from {runs[0]}: plot them apart")
        label = run_label(run, read_metrics(run)) + f" (dx = {scene['lattice']['dx'] * 1e3:g} mm)"
        L, H, h, E = beam
        plot_beam_load_deflection(ax, cols["load_N"], cols["deflection_m"], label, L=L, H=H, thickness=h, E=E,
                                  eq30=first is None)
        first = beam
    ax.set_title(f"cantilever {first[0]:g} m x {first[1]:g} m, free-end midpoint")
    ax.legend()


# ---- command line -------------------------------------------------------------------------

def save(fig, out):
    """Writes the figure under a temporary name and renames it: never a half-written file."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")
    kind = out.suffix.lstrip(".").lower() or "png"
    fig.savefig(part, format=kind, dpi=fig.dpi)
    plt.close(fig)
    if kind == "png":
        # Line plots need few colours: a palette PNG is a third of the size.
        from PIL import Image
        Image.open(part).convert("RGB").quantize(colors=128, dither=Image.Dither.NONE).save(part, format="PNG",
                                                                                           optimize=True)
    part.replace(out)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    for name in ("damage", "force"):
        q = sub.add_parser(name)
        q.add_argument("runs", nargs="+", help="run folders")
        q.add_argument("--out", required=True, help="output image (.png, .svg, .pdf)")
        q.add_argument("--title", default="")
    q = sub.add_parser("fig20")
    q.add_argument("runs_dir", help="folder holding concrete-*/ run folders")
    q.add_argument("--out", required=True)
    q = sub.add_parser("beam")
    q.add_argument("runs", nargs="+", help="run folders of quasi-static scenes")
    q.add_argument("--out", required=True)
    q = sub.add_parser("snapshot")
    q.add_argument("run")
    q.add_argument("--time", type=float, required=True, help="s; the nearest snapshot is drawn")
    q.add_argument("--out", required=True)
    a = p.parse_args(argv)

    try:
        if a.command in ("damage", "force"):
            fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
            (plot_damage_points if a.command == "damage" else plot_grip_force)(ax, a.runs)
            ax.legend(fontsize=8)
            if a.title:
                ax.set_title(a.title)
            fig.tight_layout()
            save(fig, a.out)
        elif a.command == "fig20":
            missing = plot_fig20(a.runs_dir, a.out)
            if missing:
                print(f"plot_runs: fig20: no runs for {', '.join(missing)} in {a.runs_dir}", file=sys.stderr)
        elif a.command == "beam":
            fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=100)
            plot_beam_runs(ax, a.runs)
            fig.tight_layout()
            save(fig, a.out)
        else:
            fig, ax = plt.subplots(figsize=(7, 4.2), dpi=100)
            plot_snapshot(ax, a.run, a.time)
            fig.tight_layout()
            save(fig, a.out)
    except (RunError, OSError, KeyError, ValueError) as e:
        print(f"plot_runs: {e}", file=sys.stderr)
        return 1
    print(f"plot_runs: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
