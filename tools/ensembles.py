#!/usr/bin/python3
"""The Weibull scenes as ensembles: `orthopd ensemble` for each of the nine Weibull paper
scenes, one run of each homogeneous scene as the m = infinity reference, and
docs/ensembles.md, docs/ensembles/summary.csv and docs/ensembles/metrics-vs-m.png from them.

    nice -n 19 python3 tools/ensembles.py [--seeds 32] [--jobs 2] [--threads 1]
                                          [--runs runs/ensembles] [--report-only]

Each ensemble goes to runs/ensembles/<scene>/ (runs/ensembles/reference/<scene>/ for the
homogeneous runs). `orthopd ensemble` keeps the seeds an earlier call finished with the same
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
import re
import subprocess
import sys
import time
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


class EnsembleStudyError(Exception):
    pass


def weibull_scenes():
    return [f"concrete-{g}-m{m}" for g, _ in GROUPS for m in MS]


def homogeneous_scenes():
    return [f"concrete-{g}" for g, _ in GROUPS]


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


def run_ensemble(binary, scene, args):
    out = args.runs / scene
    command = [str(binary), "ensemble", str(REPO / "scenes" / f"{scene}.toml"), "--seeds", str(args.seeds),
               "--threads", str(args.threads), "--out", str(out)]
    code, wall, output = run_timed(command)
    if code != 0:
        raise EnsembleStudyError(f"{scene}: orthopd ensemble exited with {code}:\n{output}")
    summary = json.loads((out / "summary.json").read_text())
    print(f"{scene}: {args.seeds} seeds in {wall:.1f} s wall ({summary['seeds_kept']} kept, "
          f"{summary['seeds_run']} run, {args.threads} thread(s))", flush=True)
    return scene, wall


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
        jobs = [pool.submit(run_ensemble, binary, s, args) for s in weibull_scenes()]
        jobs += [pool.submit(run_reference, binary, s, args, revision) for s in homogeneous_scenes()]
        for job in jobs:
            scene, wall = job.result()
            if wall is not None:
                walls[scene] = wall
                write_atomic(args.runs / WALLS, json.dumps(walls, indent=2) + "\n")
    return walls


WALLS = "wall-times.json"  # in --runs: the wall time this tool measured of each scene's last call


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
    summary["t_end"] = float(scene["time"]["end"])
    return summary, seeds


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


def timing_rows(ensembles, walls):
    rows = []
    for scene in weibull_scenes():
        summary, seeds = ensembles[scene]
        seed_s = [float(r["wall_s"]) for r in seeds]
        measured = walls.get(scene)
        rows.append([f"`{scene}`", summary["seeds"], summary["seeds_run"], summary["threads"],
                     "-" if measured is None else f"{measured:.1f}", f"{summary['wall_s']:.1f}",
                     f"{sum(seed_s):.1f}", f"{sum(seed_s) / len(seed_s):.1f}"])
    return rows


def page(args, ensembles, references, walls, timing_note):
    seeds = {ensembles[s][0]["seeds"] for s in ensembles}
    revision = {ensembles[s][0]["revision"] for s in ensembles}
    ends = ", ".join(f"{t / US:g} us" for t in sorted({ensembles[s][0]["t_end"] for s in ensembles}))
    lines = ["# The Weibull scenes as ensembles", "",
             "<!-- Generated by tools/ensembles.py: do not edit by hand. -->", "",
             f"Generated by `tools/ensembles.py` (`{COMMAND} --seeds {max(seeds)}`) from the ensembles in "
             f"`{display_path(args.runs)}/`: each Weibull paper scene run by `orthopd ensemble` for "
             f"{', '.join(str(s) for s in sorted(seeds))} seeds (material.weibull.seed = 1, 2, ...; revision "
             f"{', '.join(sorted(revision))}), and one run of each homogeneous scene (m = infinity). The paper's "
             "values are `tools/orthopd_tools/paper.py`'s; the paper ran one field per scene. Every statistic is "
             "over the seeds in which the event happened; the 95 % interval is that of the mean (Student t), none "
             "for one seed; an event that did not happen by the end of the run (time.end = "
             f"{ends}) "
             "counts as never. The same numbers are in [`ensembles/summary.csv`](ensembles/summary.csv).", "",
             "![t_init_flaw, t_fail and damage points at 11.3 us against m](ensembles/metrics-vs-m.png)", "",
             "Points: one per seed; black: mean and its 95 % interval; grey dashed line: the homogeneous "
             "scene; red: the paper (x at each m, dotted line for the homogeneous scene).", ""]
    for key, label, scale, unit, paper_key in METRICS:
        lines += [f"## {label}" + (f" ({unit})" if unit else ""), ""]
        for group, name in GROUPS:
            lines += [f"### {name}", ""]
            lines += table(["scene", "m", "n / seeds", "mean", "95 % interval", "sd", "median", "range", "never",
                            "paper"], metric_rows(ensembles, references, group, key, scale, paper_key))
            lines.append("")
    lines += ["## The paper's claims, judged from the numbers", "",
              "A trend is claimed only where the 95 % intervals of the means separate.", ""]
    for group, name in GROUPS:
        lines += [f"- {name}, lower m -> earlier failure (t_fail): "
                  + trend_verdict(ensembles, group, "t_fail", US, "us", smaller_at_lower_m=True),
                  f"- {name}, lower m -> more damage (damage points at 11.3 us): "
                  + trend_verdict(ensembles, group, "damage_points_at_11.3us", 1.0, "", smaller_at_lower_m=False)]
    lines += ["", "## Wall time", "", timing_note, "",
              "A call that keeps seeds of an earlier one runs only the others: the last two columns, from each "
              "seed's own `metrics.json`, are the cost of the whole ensemble.", ""]
    lines += table(["scene", "seeds", "run by the last call", "threads", "last call, measured by this tool [s]",
                    "ensemble wall_s [s]", "sum of the seeds' wall_s [s]", "per seed [s]"],
                   timing_rows(ensembles, walls))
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

def plot(ensembles, references, out):
    fig, axes = plt.subplots(len(METRICS), len(GROUPS), figsize=(12, 10), squeeze=False)
    for row, (key, label, scale, unit, paper_key) in enumerate(METRICS):
        for col, (group, name) in enumerate(GROUPS):
            ax = axes[row][col]
            for i, m in enumerate(MS):
                scene = f"concrete-{group}-m{m}"
                summary, seeds = ensembles[scene]
                values = seed_values(seeds, key)
                n = len(values)
                xs = [m + (j - (n - 1) / 2) * (4.0 / max(n, 1)) for j in range(n)]
                ax.plot(xs, [v / scale for v in values], "o", color="tab:blue", alpha=0.45, markersize=3,
                        label="seeds" if i == 0 else None)
                s = summary["metrics"][key]
                if s["mean"] is not None:
                    ci = s["ci95_mean"]
                    err = [[(s["mean"] - ci[0]) / scale], [(ci[1] - s["mean"]) / scale]] if ci else None
                    ax.errorbar([m], [s["mean"] / scale], yerr=err, fmt="s", color="black", capsize=5,
                                label="mean, 95 % interval" if i == 0 else None)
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


def summary_csv(ensembles):
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["scene", "m", "seeds", "metric", "unit", "n", "mean", "sd", "median", "min", "max", "ci95_low",
                "ci95_high", "never_share"])
    for scene in weibull_scenes():
        summary, _ = ensembles[scene]
        for key, s in summary["metrics"].items():
            ci = s["ci95_mean"] or [None, None]
            w.writerow([scene, f"{summary['m']:g}", summary["seeds"], key, s["unit"], s["n"]]
                       + ["" if v is None else repr(v) for v in (s["mean"], s["sd"], s["median"], s["min"],
                                                                  s["max"], ci[0], ci[1])]
                       + [repr(s["never_share"])])
    return out.getvalue()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=32, help="seeds per scene (default 32)")
    ap.add_argument("--jobs", type=int, default=2, help="ensembles side by side (default 2)")
    ap.add_argument("--threads", type=int, default=1, help="threads of each ensemble (default 1)")
    ap.add_argument("--runs", default="runs/ensembles", help="folder of the ensembles (default runs/ensembles)")
    ap.add_argument("--report-only", action="store_true", help="run nothing; write the page from the folders")
    ap.add_argument("--docs", default="docs", help=argparse.SUPPRESS)  # the tools tier writes elsewhere
    args = ap.parse_args()
    if args.seeds < 1 or args.jobs < 1 or args.threads < 1:
        ap.error("--seeds, --jobs and --threads must be >= 1")
    args.runs = repo_path(args.runs)
    docs = repo_path(args.docs)
    try:
        walls = read_walls(args.runs) if args.report_only else run_all(args)
        ensembles = {s: read_ensemble(args.runs / s) for s in weibull_scenes()}
        references = {s: read_complete_metrics(args.runs / "reference" / s) for s in homogeneous_scenes()}
    except EnsembleStudyError as e:
        print(f"ensembles.py: {e}", file=sys.stderr)
        return 1
    plot(ensembles, references, docs / "ensembles" / "metrics-vs-m.png")
    write_atomic(docs / "ensembles" / "summary.csv", summary_csv(ensembles))
    write_atomic(docs / "ensembles.md", page(args, ensembles, references, walls, TIMING_NOTE))
    print(f"wrote {display_path(docs / 'ensembles.md')}, {display_path(docs / 'ensembles')}/summary.csv and "
          "metrics-vs-m.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
