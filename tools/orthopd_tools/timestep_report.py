"""The "Time step and precision" section of docs/accuracy.md, its plots (error against loop
time, one per paper section), docs/accuracy/timestep.csv and docs/accuracy/timestep-choice.json,
from the rows of tools/orthopd_tools/timestep.py and the choices of timestep_choice.py."""

import json

from orthopd_tools import plotting
from orthopd_tools.markdown import table, write_atomic, write_csv
from orthopd_tools.plotting import plt
from matplotlib.ticker import ScalarFormatter
from orthopd_tools.timestep import DT_CRIT_LIMIT, REFERENCE_DT, REFERENCE_PRECISION, SECTIONS, is_finer
from orthopd_tools.timestep_choice import (DAMAGE_TOLERANCE, FLAW_METRICS, SAMPLE, cheapest, common_setting,
                                           damage_difference, failures, flaw_failures, largest_errors, time_difference)
from orthopd_tools.timestep_convergence import convergence_lines, why_lines
from orthopd_tools.timestep_precision import precision_lines

BLOCK = "timestep"  # the name of the section's generated block in docs/accuracy.md
COMMAND = "nice -n 19 python3 tools/study.py --part timestep"
def is_reference(row):
    return abs(row["dt_s"] - REFERENCE_DT) <= 1e-9 * REFERENCE_DT and row["precision"] == REFERENCE_PRECISION


def by_scene(rows):
    """{scene: (reference row, its rows: the reference first, then by precision and dt)}."""
    out = {}
    for _, _, names in SECTIONS:
        for s in names:
            rs = [r for r in rows if r["scene"] == s]
            ref = next((r for r in rs if is_reference(r)), None)
            if ref is not None:
                out[s] = (ref, sorted(rs, key=lambda r: (not is_reference(r), r["precision"] != "double",
                                                         r["precision"], r["dt_s"])))
    return out


def label(row):
    return f"dt = {row['dt_s']:.3g} s, {row['precision']}"


def us(t, digits=1):
    return "never" if t is None else f"{t * 1e6:.{digits}f}"


def with_diff(value, ref, digits=1):
    """A time in us and, when it differs from the reference, the difference."""
    d = time_difference(value, ref)
    if d is None:
        return f"{us(value, digits)} (ref. {us(ref, digits)})"
    return us(value, digits) if abs(d) < 0.5 * 10 ** -digits * 1e-6 else f"{us(value, digits)} ({d * 1e6:+.{digits}f})"


def damage_cell(row, ref):
    cells = []
    for t, n in sorted(ref["damage"].items()):
        count = row["damage"].get(t)
        d = damage_difference(count, n)
        cells.append(f"{count}" if row is ref or d == 0 else f"{count} ({'n/a' if d is None else f'{100 * d:+.1f} %'})")
    return " / ".join(cells)


def verdict(row, ref):
    if row is ref:
        return "reference"
    if is_finer(row["dt_s"]):
        return "finer than the reference (a check of it)"
    missed = failures(row, ref)
    return "yes" if not missed else "no: " + ", ".join(missed)


def section_table(scenes):
    header = ["scene", "dt (s)", "dt/dt_crit", "precision", "loop (s)", "x ref. loop", "first bond (us), where",
              "t_init", "t_init_flaw", "t_edge", "t_fail", "damage points", "energy ratio", "within the criteria"]
    body = []
    for scene, (ref, rows) in scenes.items():
        for r in rows:
            body.append([scene, f"{r['dt_s']:.3g}", f"{r['dt_over_dt_crit']:.2f}", r["precision"], f"{r['loop_s']:.2f}",
                         f"{r['loop_s'] / ref['loop_s']:.2f}", f"{us(r['t_break'], 2)}, {r['t_break_where'] or 'none'}",
                         with_diff(r["t_init"], ref["t_init"]), with_diff(r["t_init_flaw"], ref["t_init_flaw"]),
                         with_diff(r["t_edge"], ref["t_edge"]), with_diff(r["t_fail"], ref["t_fail"]),
                         damage_cell(r, ref), f"{r['max_energy_ratio']:.4f}", verdict(r, ref)])
    return table(header, body)


def plot_section(number, title, scenes, out):
    """Two panels: the largest flaw-metric difference (us) and the largest damage-count
    difference (%) against the loop time, a line per scene and precision (labels: dt in ns)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), dpi=90)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for colour, (scene, (ref, rows)) in zip(colours, scenes.items()):
        for precision, style in (("double", "o-"), ("mixed", "s--")):
            series = sorted((r for r in rows if r["precision"] == precision), key=lambda r: r["dt_s"])
            for ax, which, scale in ((axes[0], 0, 1e6), (axes[1], 1, 100)):
                pts = [(r["loop_s"], largest_errors(r, ref)[which] * scale, r) for r in series
                       if largest_errors(r, ref)[which] is not None]
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], style, color=colour, markersize=4,
                            label=f"{scene}, {precision}")
                    for x, y, r in pts:
                        ax.annotate(f"{r['dt_s'] * 1e9:.3g}", (x, y), textcoords="offset points", xytext=(3, 3),
                                    fontsize=6, color=colour)
    for ax, limit, ylabel in ((axes[0], SAMPLE * 1e6, "largest |difference| of t_init_flaw, t_edge, t_fail (us)"),
                              (axes[1], 100 * DAMAGE_TOLERANCE, "largest |difference| of the damage counts (%)")):
        ax.axhline(limit, color="k", linestyle=":", linewidth=0.8)
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(ScalarFormatter())
        ax.tick_params(axis="x", which="minor", labelsize=6)
        ax.set_xlabel("loop time (s)")
        ax.set_ylabel(ylabel, fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=6)
    fig.suptitle(f"section {number}, {title}: difference from dt = 1e-8 s double against loop time "
                 "(labels: dt in ns; dotted: the criterion)", fontsize=9)
    fig.tight_layout()
    plotting.save(fig, out)


def summary(scenes):
    """One row per scene: the cheapest setting, its loop time against the reference's, its
    largest errors, and the cheapest meeting the flaw metrics alone."""
    out = []
    for scene, (ref, rows) in scenes.items():
        best, flaw_only = cheapest(rows, ref), cheapest(rows, ref, flaw_failures)
        t_err, n_err = largest_errors(best, ref)
        out.append({"scene": scene, "section": ref["section"], "cheapest": best, "reference": ref,
                    "flaw_error_s": t_err, "damage_error": n_err, "flaw_only": flaw_only})
    return out


def summary_lines(rows):
    body = []
    for s in rows:
        best, ref, fo = s["cheapest"], s["reference"], s["flaw_only"]
        body.append([s["scene"], s["section"], "the reference" if best is ref else label(best),
                     f"{best['loop_s']:.2f} s / {ref['loop_s']:.2f} s ({best['loop_s'] / ref['loop_s']:.2f})",
                     f"{s['flaw_error_s'] * 1e6:.1f} us" if s["flaw_error_s"] is not None else "n/a",
                     f"{100 * s['damage_error']:.1f} %" if s["damage_error"] is not None else "n/a",
                     ("the reference" if fo is ref else label(fo)) + f" ({fo['loop_s'] / ref['loop_s']:.2f})"])
    return table(["scene", "section", "cheapest within the criteria", "its loop / the reference's",
                  "largest flaw-metric difference", "largest damage difference",
                  "cheapest within the flaw metrics alone (x ref. loop)"], body)


def common(scenes, missed=failures):
    """{precision: (dt or None, (least, largest) dt/dt_crit over the scenes or None)}: the
    largest dt that misses none of the criteria in any scene, per precision."""
    rows_by_scene = {s: rows for s, (ref, rows) in scenes.items()}
    refs = {s: ref for s, (ref, rows) in scenes.items()}
    out = {}
    for precision in sorted({r["precision"] for rows in rows_by_scene.values() for r in rows}):
        dt = common_setting(rows_by_scene, refs, precision, missed)
        ratios = [dt / r["dt_s"] * r["dt_over_dt_crit"] for r in refs.values()] if dt else []
        out[precision] = (dt, (min(ratios), max(ratios)) if ratios else None)
    return out


def fast_lines(scenes):
    """The recommended single setting, per precision: under the criteria, and under the flaw
    metrics alone."""
    out = []
    for title, missed in (("the criteria", failures), ("the flaw metrics alone", flaw_failures)):
        for precision, (dt, ratios) in common(scenes, missed).items():
            if dt is None:
                text = "none: no dt of the grid meets them in every scene"
            elif abs(dt - REFERENCE_DT) <= 1e-9 * dt and precision == REFERENCE_PRECISION:
                text = "only the reference, dt = 1e-8 s: no faster setting meets them in every scene"
            else:
                text = f"`time.dt = {dt:.4g}` ({ratios[0]:.2f} to {ratios[1]:.2f} dt_crit over the scenes)"
            out.append(f"- {precision}, {title}: {text}.")
    return out


def grid_lines(scenes):
    """The grid as the runs have it: dt, dt_crit, what 0.9 dt_crit allows."""
    refs = [ref for ref, _ in scenes.values()]
    crit = [r["dt_s"] / r["dt_over_dt_crit"] for r in refs]
    dts = sorted({r["dt_s"] for _, rows in scenes.values() for r in rows})
    top = max(dt for dt in dts if not is_finer(dt))
    ratios = [top / c for c in crit]
    precisions = sorted({r["precision"] for _, rows in scenes.values() for r in rows})
    return ["The grid: dt = 0.1 us / k, the steps that divide the sampling interval `metrics.interval`",
            "(a dt that does not is refused: the crack times are sampled on it, docs/model.md section 13),",
            f"up to {DT_CRIT_LIMIT:g} dt_crit: {', '.join(f'{dt:.3g}' for dt in dts)} s. dt_crit (paper Eq. 29, each",
            f"reference's `derived.json`) is {min(crit):.3g} to {max(crit):.3g} s over the scenes, so the largest",
            f"step is {top:.3g} s in every scene ({min(ratios):.2f} to {max(ratios):.2f} dt_crit; the next, 0.1 us, is",
            f"above {DT_CRIT_LIMIT:g} dt_crit in all of them). The run at 5e-9 s, finer than the reference, checks it: it is",
            f"never a candidate. Precisions run: {', '.join(precisions)}"
            + ("" if "mixed" in precisions else " (the mixed half is run by the same command without"
               " `--precisions double`, `--reuse` keeping these runs)") + "."]


def section_lines(rows, missing):
    """The section's Markdown lines (its own heading first)."""
    scenes = by_scene(rows)
    lines = ["## Time step and precision", "",
             f"Generated by `{COMMAND}` (this section alone: the rest of the page is kept; the runs are",
             "`runs/study/timestep-*`; `--precisions double` runs only double, `--reuse` keeps the runs there;",
             "tables: [accuracy/timestep.csv](accuracy/timestep.csv), the choices:",
             "[accuracy/timestep-choice.json](accuracy/timestep-choice.json)). Each of the paper's 16 dynamic scenes",
             "(`scenes/*.toml` but `concrete-30` and `concrete-60`, beyond the paper) at each dt of the grid and each",
             "precision (`--set numerics.precision=\"mixed\"`; double is the scene's default), against the scene's run",
             "at dt = 1e-8 s in double, the *reference* (the paper's dt). The beam of section 5.1",
             "(`scenes/quasi-static/beam-*.toml`) has no time step, one static solve per load increment: it has no",
             "dt axis and is not in this grid (its error against run time is the Beam section above).", ""]
    lines += grid_lines(scenes) + [""]
    threads = " or ".join(str(t) for t in sorted({r["threads"] for r in rows}))
    jobs = " or ".join(str(j) for j in sorted({r["jobs"] for r in rows}))
    lines += ["*Loop* is the time loop's wall time as the run measured it (`metrics.json` `loop_s`: what a user",
              "waits for once the plate is built, the build taking a small part of the process), one run on "
              f"{threads} thread{'s' if threads != '1' else ''},",
              f"{jobs} run{'s' if jobs != '1' else ''} side by side, on a machine that may be shared with other work: "
              "a run can take longer than a finer",
              "one when other work held the cores; compare within this page. *Within the criteria*",
              "(`tools/orthopd_tools/timestep_choice.py`): `t_init_flaw`, `t_edge` and `t_fail` each within one",
              "sample (0.1 us) of the reference, a metric that never happened in either run counting as equal",
              "and one that happened in one run only as a miss; and each damage count at the scene's",
              "`damage_at` times within 5 % of the reference's. The *cheapest* setting is the one of least loop",
              "time within them. *Energy ratio*: the blow-up detector's largest reading, the energy the plate",
              "holds over the energy it was given (docs/time-step.md).", ""]
    if missing:
        lines += [f"Not reported (no complete reference run at 1e-8 s in double): {', '.join(missing)}.", ""]
    lines += ["### Summary", ""] + summary_lines(summary(scenes)) + [""]
    lines += ["A single fast setting for every scene (the largest dt that meets the criteria in all",
              f"{len(scenes)} scenes, per precision):", ""] + fast_lines(scenes) + [""]
    lines += precision_lines(scenes)
    lines += ["### Which metrics converge in dt", "",
              "Over the double runs, per dt: the scenes within the metric's tolerance of the reference, out of",
              "those run, and (in brackets) the largest difference.", ""] + convergence_lines(scenes) + [""]
    lines += why_lines(scenes) + [""]
    for number, title, names in SECTIONS:
        part = {s: scenes[s] for s in names if s in scenes}
        if part:
            lines += [f"### Section {number}: {title}", "",
                      "Times in us, in brackets the difference from the reference; damage points at the scene's",
                      "`damage_at` times, in brackets the difference.", ""] + section_table(part) + [
                      "", f"![section {number}: difference against loop time](accuracy/timestep-{number}.png)", ""]
    return lines


def csv_rows(scenes):
    """timestep.csv: one row per run, its setting, loop time, metrics and differences."""
    out = []
    for scene, (ref, rows) in scenes.items():
        for r in rows:
            t_err, n_err = largest_errors(r, ref)
            row = {k: r[k] for k in ("scene", "section", "dt_s", "dt_over_dt_crit", "precision", "steps",
                                     "sample_every", "loop_s", "wall_s", "threads", "t_break", "t_break_where",
                                     "t_init", "t_init_flaw", "t_edge", "t_fail", "direction_deg", "max_energy_ratio")}
            row["damage_points_at"] = " ".join(f"{t / 1e3:g}us:{n}" for t, n in sorted(r["damage"].items()))
            for key in ("t_break", "t_init", "t_init_flaw", "t_edge", "t_fail"):
                d = time_difference(r[key], ref[key])
                row[f"diff_{key}_s"] = "one run only" if d is None else d
            row["largest_flaw_diff_s"], row["largest_damage_diff"] = t_err, n_err
            row["within_criteria"] = verdict(r, ref)
            out.append(row)
    return out


def setting_json(row, ref):
    t_err, n_err = largest_errors(row, ref)
    return {"dt_s": row["dt_s"], "dt_over_dt_crit": row["dt_over_dt_crit"], "precision": row["precision"],
            "loop_s": row["loop_s"], "loop_over_reference": row["loop_s"] / ref["loop_s"],
            "largest_flaw_diff_s": t_err, "largest_damage_diff": n_err}


def choice_json(scenes):
    """timestep-choice.json: the criteria, each scene's cheapest settings and the fast setting."""
    per_scene = {}
    for s in summary(scenes):
        ref = s["reference"]
        per_scene[s["scene"]] = {"section": s["section"], "reference_loop_s": ref["loop_s"],
                                 "cheapest": setting_json(s["cheapest"], ref),
                                 "cheapest_flaw_metrics_alone": setting_json(s["flaw_only"], ref),
                                 "misses": {label(r): failures(r, ref) for r in scenes[s["scene"]][1]
                                            if r is not ref and not is_finer(r["dt_s"])}}
    fast = {}
    for name, missed in (("criteria", failures), ("flaw_metrics_alone", flaw_failures)):
        fast[name] = {p: {"dt_s": dt, "dt_over_dt_crit": ratios} for p, (dt, ratios) in common(scenes, missed).items()}
    return {"generated_by": COMMAND, "reference": {"dt_s": REFERENCE_DT, "precision": REFERENCE_PRECISION},
            "criteria": {"flaw_metrics": list(FLAW_METRICS), "time_tolerance_s": SAMPLE,
                         "damage_tolerance": DAMAGE_TOLERANCE,
                         "missing": "a metric missing in both runs counts as equal, in one only as a miss"},
            "fast_setting": fast, "scenes": per_scene}


def write_outputs(rows, out_dir):
    """The CSV, the JSON and one plot per section into out_dir (docs/accuracy)."""
    scenes = by_scene(rows)
    write_csv(out_dir / "timestep.csv", csv_rows(scenes))
    write_atomic(out_dir / "timestep-choice.json", json.dumps(choice_json(scenes), indent=2) + "\n")
    for number, title, names in SECTIONS:
        part = {s: scenes[s] for s in names if s in scenes}
        if part:
            plot_section(number, title, part, out_dir / f"timestep-{number}.png")
