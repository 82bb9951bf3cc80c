#!/usr/bin/python3
"""Plots of OrthoPD runs, read from the run folders' own files (series.csv, metrics.json,
fields.h5), with Debian's python3-matplotlib (and python3-h5py for fields.h5).

    tools/plot_runs.py damage RUN [RUN ...] --out damage.png     damage points against time (paper Fig. 20)
    tools/plot_runs.py force RUN [RUN ...] --out force.png       grip reaction force against time
    tools/plot_runs.py fig20 RUNS_DIR --out fig20.png            Fig. 20 (a, b, c) from RUNS_DIR/concrete-*
    tools/plot_runs.py snapshot RUN --time 11.3e-6 --out s.png   damage of one fields.h5 snapshot
    tools/plot_runs.py beam RUN [RUN ...] --out fig7.png         load against free-end deflection
                                                                 beside Eq. 30 (paper Fig. 7)

A RUN is a run folder (runs/concrete-iso). A run that did not complete (metrics.json
"complete": false, or no metrics.json) is plotted and labelled "(partial)".

A RUN of `beam` is the run folder of a quasi-static scene (scenes/quasi-static/), read from
its load_deflection.csv; Eq. 30 is drawn for the beam of its scene.toml.

The plots themselves are in orthopd_tools.plotting, which tools/study.py and
tools/make_gallery.py draw with too.
"""

import argparse
import sys

from orthopd_tools import plotting
from orthopd_tools.plotting import plt
from orthopd_tools.runs import RunError


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    for name in ("damage", "force"):
        q = sub.add_parser(name)
        q.add_argument("runs", nargs="+", help="run folders")
        q.add_argument("--out", required=True, help="output image (.png, .svg, .pdf)")
        q.add_argument("--title", default="")
    q = sub.add_parser("fig20")
    q.add_argument("runs_dir", help="folder holding concrete-*/ run folders")
    q.add_argument("--out", required=True)
    q = sub.add_parser("beam")
    q.add_argument("runs", nargs="+", help="run folders of quasi-static scenes")
    q.add_argument("--out", required=True)
    q = sub.add_parser("snapshot")
    q.add_argument("run")
    q.add_argument("--time", type=float, required=True, help="s; the nearest snapshot is drawn")
    q.add_argument("--out", required=True)
    a = p.parse_args(argv)

    try:
        if a.command in ("damage", "force"):
            fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
            (plotting.plot_damage_points if a.command == "damage" else plotting.plot_grip_force)(ax, a.runs)
            ax.legend(fontsize=8)
            if a.title:
                ax.set_title(a.title)
            fig.tight_layout()
            plotting.save(fig, a.out)
        elif a.command == "fig20":
            missing = plotting.plot_fig20(a.runs_dir, a.out)
            if missing:
                print(f"plot_runs: fig20: no runs for {', '.join(missing)} in {a.runs_dir}", file=sys.stderr)
        elif a.command == "beam":
            fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=100)
            plotting.plot_beam_runs(ax, a.runs)
            fig.tight_layout()
            plotting.save(fig, a.out)
        else:
            fig, ax = plt.subplots(figsize=(7, 4.2), dpi=100)
            plotting.plot_snapshot(ax, a.run, a.time)
            fig.tight_layout()
            plotting.save(fig, a.out)
    except (RunError, OSError, KeyError, ValueError) as e:
        print(f"plot_runs: {e}", file=sys.stderr)
        return 1
    print(f"plot_runs: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
