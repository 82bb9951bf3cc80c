#!/usr/bin/env python3
"""Which loading reproduces the paper's crack times best, one calibration per section of the
paper: writes docs/calibration.md.

Each calibration (CALIBRATIONS in tools/orthopd_tools/calibration.py) runs one scene for each
loading of its grid, with `--set loading.mode=... --set loading.velocity=... --set
loading.ramp=...`, into runs/calibrate/<calibration>/<tag>/, and scores each run against the
paper's numbers of that scene (PAPER in tools/orthopd_tools/paper.py):

    score = sum over the targets of |OrthoPD - paper| / paper

where a metric that never happened (or was not sampled) adds 1 instead of its term. Section 6
scores concrete-iso against initiation 8.8 us, failure 11.3 us and 1330 damage points at
11.3 us; section 5.2 scores plate-crack-0 against initiation 5.5 us and the crack reaching the
boundary at 14 us. The best loading is then run again at its velocity -+ 5 % (the sensitivity).

    python3 tools/calibrate.py [--only NAME] [--grid mode:velocity:ramp,...]
        [--out docs/calibration.md] [--threads N] [--reuse] [--set key=value ...]

--only runs one calibration (section-6 or section-5.2; repeatable) and the page then holds only
those. --grid replaces the grid of the one calibration --only names, e.g.
"edge-velocity:30:0,strain-rate:16:0" (velocity in m/s, ramp in s). --reuse keeps a run whose
metrics.json is complete and that was made with the same scene and settings. --set is passed
to every run after the calibration's own settings (e.g. --set time.end=2e-6 for a quick test;
damage times beyond the end are then dropped from metrics.damage_at, and 11.3 us is added when
a calibration scores the count at 11.3 us and the run reaches it).
Relative paths are taken from the repository root, wherever the script is started from.
"""

import argparse
import json
import os
import shlex
import subprocess
import sys
import tomllib

from orthopd_tools.calibration import CALIBRATIONS, METRIC_OF, metric_value, neighbours, score_of
from orthopd_tools.markdown import diff_count, diff_time, table, us, write_atomic
from orthopd_tools.paper import DAMAGE_AT, DAMAGE_AT_TOLERANCE, US
from orthopd_tools.repo import REPO, relative, repo_path, shown
from orthopd_tools.runs import orthopd_binary, read_complete_metrics

GRID_KEYS = ("loading.mode", "loading.velocity", "loading.ramp")
BY_NAME = {c.name: c for c in CALIBRATIONS}


class RunFailed(Exception):
    """A run of the grid failed; its exit code."""


def in_doc(path, warn):
    """A path for the page: relative to the repository; outside it, absolute with a warning."""
    if relative(path) is None:
        warn.add(str(path))
    return shown(path)


def parse_grid(text):
    grid = []
    for item in text.split(","):
        parts = item.strip().split(":")
        if len(parts) != 3:
            raise ValueError(f"'{item}' is not mode:velocity:ramp")
        mode, velocity, ramp = parts
        try:
            grid.append((mode.strip(), float(velocity), float(ramp)))
        except ValueError:
            raise ValueError(f"'{item}': velocity and ramp must be numbers (m/s, s)")
    return grid


def parse_sets(items):
    """--set key=value items as (key, value); ValueError naming a bad one."""
    sets = []
    for item in items:
        key, eq, value = item.partition("=")
        if not eq:
            raise ValueError(f"--set {item}: expected key=value")
        if key.strip() in GRID_KEYS:
            raise ValueError(f"--set {item}: the loading is what the grid varies; use --grid")
        sets.append((key.strip(), value))
    return sets


def toml_value(text):
    """A --set value as orthopd reads it: a TOML value, or else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def tag_of(mode, velocity, ramp):
    return f"{mode}-v{velocity:g}-r{ramp:g}"


def damage_times(scene, sets, with_11_3):
    """The run's metrics.damage_at when it must differ from the scene's: the scene's (or the
    settings') within time.end, plus 11.3 us when `with_11_3`; None when unchanged."""
    end = scene.get("time", {}).get("end")
    times = scene.get("metrics", {}).get("damage_at", [])
    for key, value in sets:
        if key == "time.end":
            end = toml_value(value)
        elif key == "metrics.damage_at":
            times = toml_value(value)
    if not isinstance(end, (int, float)) or not isinstance(times, list):
        return None   # let orthopd name the problem
    wanted = [t for t in times if isinstance(t, (int, float)) and t <= end]
    if with_11_3 and DAMAGE_AT <= end and not any(abs(t - DAMAGE_AT) <= DAMAGE_AT_TOLERANCE
                                                  for t in wanted):
        wanted = sorted(wanted + [DAMAGE_AT])
    return None if wanted == times else wanted


def with_unit(t):
    return "never" if t is None else f"{us(t)} us"


def run_loading(binary, scene_file, folder, sets, threads, reuse, label):
    """The complete metrics of one run, reused when --reuse finds one made with these settings;
    RunFailed when the run fails."""
    signature = {"scene": str(scene_file.resolve()), "sets": sets}
    stamp = folder / "calibrate.json"
    metrics = read_complete_metrics(folder) if reuse else None
    if metrics is not None:
        try:
            same = json.loads(stamp.read_text()) == signature
        except (OSError, json.JSONDecodeError):
            same = False
        if same:
            return metrics, True
        print(f"{label}: made with other settings, running it again")
    folder.parent.mkdir(parents=True, exist_ok=True)
    stamp.unlink(missing_ok=True)
    log_path = folder.parent / (folder.name + ".log")  # OrthoPD writes only into a folder of its own
    cmd = [str(binary), "run", shown(scene_file), "--out", shown(folder)]
    if threads:
        cmd += ["--threads", str(threads)]
    for s in sets:
        cmd += ["--set", s]
    with open(log_path, "w") as log:
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=REPO).returncode
    if rc != 0:
        print(f"{label}: FAILED (exit {rc}); {log_path}:", file=sys.stderr)
        for line in log_path.read_text().strip().splitlines()[-5:]:
            print(f"    {line}", file=sys.stderr)
        raise RunFailed(rc)
    metrics = read_complete_metrics(folder)
    if metrics is None:
        print(f"{label}: the run wrote no complete metrics.json", file=sys.stderr)
        raise RunFailed(1)
    stamp.write_text(json.dumps(signature, indent=2) + "\n")
    return metrics, False


def run_grid(cal, grid, loadings_dir, base_sets, args, binary, scene_file, label):
    """Every loading of `grid` run and scored, in grid order."""
    results = []
    for k, (mode, velocity, ramp) in enumerate(grid, 1):
        tag = tag_of(mode, velocity, ramp)
        folder = loadings_dir / tag
        sets = base_sets + [f"loading.mode={mode}", f"loading.velocity={velocity!r}",
                            f"loading.ramp={ramp!r}"]
        where = f"{cal.name} {label} [{k}/{len(grid)}] {tag}"
        metrics, reused = run_loading(binary, scene_file, folder, sets, args.threads,
                                      args.reuse, where)
        score, terms = score_of(cal, metrics)
        results.append({"tag": tag, "mode": mode, "velocity": velocity, "ramp": ramp,
                        "sets": sets, "folder": folder, "metrics": metrics, "score": score,
                        "terms": terms})
        values = ", ".join(f"{METRIC_OF[key][0] or 'N(11.3 us)'} "
                           f"{shown_value(metric_value(metrics, key), key)}"
                           for key in cal.targets)
        print(f"{where}: {'reused' if reused else 'ran'}: {values}, score {score:.3f}")
    return results


def shown_value(value, key):
    if METRIC_OF[key][0] is None:
        return "not sampled" if value is None else str(value)
    return with_unit(value)


def calibrate(cal, args, user_sets, binary, runs_dir, warn):
    """One calibration: its grid, ranked best first, and the sensitivity of the best."""
    scene_file = repo_path(cal.scene)
    try:
        scene = tomllib.loads(scene_file.read_text())
    except OSError as e:
        sys.exit(f"calibrate: cannot read the scene: {e}")
    except tomllib.TOMLDecodeError as e:
        sys.exit(f"calibrate: {scene_file}: {e}")
    sets = [s.partition("=")[::2] for s in cal.sets] + user_sets
    extra = [f"{k}={v}" for k, v in sets]
    damage_at = damage_times(scene, sets, cal.needs_damage_at())
    damage_set = None
    if damage_at is not None:
        damage_set = "metrics.damage_at=[" + ",".join(repr(float(t)) for t in damage_at) + "]"
        extra.append(damage_set)
        print(f"calibrate: {cal.name} runs with {damage_set} (the damage times beyond "
              "time.end dropped, 11.3 us added within it when scored)")
    grid = parse_grid(args.grid) if args.grid else list(cal.grid)
    loadings_dir = runs_dir / cal.name
    results = run_grid(cal, grid, loadings_dir, extra, args, binary, scene_file, "grid")
    results.sort(key=lambda r: (r["score"], r["tag"]))
    best = results[0]
    done = {r["tag"]: r for r in results}
    around = [l for l in neighbours(cal, best["mode"], best["velocity"], best["ramp"])
              if tag_of(*l) not in done]
    extra_runs = run_grid(cal, around, loadings_dir, extra, args, binary, scene_file,
                          "sensitivity")
    done.update({r["tag"]: r for r in extra_runs})
    sensitivity = [done[tag_of(*l)] for l in neighbours(cal, best["mode"], best["velocity"],
                                                          best["ramp"])]
    sensitivity.insert(1, best)
    return {"calibration": cal, "scene_shown": in_doc(scene_file, warn), "results": results,
            "sensitivity": sensitivity, "sets": sets, "damage_set": damage_set,
            "runs": loadings_dir}


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Score a grid of loadings per section of the paper against its crack "
                    "times and write docs/calibration.md (relative paths are taken from the "
                    "repository root).")
    parser.add_argument("--only", action="append", choices=sorted(BY_NAME),
                        help="run this calibration only (repeatable; default: all)")
    parser.add_argument("--grid", help='"mode:velocity:ramp,..." (m/s, s): replaces the grid '
                                       "of the one calibration --only names")
    parser.add_argument("--out", default="docs/calibration.md")
    parser.add_argument("--threads", type=int, help="OpenMP threads of each run")
    parser.add_argument("--reuse", action="store_true",
                        help="keep runs whose metrics.json is complete and whose settings match")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="passed to every run (repeatable)")
    parser.add_argument("--runs", default="runs/calibrate",
                        help="folder of the calibrations' runs (default: runs/calibrate)")
    args = parser.parse_args(argv)

    chosen = [BY_NAME[n] for n in dict.fromkeys(args.only)] if args.only else list(CALIBRATIONS)
    if args.grid is not None:
        if len(chosen) != 1:
            parser.error("--grid replaces one calibration's grid: name it with --only")
        try:
            if not parse_grid(args.grid):
                parser.error("--grid is empty")
        except ValueError as e:
            parser.error(f"--grid: {e}")
    try:
        user_sets = parse_sets(args.set)
    except ValueError as e:
        parser.error(str(e))
    if args.threads is not None and args.threads < 1:
        parser.error("--threads must be >= 1")

    runs_dir = repo_path(args.runs)
    out_file = repo_path(args.out)
    binary = orthopd_binary()
    if not os.access(binary, os.X_OK):
        sys.exit(f"calibrate: {binary} is not built (cmake --build build --target orthopd)")

    warn = set()
    done = []
    for cal in chosen:
        try:
            done.append(calibrate(cal, args, user_sets, binary, runs_dir, warn))
        except RunFailed as e:
            return e.args[0]
    lines = page(args, done, runs_dir, user_sets, warn)
    write_atomic(out_file, "\n".join(lines).rstrip() + "\n")
    for path in sorted(warn):
        print(f"calibrate: warning: the page names {path}, outside the repository",
              file=sys.stderr)
    for d in done:
        best = d["results"][0]
        print(f"calibrate: {d['calibration'].name}: best {best['tag']} "
              f"(score {best['score']:.3f})")
    print(f"calibrate: wrote {out_file}")
    return 0


def regenerate_command(args, runs_dir, user_sets, warn):
    command = ["python3", "tools/calibrate.py"]
    for name in dict.fromkeys(args.only or []):
        command += ["--only", name]
    if args.grid is not None:
        command += ["--grid", args.grid]
    if args.runs != "runs/calibrate":
        command += ["--runs", in_doc(runs_dir, warn)]
    for k, v in user_sets:
        command += ["--set", f"{k}={v}"]
    if args.out != "docs/calibration.md":
        command += ["--out", in_doc(repo_path(args.out), warn)]
    return command


def page(args, done, runs_dir, user_sets, warn):
    command = regenerate_command(args, runs_dir, user_sets, warn)
    out = ["# Loading calibration", "",
           "<!-- Generated by tools/calibrate.py: do not edit by hand. -->", "",
           f"Generated by `tools/calibrate.py` from the runs in `{in_doc(runs_dir, warn)}/`; "
           f"regenerate with `{shlex.join(command)}` (add `--reuse` to keep finished runs, "
           "`--threads N` to choose the threads).", "",
           "Each section of the paper is calibrated on one of its own scenes, and every scene "
           "of that section runs the winner (the calibrations are `CALIBRATIONS` in "
           "tools/orthopd_tools/calibration.py):", ""]
    out += [f"- Section {d['calibration'].section}: `{d['scene_shown']}`, best "
            f"{loading_words(d['results'][0])} (score {d['results'][0]['score']:.3f})."
            for d in done]
    for d in done:
        out += [""] + calibration_section(d, warn)
    return out


def loading_words(r):
    return f"{r['mode']}, {r['velocity']:g} m/s each grip, ramp {r['ramp'] / US:g} us"


def paper_shown(cal, key):
    value = cal.target(key)[0]
    return str(value) if METRIC_OF[key][0] is None else f"{value / US:.2f} us"


def diff_shown(value, cal, key):
    target = cal.target(key)[0]
    if METRIC_OF[key][0] is None:
        return diff_count(value, target)
    return diff_time(value, target)


def term_text(cal, key):
    target = cal.target(key)[0]
    if METRIC_OF[key][0] is None:
        return f"\\|N - {target}\\| / {target}"
    t = f"{target / US:g} us"
    return f"\\|{METRIC_OF[key][0]} - {t}\\| / {t}"


def calibration_section(d, warn):
    cal = d["calibration"]
    results = d["results"]
    revisions = sorted({f"`{r['metrics'].get('revision')}` (version "
                        f"{r['metrics'].get('version')})" for r in results})
    ends = sorted({us(r["metrics"].get("t_end")) for r in results})
    out = [f"## Section {cal.section}: {cal.paper}", "",
           f"Scene `{d['scene_shown']}`, revision {', '.join(revisions)}, runs to "
           f"{', '.join(ends)} us, in `{in_doc(d['runs'], warn)}/`."]
    if d["sets"] or d["damage_set"] is not None:
        sets = [f"`--set {k}={v}`" for k, v in d["sets"]]
        if d["damage_set"] is not None:
            sets.append(f"`--set {d['damage_set']}` (the damage times beyond time.end dropped, "
                        "11.3 us added within it)")
        out.append("Every run also has " + ", ".join(sets) + ".")
    out += ["", f"### Targets of section {cal.section}", "",
            f"The paper's {cal.paper} (`PAPER` in tools/orthopd_tools/paper.py):", ""]
    out += table(["quantity", "paper", "source", "OrthoPD metric"],
                 [(METRIC_OF[key][1], paper_shown(cal, key), cal.target(key)[1],
                   METRIC_OF[key][0] or "damage_points_at") for key in cal.targets])
    out += ["", "score = " + " + ".join(term_text(cal, key) for key in cal.targets)
            + "; a metric that never happened (or was not sampled) adds 1. 0 is a perfect "
              "match.", "", f"### Grid of section {cal.section}, best first", ""]
    header = [f"{METRIC_OF[key][0] or 'N(11.3 us)'}" + ("" if METRIC_OF[key][0] is None
                                                        else " (us)") for key in cal.targets]
    terms = "terms (" + " + ".join(key for key in cal.targets) + ")"
    out += table(["rank", "mode", "velocity (m/s)", "ramp (us)"] + header
                 + [terms, "score", "run"],
                 [[rank] + row_cells(cal, r) + [f"`{r['tag']}`"]
                  for rank, r in enumerate(results, 1)])
    best = results[0]
    command = ["build/orthopd", "run", d["scene_shown"], "--out", in_doc(best["folder"], warn)]
    for s in best["sets"]:
        command += ["--set", s]
    out += ["", f"### Best loading of section {cal.section}", "",
            f"**{loading_words(best)}**: score {best['score']:.3f}. Reproduce it with", "",
            "```sh", shlex.join(command), "```", "",
            f"### Sensitivity of section {cal.section}", "",
            f"The best loading beside the same mode and ramp at its velocity "
            f"-{cal.neighbour * 100:g} % and +{cal.neighbour * 100:g} %:", ""]
    out += table(["", "mode", "velocity (m/s)", "ramp (us)"] + header + [terms, "score", "run"],
                 [[("**best**" if r is best else f"{(r['velocity'] / best['velocity'] - 1) * 100:+.0f} %")]
                  + row_cells(cal, r) + [f"`{r['tag']}`"] for r in d["sensitivity"]])
    return out


def row_cells(cal, r):
    m = r["metrics"]
    return ([r["mode"], f"{r['velocity']:g}", f"{r['ramp'] / US:g}"]
            + [diff_shown(metric_value(m, key), cal, key) for key in cal.targets]
            + [" + ".join(f"{t:.3f}" for t in r["terms"]), f"{r['score']:.3f}"])


if __name__ == "__main__":
    sys.exit(main())
