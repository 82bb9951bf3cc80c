#!/usr/bin/python3
"""Writes docs/gallery.md: OrthoPD's damage images of each paper case at the paper's figure
times, beside what the paper's figures show.

    python3 tools/make_gallery.py [--runs runs/gallery] [--threads N] [--skip-runs]

Runs every scene in scenes/ (their [output] image_at holds the paper's figure times) into
RUNS/<scene> with small images and no field file, then makes one montage per paper figure
in docs/gallery/ (tools/montage.py), Fig. 20 from the runs' series (tools/plot_runs.py),
and the page. Every OrthoPD number on the page is read from the runs' metrics.json; the
paper's numbers come from PAPER in tools/orthopd_tools/paper.py. `bash tools/make-gallery.sh`
builds the solver first and calls this with Debian's python3.
"""

import argparse
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from PIL import Image

from orthopd_tools import images as montages
from orthopd_tools import paper, plotting, runs as run_files
from orthopd_tools.markdown import table, write_atomic
from orthopd_tools.repo import REPO, display_path as rel, repo_path

US = paper.US
PLATE_PIXELS = 400  # width of a plate in the gallery: the pages stay a few hundred kB

# The paper's figures: number, scenes (one frame per image time of each), the caption as
# printed, and what the text around it says the figure shows (paraphrased).
FIGURES = [
    ("9", ["plate-crack-0"],
     "Experimental and PD simulation results of the tensile failure of a plate with fractures "
     "(θ = 0°). (a) 5.5 µs; (b) 8 µs; (c) 14 µs; (d) Experimental results [38].",
     "The crack starts at the tips of the pre-existing crack at 5.5 µs and extends to both ends of "
     "the specimen along the fibers (θ = 0°, the load axis), reaching the boundary at 14 µs (sec. 5.2)."),
    ("10", ["plate-crack-45"],
     "Experimental and PD simulation results of the tensile failure of a plate with fractures "
     "(θ = 45°). (a) 11 µs; (b) 12.5 µs; (c) 15.3 µs; (d) Experimental results [38].",
     "The crack starts at the tips of the pre-existing crack at 11 µs and runs along the fibers (45°) "
     "to the boundary at 15.3 µs (sec. 5.2)."),
    ("11", ["plate-hole-0"],
     "Experimental and PD simulation results of the tensile failure of a plate with holes "
     "(θ = 0°). (a) 5.5 µs; (b) 8 µs; (c) 15 µs; (d) Experimental results [38].",
     "Cracks start at the upper and lower ends of the hole at 5.5 µs and extend along the fibers "
     "to both ends of the specimen, which is damaged through at 15 µs (sec. 5.2)."),
    ("12", ["plate-hole-45"],
     "Experimental and PD simulation results of the tensile failure of a plate with holes "
     "(θ = 45°). (a) 12 µs; (b) 13.5 µs; (c) 15.3 µs; (d) Experimental results [38].",
     "Cracks start at the upper and lower ends of the hole at 12 µs and extend along the fibers "
     "(45°) until the specimen fails at 15.3 µs (sec. 5.2)."),
    ("14", ["concrete-iso"],
     "Crack propagation process of a homogeneous isotropic plate with flaws. (a) 8.8 μs; (b) 9.1 μs; "
     "(c) 9.5 μs; (d) 10.6 μs; (e) 11.3 μs.",
     "Tensile cracks start at 8.8 µs at the left and right ends of the two pre-existing cracks and on "
     "both sides of the hole; at 9.1 µs clear cracks grow beside the hole's horizontal centreline and "
     "between the pre-existing cracks and the plate's left and right ends, perpendicular to the load; "
     "at 9.5 µs they join the cracks from the ends; at 10.6 µs secondary cracks start in the middle "
     "of the pre-existing cracks and join the hole's cracks at 11.3 µs: the specimen is destroyed "
     "(sec. 6.1)."),
    ("15", ["concrete-iso-m10", "concrete-iso-m20", "concrete-iso-m30"],
     "Failure modes of heterogeneous isotropic plates with flaws. (a) m = 10, 10.1 µs; "
     "(b) m = 20, 11.3 µs; (c) m = 30, 11.3 µs.",
     "With m = 10 many irregular tensile cracks with high local damage appear near the upper and lower "
     "(loaded) ends and join much earlier than the centreline cracks; with m = 20 irregular cracks "
     "appear beside the left end's centreline and below the right end's; with m = 30 only the upper "
     "right end cracks besides the centreline. The more heterogeneous, the earlier the failure; the "
     "mode stays tensile (sec. 6.1)."),
    ("16", ["concrete-0"],
     "Crack propagation process of a homogeneous plate with flaws when the fiber bond was 0°. "
     "(a) 7.5 µs; (b) 13.5 µs; (c) 19.9 µs.",
     "The ends of the pre-existing cracks crack first, extending to both sides at 7.5 µs; cracks start "
     "at the upper and lower sides of the hole at 13.5 µs; at 19.9 µs the crack below the two "
     "pre-existing cracks runs inward to the hole and outward to both ends: the specimen fails "
     "(sec. 6.2)."),
    ("17", ["concrete-0-m10", "concrete-0-m20", "concrete-0-m30"],
     "Failure modes of the heterogeneous plate with flaws when the fiber bond was 0°. "
     "(a) m = 10, 14.8 µs; (b) m = 20, 18.8 µs; (c) m = 30, 19.6 µs.",
     "With m = 10 shear cracks with severe local damage start at the upper and lower ends of the "
     "hole's vertical centreline and reach the end of the specimen at 14.8 µs; with m = 20 shear and "
     "tensile cracks reach the ends almost together at 18.8 µs; with m = 30 the shear crack is slower "
     "and the failure stays tensile (sec. 6.2)."),
    ("18", ["concrete-45"],
     "Crack propagation process of the homogeneous plate with flaws when the fiber bond was 45°. "
     "(a) 7.5 µs; (b) 11.0 µs; (c) 12.8 µs.",
     "At 7.5 µs cracks along the fibers appear at the ends of the pre-existing cracks and at the "
     "bottom-left and top-right corners; at 11 µs also at the lower and upper ends of the hole's "
     "vertical centreline and at the loaded ends; at 12.8 µs the cracks nearest the left and right "
     "ends reach them: failure. All cracks are symmetric and run strictly along the fibers (sec. 6.3)."),
    ("19", ["concrete-45-m10", "concrete-45-m20", "concrete-45-m30"],
     "Failure modes of a heterogeneous plate with flaws when the fiber bond was 45°. "
     "(a) m = 10, 12.2 µs; (b) m = 20, 12.8 µs; (c) m = 30, 12.8 µs.",
     "With m = 10 the inclined cracks of the homogeneous plate appear too, but local damage in the "
     "middle and between the cracks above and below the hole joins them into a complete fracture "
     "before the inclined cracks reach the ends; with m = 20 and 30 the failure mode is that of the "
     "homogeneous plate (sec. 6.3)."),
]

FIG20_CAPTION = "Curve of the change in damage degree. (a) Isotropy; (b) 0° fiber bond; (c) 45° fiber bond."
FIG20_TEXT = ("The number of damage points (local damage above 0.5) from the start of loading to failure; at "
              "11.3 µs the isotropic plates have 1330 (homogeneous), 3800, 1920 and 1740 (m = 10, 20, 30); "
              "with 0° fibers and m = 10 the plate fractures first, at 14.8 µs (sec. 6.4).")


def scene_scale(scene_file):
    """Pixels per lattice spacing that make the plate about PLATE_PIXELS wide."""
    s = tomllib.loads(Path(scene_file).read_text())
    nx = round(s["plate"]["width"] / s["lattice"]["dx"])
    return max(1, round(PLATE_PIXELS / nx))


def run_scenes(names, runs, solver, threads):
    for k, name in enumerate(names, 1):
        scene = REPO / "scenes" / f"{name}.toml"
        out = runs / name
        log_path = runs / f"{name}.log"  # beside the run folder: OrthoPD writes only into a folder of its own
        runs.mkdir(parents=True, exist_ok=True)
        cmd = [str(solver), "run", str(scene), "--out", str(out), "--no-fields",
               "--set", f"output.image_scale={scene_scale(scene)}"]
        if threads:
            cmd += ["--threads", str(threads)]
        start = time.time()
        with log_path.open("w") as log:
            rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
        if rc != 0:
            raise SystemExit(f"make_gallery: {name} failed (exit {rc}), see {rel(log_path)}")
        print(f"[{k}/{len(names)}] {name}: {time.time() - start:.0f} s", flush=True)


def load(runs, name):
    """metrics.json and scene.toml of a gallery run; a run that is missing or incomplete stops the page."""
    folder = runs / name
    m = run_files.read_metrics(folder)
    if m is None or m.get("complete") is not True:
        raise SystemExit(f"make_gallery: {rel(folder)}: no complete run (run without --skip-runs)")
    return m, run_files.read_scene(folder)


def us(t):
    return "never" if t is None else f"{t / US:.1f} µs"


def frames(runs, name):
    found = sorted((runs / name / "images").glob("damage-*.png"))
    if not found:
        raise SystemExit(f"make_gallery: {rel(runs / name)}: no images (the scene's [output] image_at?)")
    return found


FACT_HEADER = ["run", "starts at a flaw", "reaches an edge", "fails", "damage points at 11.3 µs", "crack direction"]


def facts(name, m, scene):
    """One table row: what OrthoPD's run measured, the paper's number in brackets where it
    gives one (paper.PAPER)."""
    paper_values = paper.PAPER.get(name, {})

    def versus(value, key):
        cell = us(value)
        if key in paper_values:
            cell += f" (paper {us(paper_values[key][0])})"
        return cell

    n = paper.damage_points_at(m, paper.DAMAGE_AT)
    count = "not sampled" if n is None else str(n)
    if n is not None and "n_11_3" in paper_values:
        count += f" (paper {paper_values['n_11_3'][0]})"
    path = m["crack_path"]
    _, want = paper.expectation(scene)
    what = "perpendicular to the load" if paper.theta_of(scene) is None else "the fibers"
    off = paper.angle_between(path["direction_deg"], want)
    verdict = ("along " if what == "the fibers" else "") + what
    if off > paper.ALONG_TOLERANCE_DEG:
        verdict = "not " + verdict
    direction = f"{path['direction_deg']:.0f}° from +x: {verdict} ({off:.0f}° off)"
    return [name, versus(m["t_init_flaw"], "start"), versus(m["t_edge"], "edge"), versus(m["t_fail"], "fail"),
            count, direction]


def frame_notes(name, m, times):
    """How the frames relate to what OrthoPD's run measured."""
    notes = []
    interval = m["sampling_interval"]
    if m["t_init"] is not None and (m["t_init_flaw"] is None or m["t_init"] < m["t_init_flaw"] - 0.5 * interval):
        notes.append(f"Damage points appear first away from the flaws (t_init = {us(m['t_init'])}), "
                     f"{'and never within delta of one' if m['t_init_flaw'] is None else 'before any within delta of one'}.")
    t_fail, last = m["t_fail"], max(times)
    if t_fail is None:
        notes.append(f"OrthoPD's {name} does not fail before the end of its run ({us(m['t_end'])}): no band of "
                     f"damage points separates the grips in any frame.")
    elif t_fail > last + 0.5 * interval:
        notes.append(f"OrthoPD's {name} fails at {us(t_fail)}, after the last frame ({us(last)}): the frames show "
                     f"it before its cracks cut it through.")
    else:
        notes.append(f"OrthoPD's {name} fails at {us(t_fail)}, at or before the last frame ({us(last)}).")
    return notes


def build_page(runs, out_dir, page):
    out_dir.mkdir(parents=True, exist_ok=True)
    for old in out_dir.glob("*.png"):
        old.unlink()  # only this page's images live here
    revisions = set()
    lines = [
        "# Gallery: OrthoPD's damage images at the paper's figure times",
        "",
        "<!-- Generated by tools/make_gallery.py: do not edit by hand. -->",
        "",
        "Generated by `bash tools/make-gallery.sh` (runs every scene in `scenes/`, about 10 minutes on 2 "
        "cores, then writes this page and `docs/gallery/`). Each scene's `[output] image_at` holds the "
        "times of the paper's figure of that case; the images are the solver's own damage maps "
        "(`images/damage-*.png` in a run folder), pasted side by side by `tools/montage.py`. Damage "
        "phi of each point from pale (0, intact) to black (1, every bond broken); blue outlines are the "
        "holes and pre-existing cracks; below each frame the count of damage points (phi > 0.5).",
        "",
        "How OrthoPD differs from the paper, in general (numbers: [results.md](results.md)): the paper's "
        "load (\"0.03 mm/s\") is read as a grip speed calibrated once per section "
        "([model.md](model.md), section 11): an edge velocity of 33 m/s per grip with a 0.5 µs ramp, "
        "calibrated on concrete-iso alone, for section 6, and a strain-rate start at 57.5 m/s per grip, "
        "calibrated on plate-crack-0 alone, for section 5.2; every other case runs its section's "
        "loading unchanged, so its crack times are results, not fits. The paper's figures "
        "are its own renderings (and, for section 5.2, photographs of the experiments, panel (d)), "
        "which this page does not reproduce; below each figure are the paper's caption and what its "
        "text says the figure shows, then OrthoPD's frames at the same times and what OrthoPD's run "
        "measured. The crack direction there is one number for all the bonds broken by stretch "
        "(`crack_path` in metrics.json): where cracks of several directions coexist, it lies between "
        "them; the frames show which.",
        "",
    ]
    for fig, names, caption, text in FIGURES:
        runs_of = {n: load(runs, n) for n in names}
        for m, _ in runs_of.values():
            revisions.add(m["revision"])
        paths = [p for n in names for p in frames(runs, n)]
        image_name = f"fig{fig}-{names[0] if len(names) == 1 else names[0].rsplit('-', 1)[0] + '-m'}.png"
        images = [Image.open(p) for p in paths]
        montages.save_atomic(montages.montage(images, 3), out_dir / image_name, optimize=True)
        times = {n: [float(t) for t in runs_of[n][1]["output"]["image_at"]] for n in names}
        lines += [f"## Fig. {fig}: {', '.join(names)}", "",
                  f"> **Figure {fig}.** {caption}", ">", f"> The paper: {text}", "",
                  f"![OrthoPD: {', '.join(names)} at the times of the paper's Fig. {fig}]"
                  f"({rel(out_dir / image_name).removeprefix('docs/')})", "",
                  "OrthoPD's runs (times of the metrics of [model.md](model.md) section 13, crack direction when it fails "
                  "or at the end):", ""]
        lines += table(FACT_HEADER, [facts(n, *runs_of[n]) for n in names])
        lines.append("")
        for n in names:
            prefix = f"{n}: " if len(names) > 1 else ""
            lines += [f"- {prefix}{note}" for note in frame_notes(n, runs_of[n][0], times[n])]
        lines.append("")

    fig20 = out_dir / "fig20-damage-points.png"
    missing = plotting.plot_fig20(runs, fig20)
    if missing:
        raise SystemExit(f"make_gallery: Fig. 20: no runs for {', '.join(missing)}")
    lines += ["## Fig. 20: damage points against time", "",
              f"> **Figure 20.** {FIG20_CAPTION}", ">", f"> The paper: {FIG20_TEXT}", "",
              f"![OrthoPD: damage points against time, as the paper's Fig. 20]"
              f"({rel(fig20).removeprefix('docs/')})", "",
              "OrthoPD's curves from each run's `series.csv` (`tools/plot_runs.py fig20`); crosses: the "
              "paper's counts at 11.3 µs; dotted lines: OrthoPD's t_fail of the run of that colour.", ""]
    rev = ", ".join(f"`{r}`" for r in sorted(revisions))
    lines += ["## Source", "",
              f"Runs: revision {rev}; folders `{rel(runs)}/<scene>` (not committed). Images: "
              f"`{rel(out_dir)}/`, {sum(p.stat().st_size for p in out_dir.glob('*.png')) // 1024} kB in all.", ""]
    write_atomic(page, "\n".join(lines))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--runs", default="runs/gallery", help="folder of the gallery's runs")
    p.add_argument("--threads", type=int, default=0, help="OpenMP threads of each run (default: all)")
    p.add_argument("--skip-runs", action="store_true", help="use the runs already in --runs")
    p.add_argument("--out", default="docs/gallery.md")
    p.add_argument("--images", default="docs/gallery")
    a = p.parse_args(argv)
    runs = repo_path(a.runs)
    names = [n for _, ns, _, _ in FIGURES for n in ns]
    if not a.skip_runs:
        solver = run_files.orthopd_binary()
        if not solver.is_file():
            raise SystemExit(f"make_gallery: {solver} is not built (bash tools/build.sh)")
        run_scenes(names, runs, solver, a.threads)
    page = repo_path(a.out)
    images = repo_path(a.images)
    build_page(runs, images, page)
    print(f"make_gallery: wrote {rel(page)} and {rel(images)}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
