#!/usr/bin/env python3
"""Writes docs/results.md: OrthoPD's runs of the paper's scenes beside the paper's numbers.

Reads runs/<scene>/metrics.json and runs/<scene>/scene.toml for every scene in scenes/ (a scene
the paper gives no values for, such as concrete-30, goes to the table "Scenes beyond the
paper" with OrthoPD's figures alone), plus
the alternative fiber-angle readings runs/concrete-0-from-load and runs/concrete-45-from-load
when they exist; the Weibull scenes' values come from their 32-seed ensembles
(docs/ensembles/summary.csv). The reasons of the differences from the paper read the runs'
series.csv and fields.h5 and docs/edge-damage/breaks.csv (tools/orthopd_tools/reasons.py).
Every OrthoPD number in the output comes from those files; the paper's numbers are PAPER in
tools/orthopd_tools/paper.py, each with the section and figure it comes from.

    python3 tools/make_results.py [--runs runs] [--out docs/results.md]
                                  [--ensembles docs/ensembles/summary.csv]
                                  [--breaks docs/edge-damage/breaks.csv]

Relative paths are taken from the repository root, wherever the script is started from.
The runs themselves are made by `bash tools/run-paper-scenes.sh`, which calls this script.
"""

import argparse
import json
import math
import sys
import tomllib

from orthopd_tools import reasons
from orthopd_tools.markdown import diff_count, diff_time, table, us, write_atomic
from orthopd_tools.paper import (ALONG_TOLERANCE_DEG, DAMAGE_AT, PAPER, PAPER_LABELS, US, angle_between,
                                 damage_points_at, expectation, theta_of)
from orthopd_tools.repo import display_path, repo_path, shown
from orthopd_tools.runs import RunError

# Scene groups of the report, in order; scenes in scenes/ that no group names go to "Other".
GROUPS = [
    ("Section 5.2: orthotropic plates (loaded along x)",
     ["plate-crack-0", "plate-crack-45", "plate-hole-0", "plate-hole-45"]),
    ("Section 6: isotropic concrete (loaded along y)",
     ["concrete-iso", "concrete-iso-m10", "concrete-iso-m20", "concrete-iso-m30"]),
    ("Section 6: 0 deg fibers",
     ["concrete-0", "concrete-0-m10", "concrete-0-m20", "concrete-0-m30"]),
    ("Section 6: 45 deg fibers",
     ["concrete-45", "concrete-45-m10", "concrete-45-m20", "concrete-45-m30"]),
]

# The checks of the section 5.2 plates, run by tools/run-paper-scenes.sh as `--set` values of
# each plate scene into runs/<plate><suffix>: suffix -> (overrides, what the check is, whether it
# is another reading of the paper). The longer run says whether a metric that never happened
# happens later; the section 6 loading is the other reading of the paper's "0.03 mm/s".
PLATE_CHECKS = {
    "-30us": ("time.end=30e-6", "the same loading run to 30 us", False),
    "-section6-loading": ("loading.mode=edge-velocity;loading.velocity=33.0;loading.ramp=5e-7;time.end=30e-6",
                          "the section 6 loading (edge velocity 33 m/s, 0.5 us ramp), to 30 us", True),
}

# The other reading of the section 6 fiber angle (measured from the load axis, +y): run by
# tools/run-paper-scenes.sh as `--set material.theta=...` of the base scene.
ALT_READINGS = {
    "concrete-0": ("concrete-0-from-load", 90.0),
    "concrete-45": ("concrete-45-from-load", 135.0),
}


def load_run(runs, name):
    """metrics.json and the resolved scene of runs/<name>; RunError when absent or incomplete."""
    folder = runs / name
    metrics_file = folder / "metrics.json"
    shown_file = shown(metrics_file)
    if not metrics_file.is_file():
        raise RunError(f"{shown_file} is missing "
                       f"(run: bash tools/run-paper-scenes.sh --only {name})")
    try:
        metrics = json.loads(metrics_file.read_text())
    except json.JSONDecodeError as e:
        raise RunError(f"{shown_file} is not valid JSON ({e})")
    if metrics.get("complete") is not True:
        raise RunError(f"{shown_file}: the run is not complete (complete = "
                       f"{json.dumps(metrics.get('complete'))}, status = "
                       f"{json.dumps(metrics.get('status'))}); run it again")
    scene_file = folder / "scene.toml"
    if not scene_file.is_file():
        raise RunError(f"{shown(scene_file)} is missing")
    try:
        scene = tomllib.loads(scene_file.read_text())
    except tomllib.TOMLDecodeError as e:
        raise RunError(f"{shown(scene_file)}: {e}")
    return {"name": name, "metrics": metrics, "scene": scene}


# ---- formatting -----------------------------------------------------------------------------

def paper_cell(name, key, fmt):
    entry = PAPER.get(name, {}).get(key)
    return "—" if entry is None else fmt(entry[0])


def orthopd_cell(name, key, value, kind):
    """OrthoPD's value, with the difference to the paper's when the paper gives one."""
    entry = PAPER.get(name, {}).get(key)
    if kind == "count":
        if entry is None:
            return "—" if value is None else str(value)
        return diff_count(value, entry[0])
    if entry is None:
        return us(value)
    return diff_time(value, entry[0])


# ---- the physics read from a run ------------------------------------------------------------

def verdict(run):
    path = run["metrics"].get("crack_path", {})
    if not path.get("broken_by_stretch"):
        return "no crack"
    _, expected = expectation(run["scene"])
    off = angle_between(path["direction_deg"], expected)
    word = "yes" if off <= ALONG_TOLERANCE_DEG else "no"
    return f"{word} ({off:.1f} deg off)"


def loading_of(run):
    scene = run["scene"]
    loading = scene.get("loading", {})
    return (loading.get("grips"), loading.get("mode"), loading.get("velocity"),
            loading.get("ramp"), loading.get("clamp_transverse"),
            scene.get("time", {}).get("end"))


# ---- sections -------------------------------------------------------------------------------

def header_section(runs_shown, all_runs):
    out = ["# OrthoPD against the paper's cases", "",
           "<!-- Generated by tools/make_results.py: do not edit by hand. -->",
           "",
           "Generated by `tools/make_results.py` from the runs' `metrics.json` and `scene.toml` in "
           f"`{runs_shown}/`; regenerate (all runs, then this page) with "
           "`bash tools/run-paper-scenes.sh`. The paper's numbers are the dict `PAPER` of "
           "`tools/orthopd_tools/paper.py`, each with its section and figure of Zhou et al. (2022); every OrthoPD "
           "number below is read from the run files.", ""]
    revisions = {}
    for run in all_runs:
        m = run["metrics"]
        revisions.setdefault((m.get("revision"), m.get("version")), []).append(run["name"])
    out.append("## Revision and loading")
    out.append("")
    if len(revisions) == 1:
        (rev, ver), names = next(iter(revisions.items()))
        out.append(f"All {len(names)} runs: revision `{rev}`, version {ver}.")
    else:
        out.append("The runs come from more than one revision:")
        out.append("")
        out += table(["revision", "version", "runs"],
                     [(f"`{rev}`", ver, ", ".join(names))
                      for (rev, ver), names in sorted(revisions.items(), key=str)])
    out.append("")
    loadings = {}
    for run in all_runs:
        loadings.setdefault(loading_of(run), []).append(run["name"])
    out.append("Loading, from each run's resolved `scene.toml` (`[loading]`, `time.end`):")
    out.append("")
    rows = []
    for (grips, mode, velocity, ramp, clamp, end), names in loadings.items():
        rows.append((grips, mode, "—" if velocity is None else f"{velocity:g}",
                     "—" if ramp is None else f"{ramp / US:g}",
                     "—" if clamp is None else str(clamp).lower(),
                     "—" if end is None else us(end), ", ".join(names)))
    out += table(["grips", "mode", "velocity (m/s, each grip)", "ramp (us)",
                  "clamp_transverse", "end (us)", "runs"], rows)
    out.append("")
    out.append("Each section's loading was chosen by calibrating on one of its scenes alone: section 6 "
               "on concrete-iso against the paper's initiation, failure and damage-point count, section 5.2 "
               "on plate-crack-0 against its initiation and the crack reaching the boundary "
               "([calibration.md](calibration.md), made by `python3 tools/calibrate.py`); every other scene "
               "of the section runs it unchanged. Why each mode, and how sensitive the choice is: "
               "[model.md](model.md), section 11. Differences from the paper below "
               "are results, not tuned away.")
    out.append("")
    return out


TIME_COLUMNS = ["scene", "start: paper", "t_init_flaw", "t_init", "boundary: paper", "t_edge",
                "failure: paper", "t_fail", "N(11.3 us): paper", "N(11.3 us)"]


def ensemble_cell(name, key, row):
    """A Weibull scene's ensemble: mean [95 % interval of the mean] (difference), seeds with the
    metric / seeds, and the share of the seeds where it never happened."""
    kind = "count" if reasons.is_count(key) else "time"
    mean = reasons.ensemble_value(row)
    fmt = (lambda v: f"{v:.0f}") if kind == "count" else us
    if mean is None:
        text = "never"
    else:
        shown_mean = round(mean) if kind == "count" else mean
        text = orthopd_cell(name, key, shown_mean, kind)
        text += f" [{fmt(reasons.stat(row, 'ci95_low'))}, {fmt(reasons.stat(row, 'ci95_high'))}]"
    text += f", {reasons.stat(row, 'n'):.0f}/{reasons.stat(row, 'seeds'):.0f}"
    never = reasons.stat(row, "never_share") or 0.0
    return text + (f", never {never * 100:.0f} %" if never > 0 else "")


def value_cell(run, key, ensemble):
    """OrthoPD's value of one of the paper's quantities: the ensemble's for a Weibull scene."""
    row = ensemble.get(reasons.METRICS[key][1])
    if row:
        return ensemble_cell(run["name"], key, row)
    kind = "count" if reasons.is_count(key) else "time"
    return orthopd_cell(run["name"], key, reasons.run_value(run["metrics"], key), kind)


def time_row(run, ensemble):
    name, m = run["name"], run["metrics"]
    return (name,
            paper_cell(name, "start", us), value_cell(run, "start", ensemble),
            us(m.get("t_init")),
            paper_cell(name, "edge", us), value_cell(run, "edge", ensemble),
            paper_cell(name, "fail", us), value_cell(run, "fail", ensemble),
            paper_cell(name, "n_11_3", str), value_cell(run, "n_11_3", ensemble))


def seed_one_note(names, runs_by_name, ensembles):
    """The seed-1 scene runs of the Weibull scenes whose rows come from ensembles."""
    parts = []
    for name in names:
        if name in ensembles:
            m = runs_by_name[name]["metrics"]
            parts.append(f"{name} t_init_flaw {us(m.get('t_init_flaw'))}, t_edge {us(m.get('t_edge'))}, "
                         f"t_fail {us(m.get('t_fail'))}, N(11.3 us) {damage_points_at(m, DAMAGE_AT)}")
    if not parts:
        return []
    return ["The m = 10, 20, 30 rows are the 32-seed ensembles of docs/ensembles/summary.csv "
            "([ensembles.md](ensembles.md)): mean [95 % interval of the mean] (difference of the mean), "
            "seeds that reached the metric / seeds, and the share that never did. The seed-1 scene runs "
            "(the crack-path and throughput tables below): " + "; ".join(parts) + ".", ""]


def times_section(groups, runs_by_name, ensembles):
    out = ["## Crack times and damage points", "",
           "Times in microseconds. OrthoPD's metrics ([model.md](model.md) section 13): `t_init_flaw` is the "
           "first rise of the damage points within delta of a flaw (the paper's \"crack starts at "
           "the flaw\"), `t_init` the same over the whole plate (damage at the grips can come "
           "first), `t_edge` when a damaged cluster from a flaw comes within delta of an outer "
           "edge (\"reaches the boundary\"), `t_fail` when no path of undamaged points joins the "
           "grips. In brackets: OrthoPD minus paper (us for times, percent for counts); \"never\": "
           "it did not happen before the end of the run; \"not sampled\": the run's "
           "`metrics.damage_at` does not include 11.3 us. Paper sources:", ""]
    for name, values in PAPER.items():
        parts = [f"{PAPER_LABELS[key]} {v[0] / US:g} us ({v[1]})" if key != "n_11_3"
                 else f"{v[0]} damage points at 11.3 us ({v[1]})" for key, v in values.items()]
        out.append(f"- {name}: " + "; ".join(parts))
    out.append("")
    for title, names in groups:
        out.append(f"### {title}")
        out.append("")
        out += table(TIME_COLUMNS, [time_row(runs_by_name[n], ensembles.get(n, {}).get("", {}))
                                    for n in names])
        out.append("")
        out += seed_one_note(names, runs_by_name, ensembles)
        for name in names:
            hole = PAPER.get(name, {}).get("hole")
            if hole:
                out.append(f"The paper also has cracks starting at the hole of {name} at "
                           f"{hole[0] / US:.2f} us ({hole[1]}); OrthoPD has no metric that tells "
                           "hole cracks from crack-tip cracks.")
                out.append("")
    return out


def path_row(run):
    p = run["metrics"].get("crack_path", {})
    text, _ = expectation(run["scene"])
    theta = theta_of(run["scene"])
    return (run["name"], "—" if theta is None else f"{theta:g}", us(p.get("at")),
            p.get("broken_by_stretch"), f"{p.get('direction_deg', 0.0):.1f}",
            f"{p.get('alignment', 0.0):.2f}", f"{p.get('damage_y_rms_m', 0.0) * 1e3:.2f}",
            f"{p.get('damage_x_rms_m', 0.0) * 1e3:.2f}", text, verdict(run))


def paths_section(groups, runs_by_name, alt_runs):
    out = ["## Crack paths", "",
           "From `crack_path` in metrics.json, taken at `t_fail` or at the end of the run: the "
           "crack direction (from +x, in [0, 180)) is perpendicular to the dominant direction of "
           "the bonds broken by stretch; alignment is 1 when all of them are parallel, 0 when "
           "they point every way; the rms values are the distances of the new damage points from "
           "y = 0 and x = 0. The paper: isotropic cracks run along the centreline, perpendicular "
           "to the load (sec. 6.1); with fibers they run along the fiber direction (sec. 5.2, "
           f"6.2, 6.3). Verdict: \"yes\" within {ALONG_TOLERANCE_DEG:g} deg of that direction. "
           "For the isotropic plates a crack on the centreline also has a small y rms, against "
           "the half-height of the plate.", ""]
    rows = [path_row(runs_by_name[n]) for _, names in groups for n in names]
    rows += [path_row(r) for r in alt_runs]
    out += table(["scene", "theta (deg)", "at (us)", "broken bonds", "direction (deg)",
                  "alignment", "y rms (mm)", "x rms (mm)", "expected", "along it?"], rows)
    out.append("")
    return out


def fiber_section(runs_by_name, alt_by_base, missing_alt):
    alt0, alt45 = ALT_READINGS["concrete-0"][1], ALT_READINGS["concrete-45"][1]
    out = ["## Fiber-angle reading", "",
           "The paper does not say how its section 6 fiber angle is measured against the load "
           "(its concrete plates are loaded along y). Its section 6.4 says that the 0 deg and "
           "45 deg fibers make 90 deg and 45 deg with the load: theta measured from +x, the "
           "reading of the scenes. The other reading measures theta from the load axis: 0 deg "
           f"fibers along the load (theta = {alt0:g} deg from +x), 45 deg fibers at 45 deg from "
           f"+y towards -x (theta = {alt45:g} deg from +x). 45 deg from +x is also 45 deg from "
           "+y, on the other side: the two 45 deg readings are mirror images, and they differ "
           "because the pre-existing cracks lie at +45 deg (parallel to the fibers in the "
           f"first reading, across them in the second). The second reading runs the base scene "
           "with " + ", ".join(f"`--set material.theta={theta!r}` into `{alt}`"
                               for alt, theta in ALT_READINGS.values()) +
           "; theta below is read from each run's `scene.toml`.", ""]
    for base in ALT_READINGS:
        out.append(f"### {base}")
        out.append("")
        if base not in runs_by_name:
            out.append(f"{base} is not among the runs.")
            out.append("")
            continue
        alt_name, _ = ALT_READINGS[base]
        if base in missing_alt:
            out.append(f"The run {alt_name} (theta from the load axis) is absent: run "
                       f"`bash tools/run-paper-scenes.sh --only {alt_name}`. Only the reading of "
                       "the scenes is shown.")
            out.append("")
        runs = [runs_by_name[base]] + ([alt_by_base[base]] if base in alt_by_base else [])
        header = ["quantity", "paper"] + [
            f"{r['name']}: theta = {theta_of(r['scene']):g} deg from +x" for r in runs]
        rows = []
        m = [r["metrics"] for r in runs]
        rows.append(["crack starts at the flaw (t_init_flaw, us)", paper_cell(base, "start", us)]
                    + [orthopd_cell(base, "start", x.get("t_init_flaw"), "time") for x in m])
        rows.append(["t_init (us)", "—"] + [us(x.get("t_init")) for x in m])
        rows.append(["reaches the boundary (t_edge, us)", paper_cell(base, "edge", us)]
                    + [orthopd_cell(base, "edge", x.get("t_edge"), "time") for x in m])
        rows.append(["failure (t_fail, us)", paper_cell(base, "fail", us)]
                    + [orthopd_cell(base, "fail", x.get("t_fail"), "time") for x in m])
        rows.append(["damage points at 11.3 us", paper_cell(base, "n_11_3", str)]
                    + [orthopd_cell(base, "n_11_3", damage_points_at(x, DAMAGE_AT), "count")
                       for x in m])
        rows.append(["crack direction (deg from +x)", "along the fibers"]
                    + [f"{x['crack_path']['direction_deg']:.1f}" for x in m])
        rows.append(["along its fibers?", "yes"] + [verdict(r) for r in runs])
        out += table(header, rows)
        out.append("")
    return out


def difference_rows(groups, src):
    """(scene, quantity, paper, OrthoPD, difference, checks, conclusion) of every difference."""
    rows = []
    for _, names in groups:
        for name in names:
            run = src.runs[name]
            ensemble = src.ensembles.get(name, {}).get("", {})
            for key, (paper, _) in PAPER.get(name, {}).items():
                if key not in reasons.METRICS:
                    continue
                row = ensemble.get(reasons.METRICS[key][1])
                value = reasons.ensemble_value(row) if row else reasons.run_value(run["metrics"], key)
                if not reasons.differs(key, value, paper):
                    continue
                checks = reasons.checks_of(name, key, paper, src)
                rows.append((name, PAPER_LABELS.get(key, "damage points at 11.3 us"),
                             reasons.shown(key, paper), reasons.shown(key, value),
                             reasons.gap(key, value, paper),
                             "<br>".join("- " + c.text for c in checks),
                             reasons.conclusion(key, paper, checks)))
    return rows


def differences_section(groups, src):
    out = ["## Differences and their reasons", "",
           "Every quantity of the paper that OrthoPD misses by more than one sample (0.1 us) for a time "
           "or 10 % for a count (the Weibull scenes: the ensemble mean), with the checks that show what "
           "would be needed to match, each computed from the run files by "
           "`tools/orthopd_tools/reasons.py`: for damage counts the time at which the count of "
           "`series.csv` reaches the paper's, the damage threshold that gives the paper's count in the "
           "`fields.h5` snapshot at 11.3 us, and the points damaged before the crack started at the "
           "flaw; for times the spread over the time steps of "
           "[edge-damage.md](edge-damage.md) (`docs/edge-damage/breaks.csv`); for both the other "
           "fiber-angle reading (the `-from-load` runs) and, for the Weibull scenes, the ensemble's "
           "interval and any other Weibull reading of docs/ensembles/summary.csv. The last column says "
           "which check, if any, reproduces the paper's value.", ""]
    rows = difference_rows(groups, src)
    if not rows:
        return out + ["OrthoPD matches every number of the paper within one sample or 10 %.", ""]
    out += table(["scene", "quantity", "paper", "OrthoPD", "difference", "checks", "conclusion"], rows)
    out.append("")
    return out


BEYOND_COLUMNS = ["scene", "theta (deg)", "lattice.orientation", "t_init_flaw", "t_init", "t_edge", "t_fail",
                  "N(11.3 us)", "crack direction (deg)", "alignment", "along it?"]


def beyond_row(run):
    m, scene = run["metrics"], run["scene"]
    theta = theta_of(scene)
    p = m.get("crack_path", {})
    n = damage_points_at(m, DAMAGE_AT)
    return (run["name"], "—" if theta is None else f"{theta:g}",
            scene.get("lattice", {}).get("orientation", "axes"), us(m.get("t_init_flaw")), us(m.get("t_init")),
            us(m.get("t_edge")), us(m.get("t_fail")), "not sampled" if n is None else n,
            f"{p.get('direction_deg', 0.0):.1f}", f"{p.get('alignment', 0.0):.2f}", verdict(run))


def beyond_section(beyond_runs):
    """The scenes of scenes/ for which the paper gives no values: OrthoPD's figures alone."""
    if not beyond_runs:
        return []
    out = ["## Scenes beyond the paper", "",
           "Scenes of `scenes/` for which the paper gives no values (`PAPER` has none): OrthoPD's "
           "figures alone, with the metrics of the tables above (times in us; the crack direction from "
           f"`crack_path`, \"along it?\" within {ALONG_TOLERANCE_DEG:g} deg of the fibers or, isotropic, of "
           "the centreline). The fiber angle from 0 to 90 deg on the lattice turned with the fibers, and "
           "the two discretisations of the fibers at 0 and 45 deg: [fiber-angle.md](fiber-angle.md) "
           "(`python3 tools/fiber_sweep.py`).", ""]
    out += table(BEYOND_COLUMNS, [beyond_row(r) for r in beyond_runs])
    out.append("")
    return out


def throughput_section(all_runs):
    out = ["## Throughput", "",
           "Bond updates per second over the time loop (`bond_updates_per_s`), the time-loop "
           "and wall-clock seconds and the thread count, from metrics.json.", ""]
    rows = []
    for run in all_runs:
        m = run["metrics"]
        rows.append((run["name"], f"{m['bond_updates_per_s']:.3e}", f"{m['loop_s']:.1f}",
                     f"{m['wall_s']:.1f}", m["threads"], m["points"], m["bonds"], m["steps"]))
    out += table(["scene", "bond updates/s", "loop (s)", "wall (s)", "threads", "points",
                  "bonds", "steps"], rows)
    out.append("")
    return out


def plate_check_runs(runs, plates):
    """The PLATE_CHECKS runs that exist, by plate: [(run, what it is, whether a reading)]."""
    out = {}
    for plate in plates:
        for suffix, (_, what, reading) in PLATE_CHECKS.items():
            if (runs / (plate + suffix) / "metrics.json").is_file():
                out.setdefault(plate, []).append((load_run(runs, plate + suffix), what, reading))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Write docs/results.md from runs/<scene>/metrics.json "
                    "(relative paths are taken from the repository root).")
    parser.add_argument("--runs", default="runs", help="folder of the runs (default: runs)")
    parser.add_argument("--out", default="docs/results.md",
                        help="the page to write (default: docs/results.md)")
    parser.add_argument("--scenes", default="scenes",
                        help="folder of the scenes whose runs are required (default: scenes)")
    parser.add_argument("--ensembles", default="docs/ensembles/summary.csv",
                        help="the Weibull ensembles' summary (default: docs/ensembles/summary.csv)")
    parser.add_argument("--breaks", default="docs/edge-damage/breaks.csv",
                        help="the time-step study of the first breaks (default: docs/edge-damage/breaks.csv)")
    args = parser.parse_args(argv)
    runs = repo_path(args.runs)
    out_file = repo_path(args.out)
    scene_dir = repo_path(args.scenes)

    names = sorted(p.stem for p in scene_dir.glob("*.toml"))
    if not names:
        sys.exit(f"make_results: no scenes in {shown(scene_dir)}/")
    grouped = {n for _, ns in GROUPS for n in ns}
    groups = [(title, [n for n in ns if n in names]) for title, ns in GROUPS]
    groups = [(t, ns) for t, ns in groups if ns]
    beyond = [n for n in names if n not in grouped and n not in PAPER]  # no paper values: their own table
    others = [n for n in names if n not in grouped and n in PAPER]
    if others:
        groups.append(("Other scenes", others))

    errors, runs_by_name = [], {}
    if not any((runs / name / "metrics.json").is_file() for name in names):
        print(f"make_results: no runs in {shown(runs)}/ "
              "(make them: bash tools/run-paper-scenes.sh)", file=sys.stderr)
        return 1
    for name in names:
        try:
            runs_by_name[name] = load_run(runs, name)
        except RunError as e:
            errors.append(str(e))
    alt_by_base, missing_alt = {}, []
    for base, (alt, theta) in ALT_READINGS.items():
        if base not in names:
            continue
        if not (runs / alt / "metrics.json").is_file():
            missing_alt.append(base)
            continue
        try:
            run = load_run(runs, alt)
        except RunError as e:
            errors.append(str(e))
            continue
        if theta_of(run["scene"]) is None or not math.isclose(theta_of(run["scene"]), theta):
            errors.append(f"{shown(runs / alt / 'scene.toml')}: material.theta is "
                          f"{theta_of(run['scene'])}, the reading from the load axis needs {theta:g}")
            continue
        alt_by_base[base] = run
    if errors:
        print("make_results: cannot write the results:", file=sys.stderr)
        for e in errors:
            print(f"  {e}", file=sys.stderr)
        return 1

    checks_by_base = plate_check_runs(runs, groups[0][1] if groups else [])
    beyond_runs = [runs_by_name[n] for n in beyond]
    all_runs = [runs_by_name[n] for _, ns in groups for n in ns] + list(alt_by_base.values()) + beyond_runs
    src = reasons.Sources(runs=runs_by_name, alt_runs=alt_by_base, check_runs=checks_by_base,
                          ensembles=reasons.read_summary(repo_path(args.ensembles)),
                          breaks=reasons.read_breaks(repo_path(args.breaks)), runs_dir=runs)
    lines = header_section(display_path(runs), all_runs)
    lines += times_section(groups, runs_by_name, src.ensembles)
    lines += differences_section(groups, src)
    lines += paths_section(groups, runs_by_name, list(alt_by_base.values()))
    lines += fiber_section(runs_by_name, alt_by_base, missing_alt)
    lines += beyond_section(beyond_runs)
    lines += throughput_section(all_runs)
    write_atomic(out_file, "\n".join(lines).rstrip() + "\n")
    print(f"make_results: wrote {shown(out_file)} ({len(all_runs)} runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
