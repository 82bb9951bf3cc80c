#!/usr/bin/env python3
"""Which loading reproduces the paper's concrete-iso crack times best: writes docs/calibration.md.

Runs one scene (default scenes/concrete-iso.toml) for each loading of a grid, with
`--set loading.mode=... --set loading.velocity=... --set loading.ramp=...`, into
runs/calibrate/<tag>/, and scores each run against the paper's concrete-iso numbers
(initiation 8.8 us, failure 11.3 us, 1330 damage points at 11.3 us; PAPER in tools/orthopd_tools/paper.py):

    score = |t_init_flaw - 8.8 us| / 8.8 us + |t_fail - 11.3 us| / 11.3 us + |N - 1330| / 1330

where a metric that never happened (or was not sampled) adds 1 instead of its term.

    python3 tools/calibrate.py [--scene scenes/concrete-iso.toml] [--grid default]
        [--out docs/calibration.md] [--threads N] [--reuse] [--set key=value ...]

--grid takes "default" (GRID below) or a list "mode:velocity:ramp,...", e.g.
"edge-velocity:30:0,strain-rate:16:0" (velocity in m/s, ramp in s). --reuse keeps a run whose
metrics.json is complete and that was made with the same scene and settings. --set is passed
to every run (e.g. --set time.end=2e-6 for a quick test; damage times beyond the end are then
dropped from metrics.damage_at, and 11.3 us is added when the run reaches it).
Relative paths are taken from the repository root, wherever the script is started from.
"""

import argparse
import json
import os
import shlex
import subprocess
import sys
import tomllib

from orthopd_tools.markdown import diff_count, diff_time, table, us, write_atomic
from orthopd_tools.paper import DAMAGE_AT, DAMAGE_AT_TOLERANCE, PAPER, US, damage_points_at
from orthopd_tools.repo import REPO, relative, repo_path, shown
from orthopd_tools.runs import orthopd_binary, read_complete_metrics

# The default grid: (loading.mode, loading.velocity in m/s, loading.ramp in s).
GRID = [
    ("edge-velocity", 26.0, 0.0),
    ("edge-velocity", 28.0, 0.0),
    ("edge-velocity", 30.0, 0.0),
    ("edge-velocity", 32.0, 0.0),
    ("edge-velocity", 30.0, 5e-7),
    ("edge-velocity", 33.0, 5e-7),
    ("edge-velocity", 34.0, 5e-7),
    ("edge-velocity", 35.0, 5e-7),
    ("edge-velocity", 33.0, 1e-6),
    ("edge-velocity", 35.0, 1e-6),
    ("strain-rate", 16.0, 0.0),
    ("strain-rate", 28.0, 0.0),
]

TARGET_SCENE = "concrete-iso"
TARGET = PAPER[TARGET_SCENE]   # "start", "fail", "n_11_3": (value, source)
GRID_KEYS = ("loading.mode", "loading.velocity", "loading.ramp")


def in_doc(path, warn):
    """A path for the page: relative to the repository; outside it, absolute with a warning."""
    if relative(path) is None:
        warn.add(str(path))
    return shown(path)


def parse_grid(text):
    if text == "default":
        return list(GRID)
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


def toml_value(text):
    """A --set value as orthopd reads it: a TOML value, or else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def tag_of(mode, velocity, ramp):
    return f"{mode}-v{velocity:g}-r{ramp:g}"


def damage_times(scene, user_sets):
    """The run's metrics.damage_at: the scene's (or --set's) within time.end, plus 11.3 us."""
    end = scene.get("time", {}).get("end")
    times = scene.get("metrics", {}).get("damage_at", [])
    for key, value in user_sets:
        if key == "time.end":
            end = toml_value(value)
        elif key == "metrics.damage_at":
            times = toml_value(value)
    if not isinstance(end, (int, float)) or not isinstance(times, list):
        return None   # let orthopd name the problem
    wanted = [t for t in times if isinstance(t, (int, float)) and t <= end]
    if DAMAGE_AT <= end and not any(abs(t - DAMAGE_AT) <= DAMAGE_AT_TOLERANCE
                                    for t in wanted):
        wanted = sorted(wanted + [DAMAGE_AT])
    return None if wanted == times else wanted


def score_of(metrics):
    """(score, terms) against the paper's concrete-iso numbers; a missing metric adds 1."""
    def term(value, target):
        return 1.0 if value is None else abs(value - target) / target
    n = damage_points_at(metrics, DAMAGE_AT)
    terms = (term(metrics.get("t_init_flaw"), TARGET["start"][0]),
             term(metrics.get("t_fail"), TARGET["fail"][0]),
             term(n, TARGET["n_11_3"][0]))
    return sum(terms), terms, n


def with_unit(t):
    return "never" if t is None else f"{us(t)} us"


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Score a grid of loadings against the paper's concrete-iso crack times "
                    "(relative paths are taken from the repository root).")
    parser.add_argument("--scene", default="scenes/concrete-iso.toml")
    parser.add_argument("--grid", default="default",
                        help='"default" or "mode:velocity:ramp,..." (m/s, s)')
    parser.add_argument("--out", default="docs/calibration.md")
    parser.add_argument("--threads", type=int, help="OpenMP threads of each run")
    parser.add_argument("--reuse", action="store_true",
                        help="keep runs whose metrics.json is complete and whose settings match")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="passed to every run (repeatable)")
    parser.add_argument("--runs", default="runs/calibrate",
                        help="folder of the grid's runs (default: runs/calibrate)")
    args = parser.parse_args(argv)

    try:
        grid = parse_grid(args.grid)
    except ValueError as e:
        parser.error(f"--grid: {e}")
    if not grid:
        parser.error("--grid is empty")
    user_sets = []
    for item in args.set:
        key, eq, value = item.partition("=")
        if not eq:
            parser.error(f"--set {item}: expected key=value")
        if key.strip() in GRID_KEYS:
            parser.error(f"--set {item}: the loading is what the grid varies; use --grid")
        user_sets.append((key.strip(), value))
    if args.threads is not None and args.threads < 1:
        parser.error("--threads must be >= 1")

    scene_file = repo_path(args.scene)
    try:
        scene = tomllib.loads(scene_file.read_text())
    except OSError as e:
        sys.exit(f"calibrate: cannot read the scene: {e}")
    except tomllib.TOMLDecodeError as e:
        sys.exit(f"calibrate: {scene_file}: {e}")
    runs_dir = repo_path(args.runs)
    out_file = repo_path(args.out)
    binary = orthopd_binary()
    if not os.access(binary, os.X_OK):
        sys.exit(f"calibrate: {binary} is not built (cmake --build build --target orthopd)")

    warn = set()
    scene_shown = in_doc(scene_file, warn)
    extra = [f"{k}={v}" for k, v in user_sets]
    damage_at = damage_times(scene, user_sets)
    damage_set = None
    if damage_at is not None:
        damage_set = "metrics.damage_at=[" + ",".join(repr(float(t)) for t in damage_at) + "]"
        extra.append(damage_set)
        print(f"calibrate: running with {damage_set} (the damage times beyond time.end "
              "dropped, 11.3 us added within it)")

    results = []
    for k, (mode, velocity, ramp) in enumerate(grid, 1):
        tag = tag_of(mode, velocity, ramp)
        folder = runs_dir / tag
        sets = extra + [f"loading.mode={mode}", f"loading.velocity={velocity!r}",
                        f"loading.ramp={ramp!r}"]
        signature = {"scene": str(scene_file.resolve()), "sets": sets}
        stamp = folder / "calibrate.json"
        metrics = read_complete_metrics(folder) if args.reuse else None
        if metrics is not None:
            try:
                same = json.loads(stamp.read_text()) == signature
            except (OSError, json.JSONDecodeError):
                same = False
            if not same:
                print(f"[{k}/{len(grid)}] {tag}: made with other settings, running it again")
                metrics = None
        reused = metrics is not None
        if not reused:
            folder.parent.mkdir(parents=True, exist_ok=True)
            stamp.unlink(missing_ok=True)
            log_path = folder.parent / (folder.name + ".log")  # OrthoPD writes only into a folder of its own
            cmd = [str(binary), "run", shown(scene_file), "--out", shown(folder)]
            if args.threads:
                cmd += ["--threads", str(args.threads)]
            for s in sets:
                cmd += ["--set", s]
            with open(log_path, "w") as log:
                rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT,
                                    cwd=REPO).returncode
            if rc != 0:
                tail = log_path.read_text().strip().splitlines()[-5:]
                print(f"[{k}/{len(grid)}] {tag}: FAILED (exit {rc}); {log_path}:",
                      file=sys.stderr)
                for line in tail:
                    print(f"    {line}", file=sys.stderr)
                return rc
            metrics = read_complete_metrics(folder)
            if metrics is None:
                print(f"[{k}/{len(grid)}] {tag}: the run wrote no complete metrics.json",
                      file=sys.stderr)
                return 1
            stamp.write_text(json.dumps(signature, indent=2) + "\n")
        score, terms, n = score_of(metrics)
        results.append({"tag": tag, "mode": mode, "velocity": velocity, "ramp": ramp,
                        "sets": sets, "folder": folder, "metrics": metrics, "score": score,
                        "terms": terms, "n": n})
        print(f"[{k}/{len(grid)}] {tag}: {'reused' if reused else 'ran'}: t_init_flaw "
              f"{with_unit(metrics.get('t_init_flaw'))}, t_fail "
              f"{with_unit(metrics.get('t_fail'))}, N(11.3 us) "
              f"{'not sampled' if n is None else n}, score {score:.3f}")

    results.sort(key=lambda r: (r["score"], r["tag"]))
    lines = page(args, results, scene_shown, runs_dir, user_sets, damage_set, warn)
    write_atomic(out_file, "\n".join(lines).rstrip() + "\n")
    for path in sorted(warn):
        print(f"calibrate: warning: the page names {path}, outside the repository",
              file=sys.stderr)
    print(f"calibrate: wrote {out_file}; best: {results[0]['tag']} "
          f"(score {results[0]['score']:.3f})")
    return 0


def page(args, results, scene_shown, runs_dir, user_sets, damage_set, warn):
    regenerate = ["python3", "tools/calibrate.py"]
    if args.scene != "scenes/concrete-iso.toml":
        regenerate += ["--scene", scene_shown]
    if args.grid != "default":
        regenerate += ["--grid", args.grid]
    if args.runs != "runs/calibrate":
        regenerate += ["--runs", in_doc(runs_dir, warn)]
    for k, v in user_sets:
        regenerate += ["--set", f"{k}={v}"]
    if args.out != "docs/calibration.md":
        regenerate += ["--out", in_doc(repo_path(args.out), warn)]

    revisions = sorted({f"`{r['metrics'].get('revision')}` (version "
                        f"{r['metrics'].get('version')})" for r in results})
    ends = sorted({us(r["metrics"].get("t_end")) for r in results})
    out = ["# Loading calibration", "",
           "<!-- Generated by tools/calibrate.py: do not edit by hand. -->", "",
           f"Generated by `tools/calibrate.py` from the runs in `{in_doc(runs_dir, warn)}/`; "
           f"regenerate with `{shlex.join(regenerate)}` (add `--reuse` to keep finished runs, "
           "`--threads N` to choose the threads).", "",
           f"Scene `{scene_shown}`, revision {', '.join(revisions)}, runs to "
           f"{', '.join(ends)} us."]
    if user_sets or damage_set is not None:
        sets = [f"`--set {k}={v}`" for k, v in user_sets]
        if damage_set is not None:
            sets.append(f"`--set {damage_set}` (the damage times beyond time.end dropped, "
                         "11.3 us added within it)")
        out.append("Every run also has " + ", ".join(sets) + ".")
    out += ["", "## Targets", "",
            f"The paper's {TARGET_SCENE} (`PAPER` in tools/orthopd_tools/paper.py):", ""]
    out += table(["quantity", "paper", "source", "OrthoPD metric"],
                 [("crack initiation", f"{TARGET['start'][0] / US:.2f} us", TARGET["start"][1],
                   "t_init_flaw"),
                  ("failure", f"{TARGET['fail'][0] / US:.2f} us", TARGET["fail"][1], "t_fail"),
                  ("damage points at 11.3 us", str(TARGET["n_11_3"][0]), TARGET["n_11_3"][1],
                   "damage_points_at")])
    out += ["",
            f"score = \\|t_init_flaw - {TARGET['start'][0] / US:g} us\\| / "
            f"{TARGET['start'][0] / US:g} us + \\|t_fail - {TARGET['fail'][0] / US:g} us\\| / "
            f"{TARGET['fail'][0] / US:g} us + \\|N - {TARGET['n_11_3'][0]}\\| / "
            f"{TARGET['n_11_3'][0]}; a metric that never happened (or was not sampled) adds 1. "
            "0 is a perfect match.", "",
            "## Grid, best first", ""]
    rows = []
    for rank, r in enumerate(results, 1):
        m = r["metrics"]
        rows.append((rank, r["mode"], f"{r['velocity']:g}", f"{r['ramp'] / US:g}",
                     diff_time(m.get("t_init_flaw"), TARGET["start"][0]),
                     diff_time(m.get("t_fail"), TARGET["fail"][0]),
                     diff_count(r["n"], TARGET["n_11_3"][0]),
                     " + ".join(f"{t:.3f}" for t in r["terms"]), f"{r['score']:.3f}",
                     f"`{r['tag']}`"))
    out += table(["rank", "mode", "velocity (m/s)", "ramp (us)", "t_init_flaw (us)",
                  "t_fail (us)", "N(11.3 us)", "terms (init + fail + N)", "score", "run"], rows)
    best = results[0]
    command = ["build/orthopd", "run", scene_shown, "--out",
               in_doc(best["folder"], warn)]
    for s in best["sets"]:
        command += ["--set", s]
    out += ["", "## Best loading", "",
            f"**{best['mode']}, {best['velocity']:g} m/s each grip, ramp "
            f"{best['ramp'] / US:g} us**: score {best['score']:.3f}. Reproduce it with", "",
            "```sh", shlex.join(command), "```", ""]
    return out


if __name__ == "__main__":
    sys.exit(main())
