"""The plots of OrthoPD's runs and of the studies, with Debian's python3-matplotlib, drawn
without a display and saved whole (a palette PNG for line plots)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

from orthopd_tools import paper, runs  # noqa: E402
from orthopd_tools.paper import US  # noqa: E402

FIG20_PANELS = [
    ("(a) isotropic", ["concrete-iso", "concrete-iso-m10", "concrete-iso-m20", "concrete-iso-m30"]),
    ("(b) 0 deg fibers", ["concrete-0", "concrete-0-m10", "concrete-0-m20", "concrete-0-m30"]),
    ("(c) 45 deg fibers", ["concrete-45", "concrete-45-m10", "concrete-45-m20", "concrete-45-m30"]),
]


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


# ---- runs ---------------------------------------------------------------------------------

def plot_damage_points(ax, run_folders, paper_markers=True):
    """Damage points (phi > 0.5) against time, one curve per run (paper Fig. 20)."""
    for run in run_folders:
        s, m = runs.read_series(run), runs.read_metrics(run)
        line, = ax.plot([t / US for t in s["t"]], s["damage_points"], label=runs.run_label(run, m))
        name = m.get("scene") if m else None
        if paper_markers and name in paper.DAMAGE_AT_11_3:
            ax.plot([11.3], [paper.DAMAGE_AT_11_3[name]], "x", color=line.get_color(), markersize=8)
        if m and m.get("t_fail") is not None:
            ax.axvline(m["t_fail"] / US, color=line.get_color(), linestyle=":", linewidth=0.8)
    ax.set_xlabel("t (us)")
    ax.set_ylabel("damage points (phi > 0.5)")
    ax.grid(True, alpha=0.3)


def plot_grip_force(ax, run_folders):
    """Reaction force of the +axis grip against time, one curve per run."""
    for run in run_folders:
        s, m = runs.read_series(run), runs.read_metrics(run)
        ax.plot([t / US for t in s["t"]], [f / 1e3 for f in s["grip_force"]], label=runs.run_label(run, m))
    ax.set_xlabel("t (us)")
    ax.set_ylabel("grip force (kN)")
    ax.grid(True, alpha=0.3)


def plot_fig20(runs_dir, out):
    """The paper's Fig. 20 from OrthoPD's runs: damage points of the section 6 plates,
    homogeneous and Weibull m = 10, 20, 30, one panel per material. Runs missing from
    runs_dir are left out of their panel (and returned)."""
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


def plot_snapshot(ax, run, time):
    """Damage of the fields.h5 snapshot nearest to `time` (s), points at their reference
    positions. Returns the snapshot's time."""
    snap = runs.read_snapshot(run, time)
    xy, dx = snap["xy"], snap["dx"]
    size = (72 * dx / (xy[:, 0].max() - xy[:, 0].min() + dx) * ax.figure.get_figwidth()) ** 2
    sc = ax.scatter(xy[:, 0] * 1e3, xy[:, 1] * 1e3, c=snap["phi"], s=max(size, 0.1), marker="s", cmap="inferno_r",
                    vmin=0, vmax=1, linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{snap['scene']}  t = {snap['t'] / US:.2f} us" + ("" if snap["complete"] else " (run incomplete)"))
    ax.figure.colorbar(sc, ax=ax, label="damage", shrink=0.8)
    return snap["t"]


# ---- the beam (paper Fig. 7) and the studies ----------------------------------------------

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
    ax.plot([paper.beam_deflection_eq30(f, L, H, thickness, E, nu) * 1e3 for f in fs], [f / 1e3 for f in fs], "k--",
            label="Eq. 30 (Timoshenko)")
    ax.set_xlabel("free-end deflection (mm)")
    ax.set_ylabel("load (kN)")
    ax.grid(True, alpha=0.3)
    ax.legend()


def plot_beam_runs(ax, run_folders):
    """Fig. 7 from quasi-static run folders: each run's curve, and Eq. 30 once for the beam of
    the first (the runs of one figure share their beam)."""
    first = None
    for run in run_folders:
        cols, scene = runs.read_load_deflection(run)
        beam = (scene["plate"]["width"], scene["plate"]["height"], scene["plate"]["thickness"],
                scene["material"]["E"])
        if first is not None and beam != first:
            raise runs.RunError(f"{run}: a different beam from {run_folders[0]}: plot them apart")
        label = runs.run_label(run, runs.read_metrics(run)) + f" (dx = {scene['lattice']['dx'] * 1e3:g} mm)"
        L, H, h, E = beam
        plot_beam_load_deflection(ax, cols["load_N"], cols["deflection_m"], label, L=L, H=H, thickness=h, E=E,
                                  eq30=first is None)
        first = beam
    ax.set_title(f"cantilever {first[0]:g} m x {first[1]:g} m, free-end midpoint")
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
