#!/usr/bin/python3
"""The Weibull scenes as ensembles: `orthopd ensemble` for each of the nine Weibull paper
scenes, one run of each homogeneous scene as the m = infinity reference, and
docs/ensembles.md, docs/ensembles/summary.csv and docs/ensembles/metrics-vs-m.png from them.

    nice -n 19 python3 tools/ensembles.py [--seeds 32] [--scale-seeds N] [--readings mean,scale]
                                          [--jobs 2] [--threads 1] [--runs runs/ensembles]
                                          [--report-only]

Two readings of the paper's critical stretch s0 (docs/model.md section 7): "mean", the scenes
as they are (OrthoPD's: the mean critical stretch is s0), and "scale", s0 as the Weibull scale
(each of the scene's critical stretches times Gamma(1 + 1/m) by --set, so that the mean is
s0 Gamma(1 + 1/m)). Each ensemble goes to runs/ensembles/<scene>/ (mean reading),
runs/ensembles/scale/<scene>/ (scale reading; --scale-seeds seeds, default --seeds) and
runs/ensembles/reference/<scene>/ for the homogeneous runs, the m = infinity reference of both. `orthopd ensemble` keeps the seeds an earlier call finished with the same
scene and revision, so the command is rerunnable: a stopped study continues, and a larger
--seeds adds seeds. --jobs ensembles run side by side, each on --threads threads (the default,
two on one thread each, is docs/ensembles.md's measured choice for two cores); the wall time of
each is measured and printed. --report-only runs nothing and writes the page from the folders.
"""

import argparse
import concurrent.futures
import csv
import io
import json
import math
import re
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from orthopd_tools import paper, plotting
from orthopd_tools.markdown import table, write_atomic
from orthopd_tools.paper import US
from orthopd_tools.plotting import plt
from orthopd_tools.repo import REPO, display_path, repo_path
from orthopd_tools.runs import orthopd_binary, read_complete_metrics, read_scene

GROUPS = [("iso", "isotropic"), ("0", "0 deg fibers"), ("45", "45 deg fibers")]
MS = [10, 20, 30]
# The metrics plotted and judged: (summary key, label, unit scale, unit, paper key).
METRICS = [("t_init_flaw", "t_init_flaw", US, "us", "start"),
           ("t_fail", "t_fail", US, "us", "fail"),
           ("damage_points_at_11.3us", "damage points at 11.3 us", 1.0, "", "n_11_3")]
COMMAND = "nice -n 19 python3 tools/ensembles.py"
# The readings of the paper's s0 (docs/model.md section 7): name, title, what it means.
READINGS = {"mean": "mean reading: s0 is the mean critical stretch (the scenes as they are)",
            "scale": "scale reading: s0 is the Weibull scale, the mean critical stretch s0 Gamma(1 + 1/m)"}
# The critical stretches a reading scales: the isotropic key, and the orthotropic ones.
STRETCH_KEYS = ["s0", "s_m0", "s_a0"]


class EnsembleStudyError(Exception):
    pass


def weibull_scenes():
    return [f"concrete-{g}-m{m}" for g, _ in GROUPS for m in MS]


def homogeneous_scenes():
    return [f"concrete-{g}" for g, _ in GROUPS]


def reading_folder(runs, reading, scene):
    return runs / scene if reading == "mean" else runs / reading / scene


def reading_key(reading, scene):
    """The name of a reading's ensemble in wall-times.json and the timing table."""
    return scene if reading == "mean" else f"{scene}@{reading}"


def reading_overrides(scene, reading):
    """The --set overrides that make a scene's ensemble one of a reading: none for the mean
    reading; for the scale reading each critical stretch of the scene file times Gamma(1 + 1/m),
    so that the Weibull scale s_mean / Gamma(1 + 1/m) of docs/model.md section 7 is the file's
    value."""
    if reading == "mean":
        return []
    material = tomllib.loads((REPO / "scenes" / f"{scene}.toml").read_text())["material"]
    factor = math.gamma(1.0 + 1.0 / float(material["weibull"]["m"]))
    return [f"material.{k}={float(material[k]) * factor!r}" for k in STRETCH_KEYS if k in material]


def binary_revision(binary):
    """The revision `orthopd --version` names."""
    out = subprocess.run([str(binary), "--version"], capture_output=True, text=True, check=True).stdout
    found = re.search(r"revision (\S+)\)", out)
    return found.group(1) if found else ""


def run_timed(command):
    """Runs a command; (exit code, wall seconds, its output)."""
    t0 = time.monotonic()
    done = subprocess.run(command, capture_output=True, text=True)
    return done.returncode, time.monotonic() - t0, done.stdout + done.stderr


def run_ensemble(binary, scene, reading, args):
    out = reading_folder(args.runs, reading, scene)
    seeds = args.seeds_of[reading]
    command = [str(binary), "ensemble", str(REPO / "scenes" / f"{scene}.toml"), "--seeds", str(seeds),
               "--threads", str(args.threads), "--out", str(out)]
    for override in reading_overrides(scene, reading):
        command += ["--set", override]
    name = reading_key(reading, scene)
    code, wall, output = run_timed(command)
    if code != 0:
        raise EnsembleStudyError(f"{name}: orthopd ensemble exited with {code}:\n{output}")
    summary = json.loads((out / "summary.json").read_text())
    print(f"{name}: {seeds} seeds in {wall:.1f} s wall ({summary['seeds_kept']} kept, "
          f"{summary['seeds_run']} run, {args.threads} thread(s))", flush=True)
    # A call that ran nothing keeps the time of the last one that ran seeds.
    return name, wall if summary["seeds_run"] > 0 else None


def run_reference(binary, scene, args, revision):
    """One run of a homogeneous scene; a complete one of this revision is kept."""
    out = args.runs / "reference" / scene
    metrics = read_complete_metrics(out)
    if metrics and metrics.get("revision") == revision:
        print(f"{scene}: kept (complete, revision {revision})", flush=True)
        return scene, None
    command = [str(binary), "run", str(REPO / "scenes" / f"{scene}.toml"), "--threads", str(args.threads),
               "--no-images", "--no-fields", "--out", str(out)]
    code, wall, output = run_timed(command)
    if code != 0:
        raise EnsembleStudyError(f"{scene}: orthopd run exited with {code}:\n{output}")
    print(f"{scene}: one run in {wall:.1f} s wall", flush=True)
    return scene, wall


def run_all(args):
    binary = orthopd_binary()
    if not binary.is_file():
        raise EnsembleStudyError(f"{binary}: no orthopd binary (build it, or set $ORTHOPD)")
    revision = binary_revision(binary)
    walls = read_walls(args.runs)
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        jobs = [pool.submit(run_ensemble, binary, s, r, args) for r in args.readings for s in weibull_scenes()]
        jobs += [pool.submit(run_reference, binary, s, args, revision) for s in homogeneous_scenes()]
        for job in jobs:
            scene, wall = job.result()
            if wall is not None:
                walls[scene] = wall
                write_atomic(args.runs / WALLS, json.dumps(walls, indent=2) + "\n")
    return walls


WALLS = "wall-times.json"  # in --runs: the wall time this tool measured of each scene's last call that ran seeds


def read_walls(runs):
    path = runs / WALLS
    return json.loads(path.read_text()) if path.is_file() else {}


# ---- reading the ensembles -------------------------------------------------------------------

def read_ensemble(folder):
    """summary.json and the seeds.csv rows of an ensemble folder."""
    summary_path = folder / "summary.json"
    if not summary_path.is_file():
        raise EnsembleStudyError(f"{summary_path}: missing (the ensemble did not finish; run {COMMAND})")
    summary = json.loads(summary_path.read_text())
    with (folder / "seeds.csv").open(newline="") as f:
        seeds = list(csv.DictReader(f))
    first = folder / seeds[0]["folder"]
    scene = read_scene(first)
    summary["m"] = float(scene["material"]["weibull"]["m"])
    summary["stretches"] = {k: float(scene["material"][k]) for k in STRETCH_KEYS if k in scene["material"]}
    summary["t_end"] = float(scene["time"]["end"])
    return summary, seeds


def reading_factor(reading, m):
    return 1.0 if reading == "mean" else math.gamma(1.0 + 1.0 / m)


def check_reading(reading, scene, summary, reference_folder):
    """Refuses an ensemble whose critical stretches are not its reading's: the homogeneous
    scene's (the reference run's scene.toml) times 1 (mean) or Gamma(1 + 1/m) (scale)."""
    if not (reference_folder / "scene.toml").is_file():
        raise EnsembleStudyError(f"{reference_folder}: no scene.toml (the reference run did not finish; run {COMMAND})")
    homogeneous = read_scene(reference_folder)["material"]
    factor = reading_factor(reading, summary["m"])
    for key, value in summary["stretches"].items():
        expected = float(homogeneous[key]) * factor
        if not math.isclose(value, expected, rel_tol=1e-12):
            raise EnsembleStudyError(
                f"{scene} ({reading} reading): material.{key} = {value!r}, the {reading} reading's is {expected!r} "
                f"({reference_folder.name}'s {homogeneous[key]!r} times {factor!r}); the folder was made otherwise, "
                f"rerun {COMMAND}")


def seed_values(seeds, key):
    return [float(r[key]) for r in seeds if r.get(key, "") != ""]


def reference_value(metrics, key):
    if key.startswith("damage_points_at_"):
        return paper.damage_points_at(metrics, paper.DAMAGE_AT)
    return metrics.get(key)


def paper_value(scene, paper_key):
    entry = paper.PAPER.get(scene, {}).get(paper_key)
    return entry[0] if entry else None


# ---- the page --------------------------------------------------------------------------------

def fmt(v, scale, digits=2):
    return "-" if v is None else f"{v / scale:.{digits}f}"


def interval_text(stats, scale, digits=2):
    ci = stats["ci95_mean"]
    return "-" if ci is None else f"[{ci[0] / scale:.{digits}f}, {ci[1] / scale:.{digits}f}]"


def separated(lower, upper):
    """Whether interval `lower` lies wholly below interval `upper` (None: no interval)."""
    return lower is not None and upper is not None and lower[1] < upper[0]


def value_text(s, scale, unit, digits):
    """A mean with its interval, or why there is none."""
    u = f" {unit}" if unit else ""
    if s["mean"] is None:
        return "never happened"
    if s["ci95_mean"] is None:
        return f"{fmt(s['mean'], scale, digits)}{u} (one seed, no interval)"
    return f"{fmt(s['mean'], scale, digits)} {interval_text(s, scale, digits)}{u}"


def trend_verdict(ensembles, group, key, scale, unit, smaller_at_lower_m):
    """The claim "lower m gives a smaller (or larger) value" judged from the 95 % intervals of
    the means at m = 10, 20, 30: a trend only where the intervals separate. The means are over
    the seeds in which the event happened, so the shares in which it happened are given too."""
    summaries = [ensembles[f"concrete-{group}-m{m}"][0] for m in MS]
    stats = [summary["metrics"][key] for summary in summaries]
    digits = 2 if unit == "us" else 1
    cis = [s["ci95_mean"] for s in stats]
    means = "; ".join(f"m = {m}: {value_text(s, scale, unit, digits)}" for m, s in zip(MS, stats))
    claimed = (lambda a, b: separated(a, b)) if smaller_at_lower_m else (lambda a, b: separated(b, a))

    def pair(i, j):
        return "as claimed" if claimed(cis[i], cis[j]) else "opposite" if claimed(cis[j], cis[i]) else "overlap"

    if None in (cis[0], cis[2]):
        missing = [f"m = {m} ({s['n']} of {summary['seeds']} seeds)"
                   for m, s, summary in zip(MS, stats, summaries) if s["ci95_mean"] is None]
        verdict = "not judged by the intervals: it happened in too few seeds at " + ", ".join(missing)
    else:
        steps = f"m = 10 vs 20: {pair(0, 1)}, 20 vs 30: {pair(1, 2)}" if None not in cis else ""
        ends = pair(0, 2)
        if ends == "as claimed" and steps == "m = 10 vs 20: as claimed, 20 vs 30: as claimed":
            verdict = "supported: the intervals separate in the claimed order at every step of m"
        elif ends == "as claimed" and "opposite" in steps:
            verdict = f"m = 10 vs 30 as claimed, but not monotonic ({steps})"
        elif ends == "as claimed":
            verdict = f"supported between m = 10 and m = 30 ({steps})"
        elif ends == "opposite":
            verdict = f"contradicted: m = 10 vs 30 separate in the opposite order ({steps})"
        else:
            verdict = f"not resolved: the intervals of m = 10 and m = 30 overlap ({steps})"
    shares = ""
    if any(s["never_share"] > 0 for s in stats):
        happened = [round((1 - s["never_share"]) * summary["seeds"]) for s, summary in zip(stats, summaries)]
        shares = " It happened by the end of the run in " + ", ".join(
            f"{h} of {summary['seeds']}" for h, summary in zip(happened, summaries)) + " seeds at m = 10, 20, 30"
        rate = [h / summary["seeds"] for h, summary in zip(happened, summaries)]
        if rate[0] != rate[2]:
            more_at_low_m = rate[0] > rate[2]
            # Both claims (earlier failure, more damage) have the event more often at lower m.
            along = more_at_low_m
            shares += f": {'more' if more_at_low_m else 'less'} often at m = 10 than at m = 30, " + \
                      ("as the claim has it" if along else "against the claim")
        shares += "."
    return f"{means}: {verdict}.{shares}"


def metric_rows(ensembles, references, group, key, scale, paper_key):
    digits = 2 if scale != 1.0 else 1
    rows = []
    for m in MS:
        scene = f"concrete-{group}-m{m}"
        summary, _ = ensembles[scene]
        s = summary["metrics"][key]
        rows.append([f"`{scene}`", m, f"{s['n']}/{summary['seeds']}", fmt(s["mean"], scale, digits),
                     interval_text(s, scale, digits), fmt(s["sd"], scale, digits), fmt(s["median"], scale, digits),
                     "-" if s["min"] is None else f"{fmt(s['min'], scale, digits)} to {fmt(s['max'], scale, digits)}",
                     f"{s['never_share'] * 100:.0f} %", fmt(paper_value(scene, paper_key), scale, digits)])
    ref = f"concrete-{group}"
    v = reference_value(references.get(ref) or {}, key)
    rows.append([f"`{ref}`", "inf", "1 run", fmt(v, scale, digits), "-", "-", "-", "-",
                 "-" if references.get(ref) is None else ("0 %" if v is not None else "100 %"),
                 fmt(paper_value(ref, paper_key), scale, digits)])
    return rows


def timing_rows(readings, walls):
    rows = []
    for reading, ensembles in readings.items():
        rows += timing_rows_of(reading, ensembles, walls)
    return rows


def timing_rows_of(reading, ensembles, walls):
    rows = []
    for scene in weibull_scenes():
        summary, seeds = ensembles[scene]
        seed_s = [float(r["wall_s"]) for r in seeds]
        measured = walls.get(reading_key(reading, scene))
        rows.append([f"`{scene}`", reading, summary["seeds"], summary["seeds_run"], summary["threads"],
                     "-" if measured is None else f"{measured:.1f}", f"{summary['wall_s']:.1f}",
                     f"{sum(seed_s):.1f}", f"{sum(seed_s) / len(seed_s):.1f}"])
    return rows


def stretch_text(ensembles, group):
    """A group's mean critical stretches at m = 10, 20, 30, key by key."""
    summaries = [ensembles[f"concrete-{group}-m{m}"][0] for m in MS]
    return "; ".join(f"{k} = " + ", ".join(f"{s['stretches'][k]:.5g}" for s in summaries)
                     for k in summaries[0]["stretches"])


def side_by_side_rows(readings, key, scale, unit):
    digits = 2 if unit == "us" else 1
    rows = []
    for scene in weibull_scenes():
        row = [f"`{scene}`"]
        for ensembles in readings.values():
            summary = ensembles[scene][0]
            s = summary["metrics"][key]
            row += [f"{s['n']}/{summary['seeds']}", value_text(s, scale, unit, digits)]
        rows.append(row)
    return rows


def side_by_side(readings):
    """t_fail and the damage at 11.3 us of both readings in one table each."""
    lines = ["## The readings side by side", "",
             "Each reading's mean and 95 % interval (n: the seeds in which the event happened); the full tables "
             "and the verdicts are in the sections below.", ""]
    for key, label, scale, unit, _ in METRICS[1:]:
        lines += [f"### {label}" + (f" ({unit})" if unit else "") + ", both readings", ""]
        head = ["scene"]
        for reading in readings:
            head += [f"n, {reading}", f"{reading} reading"]
        lines += table(head, side_by_side_rows(readings, key, scale, unit))
        lines.append("")
    return lines


def page_command(readings):
    seeds = {r: max(e[s][0]["seeds"] for s in e) for r, e in readings.items()}
    command = f"{COMMAND} --seeds {seeds.get('mean', max(seeds.values()))}"
    if "scale" in seeds and seeds["scale"] != seeds.get("mean", seeds["scale"]):
        command += f" --scale-seeds {seeds['scale']}"
    if list(readings) != list(READINGS):
        command += " --readings " + ",".join(readings)
    return command


def header(args, readings):
    every = [e[s][0] for e in readings.values() for s in e]
    revision = ", ".join(sorted({summary["revision"] for summary in every}))
    ends = ", ".join(f"{t / US:g} us" for t in sorted({summary["t_end"] for summary in every}))
    counts = "; ".join(f"{r} reading: " + ", ".join(str(n) for n in sorted({e[s][0]["seeds"] for s in e})) + " seeds"
                       for r, e in readings.items())
    return [f"Generated by `tools/ensembles.py` (`{page_command(readings)}`) from the ensembles in "
            f"`{display_path(args.runs)}/`: each Weibull paper scene run by `orthopd ensemble` "
            f"(material.weibull.seed = 1, 2, ...; {counts}; revision {revision}), and one run of each homogeneous "
            "scene (m = infinity), the reference of both readings. The paper's values are "
            "`tools/orthopd_tools/paper.py`'s; the paper ran one field per scene. Every statistic is over the seeds "
            "in which the event happened; the 95 % interval is that of the mean (Student t), none for one seed; an "
            f"event that did not happen by the end of the run (time.end = {ends}) counts as never.", "",
            "The paper does not say whether its s0 is the mean critical stretch or the Weibull scale "
            "([model.md section 7](model.md#7-weibull-heterogeneity-and-the-seed-eq-31)), so the study is made under both readings:", "",
            "- **mean** (OrthoPD's): the scenes as they are; the mean critical stretch is the scene's s0 (s_m0, s_a0 "
            "for the orthotropic scenes). Ensembles in `<runs>/<scene>/`.",
            "- **scale**: s0 is the Weibull scale; each critical stretch of the scene is multiplied by "
            "Gamma(1 + 1/m) (`--set material.s0=...`, `material.s_m0`, `material.s_a0`), so that the mean critical "
            "stretch is 0.951 s0 at m = 10, 0.974 s0 at 20, 0.982 s0 at 30. Ensembles in `<runs>/scale/<scene>/`.", "",
            "[`ensembles/summary.csv`](ensembles/summary.csv) holds the same numbers, a row per reading, scene and "
            "metric: its `reading` column is `mean` or `scale`, `s_mean` the scene's mean critical stretch (s0, or "
            "s_m0 for the orthotropic scenes) in that reading.", "",
            "![t_init_flaw, t_fail and damage points at 11.3 us against m](ensembles/metrics-vs-m.png)", "",
            "Points: one per seed, blue for the mean reading (left of each m), orange for the scale reading (right); "
            "black: mean and its 95 % interval; grey dashed line: the homogeneous scene; red: the paper (x at each "
            "m, dotted line for the homogeneous scene).", ""]


def reading_section(reading, ensembles, references):
    lines = [f"## The {READINGS[reading]}", ""]
    seeds = sorted({ensembles[s][0]["seeds"] for s in ensembles})
    stretches = "; ".join(f"{name}: {stretch_text(ensembles, g)}" for g, name in GROUPS)
    lines += [f"{', '.join(str(n) for n in seeds)} seeds per scene. The mean critical stretches of the Weibull "
              f"scenes at m = 10, 20, 30 (from their runs' scene.toml): {stretches}.", ""]
    for key, label, scale, unit, paper_key in METRICS:
        lines += [f"### {label}" + (f" ({unit})" if unit else "") + f", {reading} reading", ""]
        for group, name in GROUPS:
            lines += [f"#### {name}, {reading} reading", ""]
            lines += table(["scene", "m", "n / seeds", "mean", "95 % interval", "sd", "median", "range", "never",
                            "paper"], metric_rows(ensembles, references, group, key, scale, paper_key))
            lines.append("")
    lines += [f"### The paper's claims under the {reading} reading", "",
              "A trend is claimed only where the 95 % intervals of the means separate.", ""]
    for group, name in GROUPS:
        lines += [f"- {name}, lower m -> earlier failure (t_fail): "
                  + trend_verdict(ensembles, group, "t_fail", US, "us", smaller_at_lower_m=True),
                  f"- {name}, lower m -> more damage (damage points at 11.3 us): "
                  + trend_verdict(ensembles, group, "damage_points_at_11.3us", 1.0, "", smaller_at_lower_m=False)]
    lines.append("")
    return lines


def page(args, readings, references, walls, timing_note):
    lines = ["# The Weibull scenes as ensembles", "",
             "<!-- Generated by tools/ensembles.py: do not edit by hand. -->", ""]
    lines += header(args, readings)
    if len(readings) > 1:
        lines += side_by_side(readings)
    for reading, ensembles in readings.items():
        lines += reading_section(reading, ensembles, references)
    lines += ["## Wall time", "", timing_note, "",
              "A call that keeps seeds of an earlier one runs only the others: the last two columns, from each "
              "seed's own `metrics.json`, are the cost of the whole ensemble.", ""]
    lines += table(["scene", "reading", "seeds", "run by the last call", "threads",
                    "last call that ran seeds, measured by this tool [s]", "ensemble wall_s [s]", "sum of the seeds' wall_s [s]",
                    "per seed [s]"], timing_rows(readings, walls))
    lines.append("")
    return "\n".join(lines) + "\n"


TIMING_NOTE = (
    "One seed of `concrete-iso-m10` (2,200 steps, 68,024 points) on the shared two-core machine this page "
    "was made on, while other work kept its load near 9: 7.7 s on 1 thread, 25.8 s on 2 threads, and two "
    "seeds side by side on 1 thread each 15.0 s for both (`/usr/bin/time orthopd run "
    "scenes/concrete-iso-m10.toml --threads T --no-images`). A seed's run synchronises its threads at every "
    "step, which a busy machine makes wait; seeds are independent, so the tool runs two ensembles side by "
    "side on one thread each (`--jobs 2 --threads 1`), never slower than one ensemble on two threads. The "
    "times below are of that machine and that load: compare them within this page only.")


# ---- the plot --------------------------------------------------------------------------------

# Where each reading's points sit beside m, and their colour.
READING_STYLE = {"mean": (-1.6, "tab:blue"), "scale": (1.6, "tab:orange")}


def plot_reading(ax, reading, ensembles, group, key, scale):
    offset, colour = READING_STYLE[reading]
    for i, m in enumerate(MS):
        summary, seeds = ensembles[f"concrete-{group}-m{m}"]
        values = seed_values(seeds, key)
        n = len(values)
        xs = [m + offset + (j - (n - 1) / 2) * (2.4 / max(n, 1)) for j in range(n)]
        ax.plot(xs, [v / scale for v in values], "o", color=colour, alpha=0.45, markersize=3,
                label=f"seeds, {reading} reading" if i == 0 else None)
        s = summary["metrics"][key]
        if s["mean"] is not None:
            ci = s["ci95_mean"]
            err = [[(s["mean"] - ci[0]) / scale], [(ci[1] - s["mean"]) / scale]] if ci else None
            ax.errorbar([m + offset], [s["mean"] / scale], yerr=err, fmt="s", color="black", capsize=4,
                        label="mean, 95 % interval" if i == 0 else None)


def plot(readings, references, out):
    fig, axes = plt.subplots(len(METRICS), len(GROUPS), figsize=(12, 10), squeeze=False)
    for row, (key, label, scale, unit, paper_key) in enumerate(METRICS):
        for col, (group, name) in enumerate(GROUPS):
            ax = axes[row][col]
            for reading, ensembles in readings.items():
                plot_reading(ax, reading, ensembles, group, key, scale)
            for m in MS:
                scene = f"concrete-{group}-m{m}"
                pv = paper_value(scene, paper_key)
                if pv is not None:
                    ax.plot([m], [pv / scale], "x", color="red", markersize=9, mew=2, label="paper")
            ref = f"concrete-{group}"
            rv = reference_value(references.get(ref) or {}, key)
            if rv is not None:
                ax.axhline(rv / scale, color="grey", linestyle="--", label="homogeneous (m = inf)")
            prv = paper_value(ref, paper_key)
            if prv is not None:
                ax.axhline(prv / scale, color="red", linestyle=":", label="paper, homogeneous")
            ax.set_xticks(MS)
            ax.set_xlim(4, 36)
            ax.set_xlabel("Weibull m")
            ax.set_ylabel(label + (f" [{unit}]" if unit else ""))
            ax.set_title(f"{name}: {label}")
            ax.grid(alpha=0.3)
    legend = {}
    for ax in axes.flat:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
    fig.legend(list(legend.values()), list(legend.keys()), loc="lower center", ncol=len(legend), fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    plotting.save(fig, out)


def summary_csv(readings):
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["reading", "scene", "m", "s_mean", "seeds", "metric", "unit", "n", "mean", "sd", "median", "min",
                "max", "ci95_low", "ci95_high", "never_share"])
    for reading, ensembles in readings.items():
        for scene in weibull_scenes():
            summary_rows(w, reading, scene, ensembles[scene][0])
    return out.getvalue()


def summary_rows(w, reading, scene, summary):
    s_mean = summary["stretches"].get("s0", summary["stretches"].get("s_m0"))
    for key, s in summary["metrics"].items():
        ci = s["ci95_mean"] or [None, None]
        w.writerow([reading, scene, f"{summary['m']:g}", repr(s_mean), summary["seeds"], key, s["unit"], s["n"]]
                   + ["" if v is None else repr(v) for v in (s["mean"], s["sd"], s["median"], s["min"], s["max"],
                                                              ci[0], ci[1])]
                   + [repr(s["never_share"])])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=32, help="seeds per scene (default 32)")
    ap.add_argument("--scale-seeds", type=int, help="seeds per scene of the scale reading (default --seeds)")
    ap.add_argument("--readings", default="mean,scale",
                    help="readings of the paper's s0, comma-separated: mean, scale (default mean,scale)")
    ap.add_argument("--jobs", type=int, default=2, help="ensembles side by side (default 2)")
    ap.add_argument("--threads", type=int, default=1, help="threads of each ensemble (default 1)")
    ap.add_argument("--runs", default="runs/ensembles", help="folder of the ensembles (default runs/ensembles)")
    ap.add_argument("--report-only", action="store_true", help="run nothing; write the page from the folders")
    ap.add_argument("--docs", default="docs", help=argparse.SUPPRESS)  # the tools tier writes elsewhere
    args = ap.parse_args()
    args.readings = [r for r in args.readings.split(",") if r]
    unknown = [r for r in args.readings if r not in READINGS]
    if unknown or not args.readings or len(set(args.readings)) != len(args.readings):
        ap.error(f"--readings {','.join(args.readings)}: each of {', '.join(READINGS)} at most once, at least one")
    args.readings = [r for r in READINGS if r in args.readings]  # the page's order
    args.seeds_of = {"mean": args.seeds, "scale": args.seeds if args.scale_seeds is None else args.scale_seeds}
    if min(args.seeds, args.seeds_of["scale"], args.jobs, args.threads) < 1:
        ap.error("--seeds, --scale-seeds, --jobs and --threads must be >= 1")
    args.runs = repo_path(args.runs)
    docs = repo_path(args.docs)
    try:
        walls = read_walls(args.runs) if args.report_only else run_all(args)
        readings = {r: {s: read_ensemble(reading_folder(args.runs, r, s)) for s in weibull_scenes()}
                    for r in args.readings}
        for r, ensembles in readings.items():
            for scene, (summary, _) in ensembles.items():
                check_reading(r, scene, summary, args.runs / "reference" / scene.rsplit("-m", 1)[0])
        references = {s: read_complete_metrics(args.runs / "reference" / s) for s in homogeneous_scenes()}
    except EnsembleStudyError as e:
        print(f"ensembles.py: {e}", file=sys.stderr)
        return 1
    plot(readings, references, docs / "ensembles" / "metrics-vs-m.png")
    write_atomic(docs / "ensembles" / "summary.csv", summary_csv(readings))
    write_atomic(docs / "ensembles.md", page(args, readings, references, walls, TIMING_NOTE))
    print(f"wrote {display_path(docs / 'ensembles.md')}, {display_path(docs / 'ensembles')}/summary.csv and "
          "metrics-vs-m.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
