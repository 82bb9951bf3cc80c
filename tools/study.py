#!/usr/bin/python3
"""Error against run time: refinement series run by build/orthopd, tables and plots of the
error against wall time, and docs/accuracy.md from them.

    nice -n 19 python3 tools/study.py [--part all|beam|solvers|concrete|surface|timestep] [--threads 1]
                                      [--runs runs/study] [--reuse] [--report-only]
                                      [--surface-dx 10,6,4,3,2] [--precisions double,mixed] [--jobs 2]

  beam      scenes/quasi-static/beam-{classical,improved}.toml at dx in {10, 6, 4, 3, 2} mm
            and horizon ratios {2, 3, 4}: free-end deflection at 10 kN (one increment: the
            beam is linear) against Eq. 30
  solvers   beam-improved, ratio 3, dx in {10, 6, 4} mm, with both quasi-static solvers
  concrete  scenes/concrete-iso.toml at dx near {0.5, 0.4, 0.3, 0.25, 0.2, 0.15} mm (the
            nearest dx that tiles the 70 mm x 40 mm plate): t_init, t_fail and the damage
            points x dx (a crack length) at 11.3 us against the finest run
  surface   the surface correction (docs/model.md section 17, material.surface_correction =
            "energy"): the beam series again with it, at --surface-dx (default the beam's dx;
            the rows without it are the beam series'), and scenes/concrete-{iso,0,45}.toml and
            scenes/plate-crack-0.toml with and without it: where and when the first bond
            breaks, the crack times, the damage points at the scene's damage_at times
  timestep  the paper's 16 dynamic scenes at every dt that divides the 0.1 us sampling interval
            from 5e-9 s up to 0.9 dt_crit, in each precision of --precisions (default double and
            mixed, `--set numerics.precision="mixed"`): each metric against the scene's run at
            dt = 1e-8 s in double, against the loop time; the cheapest setting per scene within
            the criteria (tools/orthopd_tools/timestep_choice.py) and one fast setting for all;
            --jobs runs side by side (default 2, each on --threads threads). With --part
            timestep only the page's "Time step and precision" block is rewritten; the other
            parts rewrite the page around that block, kept as it is when its runs are not there
            (docs/accuracy/timestep.csv, timestep-choice.json, timestep-*.png). A solver that
            refuses numerics.precision stops the part before it runs: --precisions double

Every run is a run folder under --runs with its own files and a study.json (the command,
the measured wall time of the whole process). --reuse keeps a run whose folder holds a
complete metrics.json and a study.json of the same command; --report-only runs nothing and
writes the report from the folders there. Writes docs/accuracy.md, docs/accuracy/*.csv and
docs/accuracy/*.png (and the Fig. 7 plot and the two curves' CSVs from runs/beam-classical,
runs/beam-improved when those full runs, `orthopd run scenes/quasi-static/beam-*.toml`, exist);
the page's Stability section is the stability matrix's, from docs/stability.json
(tools/make_stability.py). Wall times are of one process on --threads threads on a machine
that may be shared: compare them within one study.
"""

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

from orthopd_tools import paper, plotting, timestep, timestep_report
from orthopd_tools.markdown import block, find_block, splice_block, write_atomic, write_csv
from orthopd_tools.plates import where_class
from orthopd_tools.plotting import plt
from orthopd_tools.repo import REPO
from orthopd_tools.runs import RunError, read_scene
from orthopd_tools.stability import accuracy_section

BEAM_DX_MM = [10, 6, 4, 3, 2]
BEAM_RATIOS = [2, 3, 4]
BEAM_MODELS = ["classical", "improved"]
BEAM_LOAD = 1e4
SOLVER_DX_MM = [10, 6, 4]
SOLVERS = ["conjugate-gradient", "dynamic-relaxation"]
CONCRETE_DX_MM = [0.5, 0.4, 0.3, 0.25, 0.2, 0.15]
CONCRETE_DAMAGE_T = 11.3e-6
BUDGETS = [0.2, 0.1, 0.05, 0.02, 0.01, 0.005]
SURFACE_SET = 'material.surface_correction="energy"'
SURFACE_SCENES = ["concrete-iso", "concrete-0", "concrete-45", "plate-crack-0"]
SURFACE_CORRECTIONS = ["none", "energy"]  # "none": the scene as it is (the option's default)
STABILITY = REPO / "docs" / "stability.json"  # the stability matrix (tools/make_stability.py)


class StudyError(Exception):
    pass


def concrete_dx(requested_mm):
    """The dx nearest the requested one that tiles the 70 mm x 40 mm plate: 10 mm / k (10 mm
    is the largest common divisor of 70 and 40), and the time step that keeps the scene's
    dt/dx (1e-8 s at 0.2 mm) or below it while dividing the 0.1 us sampling interval."""
    k = round(10.0 / requested_mm)
    dx_mm = 10.0 / k
    steps = math.ceil(2.0 / dx_mm - 1e-9)  # 0.1 us / (1e-8 s * dx / 0.2 mm), rounded up
    return dx_mm * 1e-3, 1e-7 / steps


def run(orthopd, scene, out, sets, threads, reuse):
    cmd = [str(orthopd), "run", str(scene), "--out", str(out), "--threads", str(threads), "--no-images",
           "--no-fields"]
    for s in sets:
        cmd += ["--set", s]
    record = Path(out) / "study.json"
    metrics = Path(out) / "metrics.json"
    if reuse and record.is_file() and metrics.is_file():
        old = json.loads(record.read_text())
        if old.get("command") == cmd[1:] and json.loads(metrics.read_text()).get("complete"):
            return old["wall_s"]
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if r.returncode != 0:
        raise StudyError(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
    write_atomic(record, json.dumps({"command": cmd[1:], "wall_s": wall, "threads": threads}, indent=2) + "\n")
    print(f"study: {out}: {wall:.2f} s", flush=True)
    return wall


def read_run(out):
    out = Path(out)
    record = json.loads((out / "study.json").read_text())
    metrics = json.loads((out / "metrics.json").read_text())
    scene = read_scene(out)
    derived = json.loads((out / "derived.json").read_text())
    if not metrics.get("complete"):
        raise StudyError(f"{out}: the run is partial")
    return record, metrics, scene, derived


# ---- the series ----------------------------------------------------------------------------

def beam_sets(ratio, dx_mm):
    return [f"lattice.dx={dx_mm * 1e-3!r}", f"lattice.horizon_ratio={float(ratio)!r}",
            f"quasi_static.load_step={BEAM_LOAD!r}", f"quasi_static.load_max={BEAM_LOAD!r}"]


def beam_runs(orthopd, runs, threads, reuse, dry, dx_list=BEAM_DX_MM, prefix="beam", extra_sets=(),
              skip_missing=False):
    """The beam series: each model, horizon ratio and dx of dx_list, into runs/<prefix>-...,
    with extra_sets added to every run. Reporting only (dry) with skip_missing, a run that is
    not there is left out."""
    rows = []
    for model in BEAM_MODELS:
        for ratio in BEAM_RATIOS:
            for dx_mm in dx_list:
                out = runs / f"{prefix}-{model}-r{ratio}-dx{dx_mm:g}mm"
                if not dry:
                    run(orthopd, REPO / "scenes" / "quasi-static" / f"beam-{model}.toml", out,
                        beam_sets(ratio, dx_mm) + list(extra_sets), threads, reuse)
                elif skip_missing and not (out / "study.json").is_file():
                    continue
                rows.append(beam_row(out, model, ratio, dx_mm))
    return rows


def beam_row(out, model, ratio, dx_mm, solver=None):
    record, metrics, scene, derived = read_run(out)
    plate = scene["plate"]
    dx = scene["lattice"]["dx"]
    # Eq. 30 over the free span: from the face of the clamped layer (delta from the end)
    # to the loaded column's centre, a diagnostic of how much of the error is the clamp.
    span = plate["width"] - scene["lattice"]["horizon_ratio"] * dx - dx / 2
    free = paper.beam_deflection_eq30(metrics["load_N"], span, plate["height"], plate["thickness"],
                                      scene["material"]["E"])
    return {"model": model, "ratio": ratio, "dx_mm": dx_mm, "solver": solver or metrics["solver"],
            "points": metrics["points"], "deflection_m": metrics["deflection_m"], "eq30_m": metrics["eq30_m"],
            "error": metrics["relative_error"], "error_free_span": (metrics["deflection_m"] - free) / free,
            "force_evaluations": metrics["force_evaluations"], "wall_s": record["wall_s"],
            "threads": record["threads"]}


def solver_runs(orthopd, runs, threads, reuse, dry):
    rows = []
    for solver in SOLVERS:
        for dx_mm in SOLVER_DX_MM:
            out = runs / f"solver-{solver}-dx{dx_mm}mm"
            sets = [f"lattice.dx={dx_mm * 1e-3!r}", f"quasi_static.load_step={BEAM_LOAD!r}",
                    f"quasi_static.load_max={BEAM_LOAD!r}", f"quasi_static.solver={solver}"]
            if not dry:
                run(orthopd, REPO / "scenes" / "quasi-static" / "beam-improved.toml", out, sets, threads, reuse)
            rows.append(beam_row(out, "improved", 3, dx_mm, solver))
    return rows


def concrete_runs(orthopd, runs, threads, reuse, dry):
    rows = []
    for requested in CONCRETE_DX_MM:
        dx, dt = concrete_dx(requested)
        out = runs / f"concrete-iso-dx{requested}mm"
        sets = [f"lattice.dx={dx!r}", f"time.dt={dt!r}"]
        if not dry:
            run(orthopd, REPO / "scenes" / "concrete-iso.toml", out, sets, threads, reuse)
        record, metrics, scene, derived = read_run(out)
        at = [d for d in metrics["damage_points_at"] if abs(d["t"] - CONCRETE_DAMAGE_T) < 0.5 * metrics["dt"]]
        if not at:
            raise StudyError(f"{out}: no damage count at {CONCRETE_DAMAGE_T} s in metrics.json")
        count = at[0]["damage_points"]
        rows.append({"requested_mm": requested, "dx_mm": dx * 1e3, "dt_s": dt, "points": metrics["points"],
                     "steps": metrics["steps"], "t_init": metrics["t_init"], "t_fail": metrics["t_fail"],
                     "damage_points": count, "damage_length_mm": count * dx * 1e3,
                     "wall_s": record["wall_s"], "threads": record["threads"]})
    finest = min(rows, key=lambda r: r["dx_mm"])
    for r in rows:
        for key, ref in (("t_init", finest["t_init"]), ("t_fail", finest["t_fail"]),
                         ("damage_length_mm", finest["damage_length_mm"])):
            r["error_" + key] = (None if r[key] is None or ref is None or r is finest
                                 else abs(r[key] - ref) / ref)
    return rows


def surface_beam_runs(orthopd, runs, threads, reuse, dry, dx_list):
    """The beam series with the surface correction, at the dx of dx_list. Reporting only
    (dry), a dx whose runs are not there is left out: the page says which dx it has."""
    rows = beam_runs(orthopd, runs, threads, reuse, dry, dx_list, "surface-beam", [SURFACE_SET], skip_missing=True)
    if not rows:
        raise StudyError(f"{runs}: no surface-corrected beam runs")
    return rows


def surface_crack_runs(orthopd, runs, threads, reuse, dry):
    rows = []
    for name in SURFACE_SCENES:
        for correction in SURFACE_CORRECTIONS:
            out = runs / f"surface-{name}-{correction}"
            if not dry:
                run(orthopd, REPO / "scenes" / f"{name}.toml", out,
                    [] if correction == "none" else [SURFACE_SET], threads, reuse)
            rows.append(crack_row(out, name, correction))
    return rows


def crack_row(out, name, correction):
    record, metrics, scene, derived = read_run(out)
    if scene["material"].get("surface_correction", "none") != correction:
        raise StudyError(f"{out}: the run's surface_correction is not {correction!r}")
    where = metrics.get("t_break_where")
    return {"scene": name, "correction": correction, "points": metrics["points"], "steps": metrics["steps"],
            "t_break": metrics["t_break"], "where_x_mm": None if where is None else where[0] * 1e3,
            "where_y_mm": None if where is None else where[1] * 1e3,
            "where": None if where is None else where_class(scene, where),
            "t_init": metrics["t_init"], "t_init_flaw": metrics.get("t_init_flaw"),
            "t_edge": metrics.get("t_edge"), "t_fail": metrics["t_fail"],
            "damage_at": " / ".join(f"{d['damage_points']} at {d['t'] * 1e6:g} us" for d in metrics["damage_points_at"]),
            "loop_s": metrics["loop_s"], "wall_s": record["wall_s"], "threads": record["threads"]}


# ---- output --------------------------------------------------------------------------------

def finish(fig, ax, ylabel, title, out):
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    plotting.save(fig, out)


def plot_beam(rows, out):
    fig, ax = plt.subplots(figsize=(7.2, 4.8), dpi=100)
    markers = {2: "s", 3: "o", 4: "^"}
    colours = {"classical": "tab:red", "improved": "tab:blue"}
    for model in BEAM_MODELS:
        for ratio in BEAM_RATIOS:
            series = [{"label": f"{r['dx_mm']:g}", "wall_s": r["wall_s"], "error": abs(r["error"])}
                      for r in rows if r["model"] == model and r["ratio"] == ratio]
            if series:
                plotting.plot_error_vs_wall_time(ax, series, label=f"{model}, delta = {ratio} dx",
                                                 marker=markers[ratio], color=colours[model])
    finish(fig, ax, "|relative error| of the deflection at 10 kN vs Eq. 30",
           "beam: error against wall time (labels: dx in mm)", out)


def plot_concrete(rows, out):
    fig, ax = plt.subplots(figsize=(7.2, 4.8), dpi=100)
    for key, label, marker in (("t_init", "t_init", "o"), ("t_fail", "t_fail", "s"),
                               ("damage_length_mm", "damage points x dx at 11.3 us", "^")):
        pts = [{"label": f"{r['dx_mm']:.3g}", "wall_s": r["wall_s"], "error": r["error_" + key]}
               for r in rows if r["error_" + key]]
        if pts:
            plotting.plot_error_vs_wall_time(ax, pts, label=label, marker=marker)
    finish(fig, ax, "relative difference from the finest run",
           "concrete-iso: error against wall time (labels: dx in mm)", out)


def fmt_pct(v):
    return "n/a" if v is None else f"{100 * v:+.2f} %"


def fmt_abs_pct(v):
    return "(reference)" if v is None else f"{100 * v:.2f} %"


def fmt_t(v):
    return "never" if v is None else f"{v * 1e6:.1f} us"


def cheapest(rows, error_of, budget):
    ok = [r for r in rows if error_of(r) is not None and abs(error_of(r)) <= budget]
    return min(ok, key=lambda r: r["wall_s"]) if ok else None


def advice(beam, concrete):
    """What to pick for an error budget, from the measured series (numbers from the rows)."""
    out = ["## What to pick", ""]
    if beam:
        best = {m: min((r for r in beam if r["model"] == m), key=lambda r: abs(r["error"])) for m in BEAM_MODELS}
        cl = [abs(r["error"]) for r in beam if r["model"] == "classical"]
        paper = {m: next(r for r in beam if r["model"] == m and r["ratio"] == 3 and r["dx_mm"] == 2) for m in BEAM_MODELS}
        pairs = [(r, next(c for c in beam if c["model"] == "classical" and c["ratio"] == r["ratio"]
                          and c["dx_mm"] == r["dx_mm"])) for r in beam if r["model"] == "improved"]
        closer = [(i, c) for i, c in pairs if abs(i["error"]) < abs(c["error"])]
        worse = ", ".join(f"dx = {i['dx_mm']:g} mm at delta = {i['ratio']} dx" for i, c in pairs if (i, c) not in closer)
        limits = []
        for ratio in BEAM_RATIOS:
            sr = sorted([r for r in beam if r["model"] == "improved" and r["ratio"] == ratio], key=lambda r: -r["dx_mm"])
            a, b = sr[-2], sr[-1]
            limits.append(abs(b["error"] - (a["error"] - b["error"]) / (a["dx_mm"] - b["dx_mm"]) * b["dx_mm"]))
        out += ["- **Beam (elastic, against Eq. 30).** Use the improved model: it is closer to Eq. 30 than",
                f"  the classical one in {len(closer)} of the {len(pairs)} (dx, ratio) pairs of the series"
                + (f" (not at {worse})." if worse else "."),
                "  The classical model stays between",
                f"  {100 * min(cl):.1f} % and {100 * max(cl):.1f} % whatever dx, an error of its bulk micromodulus on the",
                "  lattice that refining does not remove. The improved model's error falls slowly with dx",
                "  and faster with the horizon ratio: its best in the series is "
                f"{fmt_pct(best['improved']['error'])} (dx = {best['improved']['dx_mm']:g} mm, delta = {best['improved']['ratio']} dx,",
                f"  {best['improved']['wall_s']:.1f} s); the paper's setting (dx = 2 mm, delta = 3 dx) gives "
                f"{fmt_pct(paper['improved']['error'])} in {paper['improved']['wall_s']:.1f} s",
                f"  (classical {fmt_pct(paper['classical']['error'])}). For a budget of 5 % the table above gives the",
                f"  cheapest run; below about {100 * min(limits):.0f} % nothing in this series is enough (the *dx -> 0* column is",
                "  the floor at each ratio): a larger delta/dx than 4 would be the next thing to measure.",
                "- **Solver.** Keep the default conjugate gradients: the same criterion in about a tenth",
                "  of the force evaluations of dynamic relaxation (table above).", ""]
    if concrete:
        tf = max(r["error_t_fail"] for r in concrete if r["error_t_fail"] is not None)
        finest = min(concrete, key=lambda r: r["dx_mm"])
        spread = {}
        for key in ("t_init", "t_fail", "damage_length_mm"):
            vals = [r[key] for r in concrete if r[key] is not None]
            spread[key] = (min(vals), max(vals))
        out += ["- **concrete-iso (dynamic fracture).** The metrics do not converge monotonically over",
                f"  dx = {concrete[0]['dx_mm']:g} to {finest['dx_mm']:.3g} mm at delta = 3.015 dx: t_init lies between "
                f"{spread['t_init'][0] * 1e6:.1f} and {spread['t_init'][1] * 1e6:.1f} us,",
                f"  t_fail between {spread['t_fail'][0] * 1e6:.1f} and {spread['t_fail'][1] * 1e6:.1f} us, damage points x dx between "
                f"{spread['damage_length_mm'][0]:.0f} and {spread['damage_length_mm'][1]:.0f} mm,",
                "  and the finest run is not a converged reference. Read the differences as the",
                "  resolution uncertainty of each metric, not as an error that a finer dx would remove at",
                f"  a known rate: t_fail is the robust metric (within {100 * tf:.0f} % of the finest run over the series), t_init",
                "  (which counts the first damage anywhere, the grips included) is not. The paper's",
                "  dx = 0.2 mm costs a fraction of the finest run's time; going finer in this series",
                "  did not make the metrics settle.", ""]
    return out


def surface_section(beam, surface_beam, cracks, dx_list):
    """docs/accuracy.md's part on the surface correction (docs/model.md section 17), from the
    corrected runs and the beam series' rows at the same model, ratio and dx."""
    lines = ["## Surface correction (docs/model.md section 17)", ""]
    if surface_beam:
        pairs = []
        for r in surface_beam:
            base = next((b for b in beam if (b["model"], b["ratio"], b["dx_mm"]) == (r["model"], r["ratio"], r["dx_mm"])), None)
            if base is not None:
                pairs.append((base, r))
        dxs = sorted({r["dx_mm"] for r in surface_beam}, reverse=True)
        missing = [d for d in dx_list if d not in dxs]
        lines += ["The beam series above again with `--set material.surface_correction=\"energy\"`",
                  f"(dx = {', '.join(f'{d:g}' for d in dxs)} mm"
                  + (f"; {', '.join(f'{d:g}' for d in missing)} mm not run here: `--surface-dx`)" if missing else ")")
                  + ", the same 10 kN increment and criterion; *none* is the beam series' row",
                  "(the scene as it is). Error against Eq. 30 with L = 1.2 m:", "",
                  "| model | delta/dx | dx (mm) | none | energy | energy - none | closer to Eq. 30 | force evaluations | wall (s) |",
                  "|---|---:|---:|---:|---:|---:|---|---:|---:|"]
        for base, r in pairs:
            closer = "energy" if abs(r["error"]) < abs(base["error"]) else "none"
            lines.append(f"| {r['model']} | {r['ratio']} | {r['dx_mm']:g} | {fmt_pct(base['error'])} | {fmt_pct(r['error'])} | "
                         f"{100 * (r['error'] - base['error']):+.2f} points | {closer} | {r['force_evaluations']} | {r['wall_s']:.2f} |")
        lines += ["", "Table: [accuracy/surface-beam.csv](accuracy/surface-beam.csv).", ""]
        for model in BEAM_MODELS:
            mp = [(b, r) for b, r in pairs if r["model"] == model]
            if not mp:
                continue
            n = sum(abs(r["error"]) < abs(b["error"]) for b, r in mp)
            shift = [r["error"] - b["error"] for b, r in mp]
            lines.append(f"- {model}: the correction moves the error by {100 * min(shift):+.2f} to {100 * max(shift):+.2f} points "
                         f"and brings it closer to Eq. 30 in {n} of {len(mp)} (dx, ratio) pairs.")
        shorter = sum(r["deflection_m"] < b["deflection_m"] for b, r in pairs)
        lines += ["", "The correction stiffens the bonds of the points within delta of the top and bottom",
                  f"faces, where the bending stress is largest: the deflection is shorter with it in {shorter} of",
                  f"the {len(pairs)} rows. A model too soft without it (error > 0) comes closer to Eq. 30, one",
                  "already too stiff (error < 0) moves away from it. It stays off by default.", ""]
    if cracks:
        lines += ["Crack times, `orthopd run scenes/<scene>.toml` with and without",
                  "`--set material.surface_correction=\"energy\"` (*none*: the scene as it is). t_break",
                  "is the first broken bond's time and *at* its first point, classed as grip, free edge,",
                  "flaw (within 2 delta of a hole or a crack) or interior; times in us, sampled every",
                  "0.1 us except t_break (per step); *loop* is the time stepping's wall time (s) on",
                  f"{' or '.join(sorted({str(r['threads']) for r in cracks}))} thread"
                  f"{'' if {r['threads'] for r in cracks} == {1} else 's'}, on a machine that may be shared.", "",
                  "| scene | correction | t_break | at (mm) | t_init | t_init_flaw | t_edge | t_fail | damage points | loop (s) |",
                  "|---|---|---:|---|---:|---:|---:|---:|---|---:|"]
        for r in cracks:
            at = "n/a" if r["where"] is None else f"({r['where_x_mm']:.2f}, {r['where_y_mm']:.2f}), {r['where']}"
            ts = [fmt_us(r[k], 2 if k == "t_break" else 1) for k in ("t_break", "t_init", "t_init_flaw", "t_edge", "t_fail")]
            lines.append(f"| {r['scene']} | {r['correction']} | {ts[0]} | {at} | {' | '.join(ts[1:])} | "
                         f"{r['damage_at']} | {r['loop_s']:.2f} |")
        lines += ["", "Table: [accuracy/surface-cracks.csv](accuracy/surface-cracks.csv).", ""]
        for name in SURFACE_SCENES:
            by = {r["correction"]: r for r in cracks if r["scene"] == name}
            if len(by) == 2:
                a, b = by["none"], by["energy"]
                lines.append(f"- {name}: first break {fmt_us(a['t_break'], 2)} us ({a['where'] or 'none'}) -> "
                             f"{fmt_us(b['t_break'], 2)} us ({b['where'] or 'none'}); t_init {fmt_us(a['t_init'], 1)} -> "
                             f"{fmt_us(b['t_init'], 1)} us, t_fail {fmt_us(a['t_fail'], 1)} -> {fmt_us(b['t_fail'], 1)} us; "
                             f"loop {b['loop_s'] / a['loop_s']:.2f} x.")
        lines.append("")
    return lines


def fmt_us(v, digits):
    return "never" if v is None else f"{v * 1e6:.{digits}f}"


def report(beam, solvers, concrete, surface_beam, cracks, threads, docs, fig7, beam_dx, timestep_text):
    lines = ["# Accuracy against run time", "",
             "Generated by `nice -n 19 python3 tools/study.py` (every number below is read from the",
             "runs' own files; the series, the tables and the plots are remade by that command). Wall",
             f"times are of the whole `orthopd run` process on {threads} thread{'s' if threads != '1' else ''}, measured by the",
             "study on a machine that may be shared with other work: compare them within this page.", ""]
    if beam:
        lines += ["## Beam (paper section 5.1)", "",
                  "`scenes/quasi-static/beam-classical.toml` and `beam-improved.toml` at the paper's",
                  "geometry (1.2 m x 0.3 m, E = 19 GPa, unit thickness, left end clamped over delta),",
                  "one 10 kN increment (the beam is linear: the 1 kN increments of Fig. 7 give the",
                  "same ratio to Eq. 30 at every load), solved to |r| <= 1e-6 F. *Error* is the",
                  "deflection of the free end's midpoint against Eq. 30 with L = 1.2 m, as the paper",
                  "compares; *free span* is the same against Eq. 30 with L = 1.2 m - delta - dx/2,",
                  "from the face of the clamped layer to the loaded column: the other end of what the",
                  "clamp standing inside the 1.2 m can do to the comparison.", "",
                  "| model | delta/dx | dx (mm) | points | deflection (mm) | error | free span | force evaluations | wall (s) |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in beam:
            lines.append(f"| {r['model']} | {r['ratio']} | {r['dx_mm']:g} | {r['points']} | "
                         f"{r['deflection_m'] * 1e3:.5f} | {fmt_pct(r['error'])} | {fmt_pct(r['error_free_span'])} | "
                         f"{r['force_evaluations']} | {r['wall_s']:.2f} |")
        lines += ["", f"Eq. 30 at 10 kN: {beam[0]['eq30_m'] * 1e3:.5f} mm. Table: [accuracy/beam.csv](accuracy/beam.csv).",
                  "", "![beam error against wall time](accuracy/beam-error-vs-time.png)", ""]
        if fig7:
            lines += ["Fig. 7 (both models at the paper's dx = 2 mm, delta = 3 dx, 1 kN increments to 10 kN),",
                      "`python3 tools/plot_runs.py beam runs/beam-classical runs/beam-improved --out "
                      "docs/accuracy/fig7-beam.png` from `orthopd run scenes/quasi-static/beam-*.toml`:", "",
                      "![load against deflection](accuracy/fig7-beam.png)", "",
                      "The curves as the runs wrote them: [accuracy/beam-classical-load-deflection.csv]"
                      "(accuracy/beam-classical-load-deflection.csv), [accuracy/beam-improved-load-deflection.csv]"
                      "(accuracy/beam-improved-load-deflection.csv) (load, deflection, Eq. 30, relative error,",
                      "residual, force evaluations and wall time per increment).", ""]
        lines += ["What the error is made of: at each horizon ratio, the error over the dx of the series",
                  "(coarse to fine) and the same against the free span:", "",
                  "| model | delta/dx | error, dx 10 -> 2 mm | free span, dx 10 -> 2 mm | dx -> 0 | share of delta at 2 mm |",
                  "|---|---:|---|---|---:|---:|"]
        shares = []
        for model in BEAM_MODELS:
            for ratio in BEAM_RATIOS:
                sr = sorted([r for r in beam if r["model"] == model and r["ratio"] == ratio], key=lambda r: -r["dx_mm"])
                # Linear in dx through the two finest runs: what is left at dx -> 0 (delta -> 0
                # at this ratio) is the bulk's; the rest is what scales with delta (clamp, surfaces).
                a, b = sr[-2], sr[-1]
                limit = b["error"] - (a["error"] - b["error"]) / (a["dx_mm"] - b["dx_mm"]) * b["dx_mm"]
                share = b["error"] - limit
                shares.append(abs(share) / abs(b["error"]))
                lines.append(f"| {model} | {ratio} | " + " -> ".join(fmt_pct(r["error"]) for r in sr) + " | " +
                             " -> ".join(fmt_pct(r["error_free_span"]) for r in sr) +
                             f" | {fmt_pct(limit)} | {fmt_pct(share)} |")
        # Eq. 30's own shear factor: kappa = 2/3 against Cowper's 10 (1 + nu) / (12 + 11 nu).
        nu = 1.0 / 3.0
        cowper = 10 * (1 + nu) / (12 + 11 * nu)
        e30 = paper.beam_deflection_eq30(BEAM_LOAD, 1.2, 0.3, 1.0, 19e9)
        bend = BEAM_LOAD * 1.2 ** 3 / (3 * 19e9 * 0.3 ** 3 / 12)
        shear = e30 - bend
        kappa_effect = (bend + shear * (2.0 / 3.0) / cowper - e30) / e30
        lines += ["",
                  "*dx -> 0* is the error extrapolated linearly in dx (assumed) through the runs at 3 and 2 mm: at a",
                  "fixed delta/dx the horizon shrinks with dx, and what is left is the error of the bulk",
                  "(the lattice sum of the micromodulus at that ratio, which only a larger delta/dx",
                  "changes). *Share of delta* is the rest of the error at dx = 2 mm: everything that",
                  "scales with delta, the clamped layer inside the 1.2 m and the softer points within",
                  f"delta of the free top and bottom surfaces together. It is at most {100 * max(shares):.0f} % of the error",
                  "at dx = 2 mm in every row, so the surface points do not dominate the error, and the",
                  "surface correction (the energy method, docs/model.md section 17) stays off. The free-span",
                  "column moves the other way with dx than the error: measured from the clamp's face, L",
                  "over-corrects (the beam does not start exactly there), so the paper's L = 1.2 m is kept.",
                  f"Eq. 30 itself takes kappa = 2/3; with Cowper's {cowper:.3f} for this nu its deflection would",
                  f"be {fmt_pct(kappa_effect)} (the shear part is {100 * shear / e30:.1f} % of it), part of what the improved",
                  "model's error is.", "",
                  "Cheapest run of the series within an error budget (|error| against Eq. 30):", "",
                  "| budget | classical | improved |", "|---:|---|---|"]
        for b in BUDGETS:
            cells = []
            for model in BEAM_MODELS:
                c = cheapest([r for r in beam if r["model"] == model], lambda r: r["error"], b)
                cells.append("none in the series" if c is None else
                             f"dx = {c['dx_mm']:g} mm, delta = {c['ratio']} dx ({c['wall_s']:.2f} s, {fmt_pct(c['error'])})")
            lines.append(f"| {100 * b:g} % | {cells[0]} | {cells[1]} |")
        lines.append("")
    if solvers:
        lines += ["### Quasi-static solvers", "",
                  "beam-improved, delta = 3 dx, 10 kN, both solvers to the same criterion |r| <= 1e-6 F:", "",
                  "| solver | dx (mm) | points | deflection (mm) | force evaluations | wall (s) |",
                  "|---|---:|---:|---:|---:|---:|"]
        for r in solvers:
            lines.append(f"| {r['solver']} | {r['dx_mm']:g} | {r['points']} | {r['deflection_m'] * 1e3:.6f} | "
                         f"{r['force_evaluations']} | {r['wall_s']:.2f} |")
        lines += ["", "Table: [accuracy/solvers.csv](accuracy/solvers.csv).", ""]
    if concrete:
        finest = min(concrete, key=lambda r: r["dx_mm"])
        lines += ["## concrete-iso (paper section 6)", "",
                  "`scenes/concrete-iso.toml` at the dx nearest each of 0.5, 0.4, 0.3, 0.25, 0.2, 0.15 mm",
                  "that tiles the 70 mm x 40 mm plate (10 mm / k: 0.3 and 0.15 mm do not, 0.30303 and",
                  "0.14925 mm are run instead), with the scene's dt/dx or just below it so that dt",
                  "divides the 0.1 us sampling interval. The difference is against the finest run",
                  f"(dx = {finest['dx_mm']:.5g} mm). Damage points are counted per point and a crack band",
                  "is a fixed number of points wide at a fixed delta/dx (its width scales with delta), so",
                  "the count grows as 1/dx for the same cracks: it is compared as count x dx, a length",
                  "proportional to the length of the cracks. Times are sampled every 0.1 us: a",
                  "difference below one sample is 0. The run at 0.2 mm is the scene as it is",
                  "(its metrics are the regression tier's golden values).", ""
                  "| dx (mm) | points | dt (s) | steps | t_init | t_fail | damage points at 11.3 us | x dx (mm) | t_init diff | t_fail diff | damage diff | wall (s) |",
                  "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in concrete:
            lines.append(f"| {r['dx_mm']:.5g} | {r['points']} | {r['dt_s']:.4g} | {r['steps']} | {fmt_t(r['t_init'])} | "
                         f"{fmt_t(r['t_fail'])} | {r['damage_points']} | {r['damage_length_mm']:.1f} | "
                         f"{fmt_abs_pct(r['error_t_init'])} | {fmt_abs_pct(r['error_t_fail'])} | "
                         f"{fmt_abs_pct(r['error_damage_length_mm'])} | {r['wall_s']:.2f} |")
        lines += ["", "Table: [accuracy/concrete-iso.csv](accuracy/concrete-iso.csv). Zero differences are left off the",
                  "log plot.", "", "![concrete-iso error against wall time](accuracy/concrete-iso-error-vs-time.png)", "",
                  "Cheapest run within a budget of the difference from the finest run (the finest run",
                  "itself is the reference and is not offered):", "",
                  "| budget | t_init | t_fail | damage points x dx |", "|---:|---|---|---|"]
        others = [r for r in concrete if r is not finest]
        for b in BUDGETS:
            cells = []
            for key in ("t_init", "t_fail", "damage_length_mm"):
                c = cheapest(others, lambda r, k=key: r["error_" + k], b)
                cells.append("none in the series" if c is None else f"dx = {c['dx_mm']:.3g} mm ({c['wall_s']:.1f} s)")
            lines.append(f"| {100 * b:g} % | {' | '.join(cells)} |")
        lines.append("")
    lines += advice(beam, concrete)
    if surface_beam or cracks:
        lines += surface_section(beam, surface_beam, cracks, beam_dx)
    if timestep_text:
        lines += timestep_text.split("\n") + [""]
    lines += accuracy_section(json.loads(STABILITY.read_text())).split("\n")
    write_atomic(docs / "accuracy.md", "\n".join(lines))


def dx_list(text):
    """--surface-dx: comma-separated dx in mm, each one of the beam series'."""
    try:
        values = [int(v) if float(v).is_integer() else float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--surface-dx {text!r}: expected dx in mm separated by commas")
    bad = [v for v in values if v not in BEAM_DX_MM]
    if bad:
        raise argparse.ArgumentTypeError(f"--surface-dx {text!r}: {bad} not among the beam series' dx {BEAM_DX_MM} mm")
    return values


def precision_list(text):
    """--precisions: comma-separated, each of timestep.PRECISIONS, double among them (the reference's)."""
    values = [v.strip() for v in text.split(",") if v.strip()]
    bad = [v for v in values if v not in timestep.PRECISIONS]
    if bad or "double" not in values:
        raise argparse.ArgumentTypeError(f"--precisions {text!r}: expected a comma-separated list of "
                                         f"{timestep.PRECISIONS} holding double (the reference's)")
    return values


def timestep_text(a, runs, docs, dry):
    """The time-step block of the page as text, after running the grid unless dry, and its
    CSV, JSON and plots; None when no reference run is there."""
    if not dry:
        timestep.check_precisions(a.orthopd, a.precisions)
        timestep.run_grid(a.orthopd, runs, timestep.SCENES, a.precisions, a.threads, a.jobs, a.reuse)
    rows, missing = timestep.read_rows(runs, timestep.SCENES)
    if not rows:
        return None
    timestep_report.write_outputs(rows, docs / "accuracy")
    return "\n".join(block(timestep_report.BLOCK, timestep_report.section_lines(rows, missing)))


def write_timestep_block(page, text):
    """--part timestep: the page with its time-step block rewritten and nothing else."""
    if text is None:
        raise StudyError("timestep: no complete reference runs (dt = 1e-8 s, double) under --runs")
    write_atomic(page, splice_block(page.read_text(), timestep_report.BLOCK, text, "## Stability"))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--part", choices=["all", "beam", "solvers", "concrete", "surface", "timestep"], default="all")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--runs", default=str(REPO / "runs" / "study"))
    p.add_argument("--orthopd", default=str(REPO / "build" / "orthopd"))
    p.add_argument("--docs", default=str(REPO / "docs"))
    p.add_argument("--reuse", action="store_true", help="keep complete runs of the same command")
    p.add_argument("--report-only", action="store_true", help="run nothing; report from --runs")
    p.add_argument("--surface-dx", type=dx_list, default=BEAM_DX_MM,
                   help="the beam's dx (mm, comma-separated) the surface part runs; default all of the beam series'")
    p.add_argument("--precisions", type=precision_list, default=list(timestep.PRECISIONS),
                   help="the timestep part's precisions (comma-separated; default double,mixed)")
    p.add_argument("--jobs", type=int, default=2, help="the timestep part's runs side by side (default 2)")
    a = p.parse_args(argv)
    runs, docs = Path(a.runs), Path(a.docs)
    dry = a.report_only
    if not dry and not Path(a.orthopd).is_file():
        print(f"study: {a.orthopd}: missing (bash tools/build.sh)", file=sys.stderr)
        return 1
    if a.jobs < 1 or a.threads < 1:
        print(f"study: --jobs {a.jobs}, --threads {a.threads}: each must be at least 1", file=sys.stderr)
        return 1
    parts = ["beam", "solvers", "concrete", "surface", "timestep"] if a.part == "all" else [a.part]
    page = docs / "accuracy.md"

    def series(name, fn):
        if name in parts and not dry:
            return fn(a.orthopd, runs, a.threads, a.reuse, False)
        try:  # a part not run this time is reported from its folders when they are complete
            return fn(a.orthopd, runs, a.threads, a.reuse, True)
        except (StudyError, OSError):
            print(f"study: {name}: no complete runs in {runs}, left out of the report", file=sys.stderr)
            return []

    try:
        if a.part == "timestep" and page.is_file():
            write_timestep_block(page, timestep_text(a, runs, docs, dry))
            print(f"study: wrote the time-step section of {page}")
            return 0
        ts = timestep_text(a, runs, docs, dry or "timestep" not in parts)
        if ts is None and page.is_file():  # its runs are not here: the page keeps the section it has
            ts = find_block(page.read_text(), timestep_report.BLOCK)
        beam = series("beam", beam_runs)
        solvers = series("solvers", solver_runs)
        concrete = series("concrete", concrete_runs)
        cracks = series("surface", surface_crack_runs)
        surface_beam = series("surface", lambda *args: surface_beam_runs(*args, a.surface_dx))
        out = docs / "accuracy"
        if beam:
            write_csv(out / "beam.csv", beam)
            plot_beam(beam, out / "beam-error-vs-time.png")
        if solvers:
            write_csv(out / "solvers.csv", solvers)
        if concrete:
            write_csv(out / "concrete-iso.csv", concrete)
            plot_concrete(concrete, out / "concrete-iso-error-vs-time.png")
        if surface_beam:
            write_csv(out / "surface-beam.csv", surface_beam)
        if cracks:
            write_csv(out / "surface-cracks.csv", cracks)
        fig7_runs = [REPO / "runs" / "beam-classical", REPO / "runs" / "beam-improved"]
        fig7 = all((r / "metrics.json").is_file() and json.loads((r / "metrics.json").read_text()).get("complete")
                   for r in fig7_runs)
        kept = [out / "fig7-beam.png"] + [out / f"{r.name}-load-deflection.csv" for r in fig7_runs]
        if not fig7 and all(f.is_file() for f in kept):
            print("study: Fig. 7: no full beam runs in runs/; the page keeps the plot and curves in docs/accuracy",
                  file=sys.stderr)
        elif fig7:
            fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=100)
            plotting.plot_beam_runs(ax, fig7_runs)
            fig.tight_layout()
            plotting.save(fig, out / "fig7-beam.png")
            for r in fig7_runs:  # the curves beside the plot, as the runs wrote them
                write_atomic(out / f"{r.name}-load-deflection.csv", (r / "load_deflection.csv").read_text())
        threads = sorted({r["threads"] for r in beam + solvers + concrete})
        report(beam, solvers, concrete, surface_beam, cracks, " or ".join(map(str, threads)), docs,
               fig7 or all(f.is_file() for f in kept), BEAM_DX_MM, ts)
    except (StudyError, RunError, OSError, KeyError, ValueError) as e:
        print(f"study: {e}", file=sys.stderr)
        return 1
    print(f"study: wrote {docs / 'accuracy.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
