#!/usr/bin/python3
"""The section 6 concrete plate with its fibers at any angle: writes docs/fiber-angle.md and
docs/fiber-angle/ (the plot and sweep.csv).

    nice -n 10 python3 tools/fiber_sweep.py [--threads 2] [--runs runs/fiber-angle] [--reuse]
                                            [--report-only]

Runs scenes/concrete-0.toml (70 x 40 mm, 10 mm hole, two 10 mm cracks at 45 deg) with
`--set material.theta=T --set lattice.orientation="fibers"` for T = 0, 15, ..., 90 (the
square lattice turned with the fibers), scenes/concrete-iso.toml as the isotropic reference,
and the other discretisation of the fibers at 0 and 45 deg: at 0 deg "axes" (fibers on the
axis bonds (1, 0), (2, 0), (3, 0)) against "fibers-diagonal" (the lattice turned by -45 deg,
fibers on its diagonal bonds (1, 1), (2, 2)); at 45 deg "axes" (the diagonal bonds) against
"fibers" (the lattice turned by -45 deg, fibers on its axis bonds). One run at a time, each
with --threads threads, no images and no field file.

--reuse keeps a run whose folder holds a complete metrics.json made by the same command;
--report-only runs nothing and writes the page from the run folders there are.
"""

import argparse
import csv
import json
import math
import os
import sys
from pathlib import Path

from orthopd_tools.markdown import table, us, write_atomic
from orthopd_tools.paper import (ALONG_TOLERANCE_DEG, DAMAGE_AT, US, angle_between, damage_points_at,
                                 expectation)
from orthopd_tools.plates import where_class
from orthopd_tools.plotting import plt, save
from orthopd_tools.repo import REPO, display_path
from orthopd_tools.runs import RunError, orthopd_binary, read_complete_metrics, read_scene, run_recorded

BASE = "scenes/concrete-0.toml"
ISO = "scenes/concrete-iso.toml"
THETAS = [0, 15, 30, 45, 60, 75, 90]


class Run:
    """One run of the study: its folder name, scene, theta (None: isotropic) and orientation."""

    def __init__(self, name, scene, theta, orientation):
        self.name, self.scene, self.theta, self.orientation = name, scene, theta, orientation

    def sets(self):
        if self.theta is None:
            return []
        return [f"material.theta={self.theta}", f'lattice.orientation="{self.orientation}"']


SWEEP = [Run(f"theta-{t}", BASE, t, "fibers") for t in THETAS]
REFERENCE = Run("iso", ISO, None, None)
# The two discretisations of each angle: (angle, fibers on the axis bonds, on the diagonal bonds).
PAIRS = [(0, Run("theta-0-axes", BASE, 0, "axes"), Run("theta-0-fibers-diagonal", BASE, 0, "fibers-diagonal")),
         (45, SWEEP[THETAS.index(45)], Run("theta-45-axes", BASE, 45, "axes"))]
RUNS = SWEEP + [REFERENCE] + [r for _, a, d in PAIRS for r in (a, d) if r not in SWEEP]


class SweepError(Exception):
    pass


def run_all(runs, threads, reuse):
    for run in RUNS:
        cmd = [str(orthopd_binary()), "run", run.scene, "--out", str(runs / run.name), "--threads", str(threads),
               "--no-images", "--no-fields"]
        for s in run.sets():
            cmd += ["--set", s]
        run_recorded(cmd, runs / run.name, reuse, "fiber-sweep")


# ---- one run folder as a row -----------------------------------------------------------------


def fiber_family(ratio, rotation_deg, theta):
    """Half the fiber offsets (a, b) of the family within ratio dx whose bond, on the lattice
    turned by rotation_deg, lies along theta (one of each +- pair: b > 0, or b = 0 and a > 0)."""
    r = int(math.floor(ratio))
    out = []
    for b in range(0, r + 1):
        for a in range(-r, r + 1):
            if (b > 0 or a > 0) and a * a + b * b <= ratio * ratio:
                direction = math.degrees(math.atan2(b, a)) + rotation_deg
                if angle_between(direction, theta) < 1e-6:
                    out.append((a, b))
    return sorted(out, key=lambda ab: ab[0] ** 2 + ab[1] ** 2)


def read_row(folder, run):
    """The row of one run folder: its lattice and fibers (derived.json), its metrics."""
    m = read_complete_metrics(folder)
    if m is None:
        raise SweepError(f"{display_path(folder)}: no complete metrics.json (run without --report-only)")
    scene = read_scene(folder)
    row = {"name": run.name, "theta": run.theta, "metrics": m, "wall_s": wall_of(folder, m)}
    row.update(lattice_of(json.loads((folder / "derived.json").read_text()), scene, run, folder))
    row.update(results_of(m, scene))
    return row


def lattice_of(derived, scene, run, folder):
    """The lattice's turn and points, the fiber family and its constants."""
    rotation = float(derived.get("lattice_rotation_deg", 0.0))  # absent: not turned
    family = [] if run.theta is None else fiber_family(scene["lattice"]["horizon_ratio"], rotation, run.theta)
    if 2 * len(family) != derived["fiber_offsets"]:
        raise SweepError(f"{display_path(folder)}/derived.json: {derived['fiber_offsets']} fiber offsets, but "
                         f"{2 * len(family)} offsets of the family lie along theta = {run.theta} deg")
    return {"orientation": scene["lattice"].get("orientation", "axes"), "rotation": rotation,
            "points": derived["points"], "fiber_offsets": derived["fiber_offsets"], "family": family,
            "S": derived["fiber_sum_S_m4"], "c_a": derived["c_a_N_per_m6"], "c0": derived["c0_N_per_m6"]}


def results_of(m, scene):
    """The crack times, the first broken bond, the damage counts and the crack path."""
    broke = m["t_break"] is not None
    path = m["crack_path"]
    return {"t_break": m["t_break"], "where": where_class(scene, m["t_break_where"]) if broke else None,
            "where_mm": [v * 1e3 for v in m["t_break_where"]] if broke else None,
            "t_init": m["t_init"], "t_init_flaw": m["t_init_flaw"], "t_edge": m["t_edge"], "t_fail": m["t_fail"],
            "n_7_5": damage_points_at(m, 7.5 * US), "n_8_8": damage_points_at(m, 8.8 * US),
            "n_11_3": damage_points_at(m, DAMAGE_AT), "direction": path["direction_deg"],
            "off": angle_between(path["direction_deg"], expectation(scene)[1]),  # isotropic: across the load
            "alignment": path["alignment"], "path_at": path["at"], "loop_s": m["loop_s"],
            "threads": m["threads"], "revision": m["revision"]}


def wall_of(folder, metrics):
    """The run's wall time as run_recorded measured it (study.json), else the solver's."""
    record = folder / "study.json"
    if record.is_file():
        return json.loads(record.read_text())["wall_s"]
    return metrics["wall_s"]


def read_rows(runs):
    rows, missing = {}, []
    for run in RUNS:
        try:
            rows[run.name] = read_row(runs / run.name, run)
        except (SweepError, RunError, OSError) as e:
            missing.append(str(e))
    if missing:
        raise SweepError("cannot write the page:\n  " + "\n  ".join(missing))
    return rows


# ---- formatting ------------------------------------------------------------------------------


def family_text(family):
    return ", ".join(f"({a}, {b})" for a, b in family) if family else "none"


def count(n):
    return "not sampled" if n is None else str(n)


def where_text(row):
    if row["where"] is None:
        return "never"
    x, y = row["where_mm"]
    return f"{row['where']} ({x:.1f}, {y:.1f})"


def diff_time(a, b):
    """b - a in us; "never" on either side says which."""
    if a is None and b is None:
        return "both never"
    if a is None or b is None:
        return "never / " + us(b) if a is None else us(a) + " / never"
    return f"{(b - a) / US:+.2f}"


def diff_count(a, b):
    if a is None or b is None:
        return "—"
    return f"{b - a:+d}" + (f" ({(b - a) / a * 100:+.1f} %)" if a else "")


def diff_value(a, b, fmt):
    return fmt(b - a)


SWEEP_HEADER = ["theta (deg)", "lattice turned (deg)", "points", "fiber offsets", "first bond (us)", "where (mm)",
                "t_init_flaw (us)", "t_edge (us)", "t_fail (us)", "damage points at 11.3 us",
                "crack direction (deg)", "off the fibers (deg)", "alignment"]


def sweep_row(row):
    theta = "isotropic" if row["theta"] is None else f"{row['theta']:g}"
    return [theta, f"{row['rotation']:g}", row["points"], family_text(row["family"]), us(row["t_break"]),
            where_text(row), us(row["t_init_flaw"]), us(row["t_edge"]), us(row["t_fail"]), count(row["n_11_3"]),
            f"{row['direction']:.1f}", f"{row['off']:.1f}" + ("" if row["theta"] is not None else " (from +x)"),
            f"{row['alignment']:.2f}"]


def sweep_table(rows):
    return table(SWEEP_HEADER, [sweep_row(rows[r.name]) for r in SWEEP + [REFERENCE]])


# (label, row -> cell, (a, b) -> difference cell) of the side-by-side table of the two lattices.
COMPARE = [
    ("lattice.orientation", lambda r: f"`{r['orientation']}`", None),
    ("lattice turned (deg)", lambda r: f"{r['rotation']:g}", None),
    ("points", lambda r: r["points"], lambda a, b: f"{b['points'] - a['points']:+d}"),
    ("fiber offsets (half of them)", lambda r: family_text(r["family"]), None),
    ("fiber offsets (derived.json fiber_offsets)", lambda r: r["fiber_offsets"],
     lambda a, b: f"{b['fiber_offsets'] - a['fiber_offsets']:+d}"),
    ("S = sum over them of abs(xi) w V (m^4)", lambda r: f"{r['S']:.4e}",
     lambda a, b: f"{(b['S'] - a['S']) / a['S'] * 100:+.1f} %"),
    ("fiber micromodulus c_a (N/m^6)", lambda r: f"{r['c_a']:.4e}",
     lambda a, b: f"{(b['c_a'] - a['c_a']) / a['c_a'] * 100:+.1f} %"),
    ("c_a / c0", lambda r: f"{r['c_a'] / r['c0']:.4f}", None),
    ("first bond (us)", lambda r: us(r["t_break"]), lambda a, b: diff_time(a["t_break"], b["t_break"])),
    ("where (mm)", where_text, None),
    ("t_init (us)", lambda r: us(r["t_init"]), lambda a, b: diff_time(a["t_init"], b["t_init"])),
    ("t_init_flaw (us)", lambda r: us(r["t_init_flaw"]), lambda a, b: diff_time(a["t_init_flaw"], b["t_init_flaw"])),
    ("t_edge (us)", lambda r: us(r["t_edge"]), lambda a, b: diff_time(a["t_edge"], b["t_edge"])),
    ("t_fail (us)", lambda r: us(r["t_fail"]), lambda a, b: diff_time(a["t_fail"], b["t_fail"])),
    ("damage points at 7.5 us", lambda r: count(r["n_7_5"]), lambda a, b: diff_count(a["n_7_5"], b["n_7_5"])),
    ("damage points at 8.8 us", lambda r: count(r["n_8_8"]), lambda a, b: diff_count(a["n_8_8"], b["n_8_8"])),
    ("damage points at 11.3 us", lambda r: count(r["n_11_3"]), lambda a, b: diff_count(a["n_11_3"], b["n_11_3"])),
    ("crack direction (deg)", lambda r: f"{r['direction']:.1f}",
     lambda a, b: f"{b['direction'] - a['direction']:+.1f}"),
    ("off the fibers (deg)", lambda r: f"{r['off']:.1f}", lambda a, b: f"{b['off'] - a['off']:+.1f}"),
    ("alignment", lambda r: f"{r['alignment']:.2f}", lambda a, b: f"{b['alignment'] - a['alignment']:+.2f}"),
]


def compare_table(rows):
    header = ["quantity"]
    for theta, a, d in PAIRS:
        header += [f"{theta} deg, fibers on axis bonds (`{a.orientation}`)",
                   f"{theta} deg, fibers on diagonal bonds (`{d.orientation}`)", f"{theta} deg: diagonal - axis"]
    out = []
    for label, cell, diff in COMPARE:
        line = [label]
        for _, a, d in PAIRS:
            ra, rd = rows[a.name], rows[d.name]
            line += [cell(ra), cell(rd), "" if diff is None else diff(ra, rd)]
        out.append(line)
    return table(header, out)


# ---- what the numbers show -------------------------------------------------------------------


def listing(values):
    return ", ".join(f"{v:g}" for v in values)


def extreme(rows, key, pick):
    have = [r for r in rows if r[key] is not None]
    return pick(have, key=lambda r: r[key]) if have else None


def spread_sentence(rows, key, what, iso):
    lo, hi = extreme(rows, key, min), extreme(rows, key, max)
    never = [r["theta"] for r in rows if r[key] is None]
    if lo is None:
        return f"{what} never happens at any angle (isotropic plate: {us(iso[key])} us)."
    text = (f"{what} runs from {us(lo[key])} us (theta = {lo['theta']:g} deg) to {us(hi[key])} us "
            f"(theta = {hi['theta']:g} deg); the isotropic plate's is {us(iso[key])} us.")
    return text + (f" It never happens at theta = {listing(never)} deg." if never else "")


WHERE_WORDS = {"grip": "in a grip zone", "free edge": "in the free-edge layer", "flaw": "near a flaw",
               "interior": "in the interior", None: "never"}


def reading(rows):
    sweep = [rows[r.name] for r in SWEEP]
    iso = rows[REFERENCE.name]
    along = [r["theta"] for r in sweep if r["off"] <= ALONG_TOLERANCE_DEG]
    across = [r for r in sweep if r["off"] > ALONG_TOLERANCE_DEG]
    out = []
    text = (f"The crack direction lies within {ALONG_TOLERANCE_DEG:g} deg of the fibers at theta = "
            f"{listing(along)} deg" if along else f"The crack direction is more than {ALONG_TOLERANCE_DEG:g} deg "
            "off the fibers at every angle")
    if across:
        text += "; it does not at " + ", ".join(
            f"{r['theta']:g} deg (direction {r['direction']:.1f} deg, {r['off']:.1f} deg off)" for r in across)
    out.append(text + f". The isotropic plate's crack runs at {iso['direction']:.1f} deg.")
    lo, hi = extreme(sweep, "alignment", min), extreme(sweep, "alignment", max)
    out.append(f"The alignment of the broken bonds runs from {lo['alignment']:.2f} (theta = {lo['theta']:g} deg) to "
               f"{hi['alignment']:.2f} (theta = {hi['theta']:g} deg); isotropic {iso['alignment']:.2f}.")
    out.append(spread_sentence(sweep, "t_init_flaw", "The crack start at a flaw (t_init_flaw)", iso))
    out.append(spread_sentence(sweep, "t_edge", "The crack reaching an edge (t_edge)", iso))
    out.append(spread_sentence(sweep, "t_fail", "Failure (t_fail)", iso))
    lo, hi = extreme(sweep, "n_11_3", min), extreme(sweep, "n_11_3", max)
    if lo is not None:
        out.append(f"The damage points at 11.3 us run from {lo['n_11_3']} (theta = {lo['theta']:g} deg) to "
                   f"{hi['n_11_3']} (theta = {hi['theta']:g} deg); isotropic {count(iso['n_11_3'])}.")
    classes = {}
    for r in sweep:
        classes.setdefault(r["where"], []).append(r["theta"])
    out.append("The first bond breaks " + "; ".join(f"{WHERE_WORDS[where]} at theta = {listing(ts)} deg"
                                                    for where, ts in classes.items())
               + f" (isotropic: {WHERE_WORDS[iso['where']]}, at {us(iso['t_break'])} us).")
    points = [r["points"] for r in sweep]
    out.append(f"The lattices hold {min(points):,} to {max(points):,} points (the axis-aligned one at 0 deg "
               f"{rows[SWEEP[0].name]['points']:,}): only sites strictly inside the plate and outside the hole "
               "are points.")
    return out


SAME_KEYS = ["t_break", "t_break_where", "t_init", "t_init_flaw", "t_edge", "t_fail", "damage_points_at",
             "damage_points_final", "broken_bonds_final", "crack_path", "points", "bonds"]


def same_run(a, b):
    """The keys of metrics.json where two runs differ (none: the same results)."""
    return [k for k in SAME_KEYS if a["metrics"].get(k) != b["metrics"].get(k)]


def largest_time_gap(a, b):
    gaps = [(abs(b[k] - a[k]), k) for k in ("t_init_flaw", "t_edge", "t_fail") if a[k] is not None and b[k] is not None]
    return max(gaps) if gaps else None


def compare_reading(rows):
    out = []
    zero_fibers, zero_axes = rows[SWEEP[0].name], rows[PAIRS[0][1].name]
    differ = same_run(zero_axes, zero_fibers)
    out.append("At 0 deg `\"axes\"` and `\"fibers\"` are the same lattice (turned by 0 deg): "
               + ("the two runs give the same metrics.json results (times, where, damage counts, crack path)."
                  if not differ else f"their runs differ in {', '.join(differ)}."))
    for theta, a, d in PAIRS:
        ra, rd = rows[a.name], rows[d.name]
        gap = largest_time_gap(ra, rd)
        gap_text = "no flaw metric happens in both" if gap is None else \
            f"the largest gap of t_init_flaw, t_edge and t_fail is {gap[0] / US:.2f} us ({gap[1]})"
        change = (rd["c_a"] - ra["c_a"]) / ra["c_a"] * 100
        out.append(f"At {theta} deg the fibers on the diagonal bonds have {rd['fiber_offsets']} offsets against "
                   f"{ra['fiber_offsets']} on the axis bonds and c_a {change:+.1f} %; {gap_text}; the crack "
                   f"direction moves by {rd['direction'] - ra['direction']:+.1f} deg.")
    return out


# ---- the plot and the CSV --------------------------------------------------------------------


def unwrapped(direction, along):
    """The crack direction moved by 180 deg into (along - 90, along + 90]: no jump at 0 / 180."""
    d = direction
    while d > along + 90:
        d -= 180
    while d <= along - 90:
        d += 180
    return d


def lines(ax, rows, iso, others, value, color, label=None):
    """One quantity against theta: the sweep, the isotropic plate (dotted) and the other
    lattice at 0 and 45 deg (open squares)."""
    theta = [r["theta"] for r in rows]
    ax.plot(theta, [math.nan if value(r) is None else value(r) for r in rows], "o-", color=color, label=label)
    if value(iso) is not None:
        ax.axhline(value(iso), color=color, ls=":", lw=1)
    for t, r in others:
        if value(r) is not None:
            ax.plot([t], [value(r)], "s", mfc="none", color=color, ms=9)


def plot(rows, out):
    sweep = [rows[r.name] for r in SWEEP]
    iso = rows[REFERENCE.name]
    others = [(theta, rows[d.name]) for theta, _, d in PAIRS]  # the diagonal-bond runs
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.4))
    ax = axes[0][0]
    for color, key, label in zip(colors, ["t_break", "t_init_flaw", "t_edge", "t_fail"],
                                 ["first bond", "t_init_flaw", "t_edge", "t_fail"]):
        lines(ax, sweep, iso, others, lambda r, k=key: None if r[k] is None else r[k] / US, color, label)
        for r in sweep:
            if r[key] is None:
                ax.annotate(f"{label}: never", (r["theta"], ax.get_ylim()[1]), ha="center", va="top", fontsize=8,
                            color=color)
    ax.set_ylabel("time (us)")
    ax.set_title("crack times")
    ax.legend(fontsize=8, loc="lower left")
    ax = axes[0][1]
    lines(ax, sweep, iso, others, lambda r: unwrapped(r["direction"], r["theta"] or 0.0), colors[0], "crack direction")
    ax.plot([0, 90], [0, 90], "k--", lw=0.8, label="the fibers")
    ax.set_ylabel("crack direction (deg from +x, within 90 of theta)")
    ax.set_title("crack direction")
    ax.legend(fontsize=8, loc="upper left")
    ax = axes[1][0]
    lines(ax, sweep, iso, others, lambda r: r["alignment"], colors[1])
    ax.set_ylabel("alignment of the broken bonds")
    ax.set_ylim(0, 1)
    ax.set_title("alignment (1: all broken bonds parallel)")
    ax = axes[1][1]
    lines(ax, sweep, iso, others, lambda r: r["n_11_3"], colors[2])
    ax.set_ylabel("damage points at 11.3 us")
    ax.set_title("damage points (phi > 0.5) at 11.3 us")
    for ax in axes.flat:
        ax.set_xlabel("fiber angle theta (deg from +x)")
        ax.set_xticks(THETAS)
    fig.suptitle("concrete plate (section 6), fibers on the axis bonds of the lattice turned with them;\n"
                 "dotted: the isotropic plate; open squares: fibers on the diagonal bonds (0 and 45 deg)")
    fig.tight_layout()
    save(fig, out)


CSV_KEYS = ["name", "theta", "orientation", "rotation", "points", "fiber_offsets", "S", "c_a", "c0", "t_break", "where",
            "t_init", "t_init_flaw", "t_edge", "t_fail", "n_7_5", "n_8_8", "n_11_3", "direction", "off", "alignment",
            "path_at", "loop_s", "wall_s", "threads"]


def write_csv(rows, path):
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(path.name + ".part")
    with part.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_KEYS + ["where_x_mm", "where_y_mm", "family"])
        for r in rows.values():
            w.writerow(["" if r[k] is None else r[k] for k in CSV_KEYS] + list(r["where_mm"] or ["", ""])
                       + [family_text(r["family"])])
    part.replace(path)


# ---- the page --------------------------------------------------------------------------------


def command_line(rows):
    threads = sorted({r["threads"] for r in rows.values()})
    return "python3 tools/fiber_sweep.py" + (f" --threads {threads[0]}" if len(threads) == 1 else "")


def page(rows, runs):
    revisions = sorted({r["revision"] for r in rows.values()})
    wall = sum(r["wall_s"] for r in rows.values())
    loops = [r["loop_s"] for r in rows.values()]
    threads = sorted({r["threads"] for r in rows.values()})
    sets = "`--set material.theta=T --set lattice.orientation=\"fibers\"`"
    return f"""# Fibers at any angle: the section 6 plate from 0 to 90 deg

<!-- Generated by tools/fiber_sweep.py: do not edit by hand. -->

Generated by `{command_line(rows)}`: {len(rows)} runs one at a time on {'/'.join(map(str, threads))} threads,
{wall:.0f} s of wall time in all (time loop {min(loops):.1f} to {max(loops):.1f} s a run, on a machine of
{os.cpu_count()} cores; each run's wall time is in its `study.json`), revision
{', '.join(f'`{r}`' for r in revisions)}. The runs are in `{display_path(runs)}/` (not committed), the plot and
`sweep.csv` (every number below, and more) in [fiber-angle/](fiber-angle/).

The plate is `{BASE}` (70 x 40 mm, a 10 mm hole, two 10 mm cracks at 45 deg, the section 6
loading) with {sets} for each theta: the square lattice turned with the fibers, by theta less
the nearest multiple of 90 deg, so that the fibers run along its axis bonds at every angle
(at 0 and 90 deg the lattice is the axis-aligned one). The reference row is
`{ISO}`, the same plate isotropic. The paper has 0 and 45 deg and the isotropic plate only
([results.md](results.md));
`scenes/concrete-30.toml` and `scenes/concrete-60.toml` are the 30 and 60 deg rows as scenes.

## The sweep

Times in us ([model.md](model.md) section 13): the first broken bond and where it lies (grip,
free edge, flaw or interior, and its midpoint), the crack start at a flaw, the crack reaching
an edge, failure. Crack direction and alignment: `crack_path` of metrics.json, at t_fail or at
the end of the run; *off the fibers* is the angle between the crack direction and theta (for
the isotropic plate, from +x: perpendicular to the load). *Fiber offsets*: the lattice offsets
(a, b) along the fibers, one of each pair (a, b), (-a, -b).

{chr(10).join(sweep_table(rows))}

![crack times, direction, alignment and damage points against the fiber angle](fiber-angle/metrics.png)

### What the numbers show

{chr(10).join('- ' + s for s in reading(rows))}

## Two discretisations of one angle: 0 and 45 deg

{chr(10).join(pairs_text(rows))}

{chr(10).join(compare_table(rows))}

{chr(10).join('- ' + s for s in compare_reading(rows))}
"""


def pairs_text(rows):
    """The paragraph before the side-by-side table, with each lattice's turn from its run."""
    turn = {r.name: rows[r.name]["rotation"] for _, a, d in PAIRS for r in (a, d)}
    (t0, a0, d0), (t45, a45, d45) = PAIRS
    return f"""A fiber angle that a lattice bond lies along can be discretised two ways: with the fibers on the
lattice's axis bonds (1, 0), (2, 0), (3, 0) or on its diagonal bonds (1, 1), (2, 2). At {t0} deg
`"{a0.orientation}"` (the lattice turned by {turn[a0.name]:g} deg) has them on its axis bonds and `"{d0.orientation}"`
(turned by {turn[d0.name]:g} deg) on its diagonal bonds; at {t45} deg `"{a45.orientation}"` (turned by {turn[a45.name]:g} deg,
the sweep's {t45} deg row) has them on its axis bonds and `"{d45.orientation}"` (turned by {turn[d45.name]:g} deg: the
lattice of `scenes/concrete-45.toml`) on its diagonal bonds. The two families differ in count,
length and partial volume; the fiber micromodulus c_a = 2 E1 (E1 - E2) / ((E1 - E2/9) S) is
normalised with each family's own sum S, so that both give the lattice the same fiber stiffness
along theta ([model.md](model.md) sections 4 and 5). What differs is how the fiber bonds sample
the plate and break, the lattice error of the matrix part, which depends on how the lattice lies
against the fibers (the table of section 5), and the outline of the plate and the hole: the
difference of the two runs measures the discretisation of the fibers, not the physics of the
plate. Values from each run's `derived.json` and `metrics.json`; differences are the
diagonal-bond run minus the axis-bond run (times in us).""".splitlines()


def report(rows, runs, docs):
    folder = docs / "fiber-angle"
    write_csv(rows, folder / "sweep.csv")
    plot(rows, folder / "metrics.png")
    write_atomic(docs / "fiber-angle.md", page(rows, runs))
    print(f"fiber-sweep: wrote {display_path(docs / 'fiber-angle.md')}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", type=int, default=2, help="OpenMP threads of each run (default: 2)")
    p.add_argument("--runs", type=Path, default=Path("runs/fiber-angle"))
    p.add_argument("--docs", type=Path, default=Path("docs"))
    p.add_argument("--reuse", action="store_true", help="keep the runs made by the same command")
    p.add_argument("--report-only", action="store_true", help="run nothing: the page from the run folders")
    args = p.parse_args(argv)
    runs = args.runs if args.runs.is_absolute() else REPO / args.runs
    docs = args.docs if args.docs.is_absolute() else REPO / args.docs
    try:
        if not args.report_only:
            run_all(runs, args.threads, args.reuse)
        rows = read_rows(runs)
    except (SweepError, RunError) as e:
        print(f"fiber-sweep: {e}", file=sys.stderr)
        return 1
    report(rows, runs, docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
