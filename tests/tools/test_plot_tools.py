"""tools/plot_runs.py and tools/montage.py on a run of the fixture: the files they write,
the montage's pixels (pasted, not resampled), the GIF's frames, the MP4 when ffmpeg is
there (else the message), and the plots' arguments (orthopd_tools.plotting) and Eq. 30
(orthopd_tools.paper).

    python3 test_plot_tools.py ORTHOPD FIXTURE REPO
"""

import math
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

from common import Checks, run_fixture


def tool(repo, name, *args):
    r = subprocess.run([sys.executable, str(Path(repo) / "tools" / name), *map(str, args)],
                       capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


def main(orthopd, fixture, repo):
    c = Checks()
    sys.path.insert(0, str(Path(repo) / "tools"))
    from orthopd_tools import paper, plotting, runs
    from orthopd_tools.plotting import plt

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        run = run_fixture(orthopd, fixture, tmp / "run")
        other = run_fixture(orthopd, fixture, tmp / "other", ["--set", "loading.velocity=25.0"])

        for kind in ("damage", "force"):
            rc, out = tool(repo, "plot_runs.py", kind, run, other, "--out", tmp / f"{kind}.png")
            c.check(rc == 0 and (tmp / f"{kind}.png").is_file(), f"plot_runs {kind}: {out}")
        rc, out = tool(repo, "plot_runs.py", "snapshot", run, "--time", "2.4e-6", "--out", tmp / "snap.png")
        c.check(rc == 0 and "wrote" in out, f"plot_runs snapshot: {out}")
        rc, out = tool(repo, "plot_runs.py", "damage", tmp / "nothing", "--out", tmp / "x.png")
        c.check(rc == 1 and "series.csv: missing" in out and not (tmp / "x.png").exists(), f"missing run: {out}")
        # Curves are the runs' own series: the plotted points are series.csv's.
        fig, ax = plt.subplots()
        plotting.plot_damage_points(ax, [run])
        s = runs.read_series(run)
        c.check(list(ax.lines[0].get_ydata()) == s["damage_points"], "damage curve = series.csv")
        plt.close(fig)

        # Montage: 3 frames in 2 columns, pixels copied exactly.
        rc, out = tool(repo, "montage.py", run, "--out", tmp / "m.png", "--columns", "2", "--gif", tmp / "a.gif",
                       "--mp4", tmp / "a.mp4")
        c.check(rc == 0, f"montage: {out}")
        frames = sorted((run / "images").glob("damage-*.png"))
        first = Image.open(frames[0])
        m = Image.open(tmp / "m.png")
        c.check(m.size == (2 * first.width + 6, 2 * first.height + 6), f"montage size {m.size}")
        c.check(m.convert("RGB").crop((0, 0, first.width, first.height)).tobytes() == first.convert("RGB").tobytes(),
                "first frame pasted pixel for pixel")
        gif = Image.open(tmp / "a.gif")
        c.check(getattr(gif, "n_frames", 1) == len(frames), "one GIF frame per image")
        if shutil.which("ffmpeg"):
            c.check((tmp / "a.mp4").is_file() and (tmp / "a.mp4").stat().st_size > 0, "MP4 written")
        else:
            print("ffmpeg is not installed: the MP4 part is checked for its message only")
            c.check("ffmpeg is not installed" in out and not (tmp / "a.mp4").exists(), "MP4 skipped with a message")

    # Hooks. Eq. 30 for the paper's beam (L = 1.2 m, H = 0.3 m, h = 1 m, E = 19 GPa, nu = 1/3)
    # at F = 1 kN, by hand: I = 2.25e-3 m^4, L^3/(3EI) = 1.3474e-8 m/N; G = 7.125 GPa,
    # L/(kappa G A) = 1.2/(2/3 * 7.125e9 * 0.3) = 8.421e-10 m/N; sum * 1e3 N = 1.4316e-5 m.
    u = paper.beam_deflection_eq30(1e3, 1.2, 0.3, 1.0, 19e9)
    c.check(math.isclose(u, 1.4316e-5, rel_tol=1e-4), f"Eq. 30 deflection {u}")
    fig, ax = plt.subplots()
    try:
        plotting.plot_beam_load_deflection(ax, [], [], "empty")
        c.check(False, "the beam hook refuses empty data")
    except ValueError:
        c.check(True, "")
    try:
        plotting.plot_error_vs_wall_time(ax, [{"label": "x", "wall_s": 1.0, "error": 0.0}])
        c.check(False, "the error hook refuses a zero error on log axes")
    except ValueError:
        c.check(True, "")
    plt.close(fig)

    # Fig. 7 from a quasi-static run (the paper's beam at dx = 20 mm, two increments): the
    # plotted points are load_deflection.csv's, and its Eq. 30 column is this file's Eq. 30.
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scene = Path(repo) / "scenes" / "quasi-static" / "beam-improved.toml"
        cmd = [orthopd, "run", str(scene), "--out", str(tmp / "beam"), "--threads", "1",
               "--set", "lattice.dx=0.02", "--set", "quasi_static.load_step=5e3"]
        r = subprocess.run(cmd, capture_output=True, text=True)
        c.check(r.returncode == 0, f"beam run: {r.stdout}{r.stderr}")
        rc, out = tool(repo, "plot_runs.py", "beam", tmp / "beam", "--out", tmp / "fig7.png")
        c.check(rc == 0 and (tmp / "fig7.png").is_file(), f"plot_runs beam: {out}")
        cols, _ = runs.read_load_deflection(tmp / "beam")
        c.check(cols["load_N"] == [5e3, 1e4], f"two increments: {cols['load_N']}")
        for f, eq in zip(cols["load_N"], cols["eq30_m"]):
            u = paper.beam_deflection_eq30(f, 1.2, 0.3, 1.0, 19e9)
            c.check(math.isclose(eq, u, rel_tol=1e-9), f"Eq. 30 in the CSV {eq} against {u}")
        fig, ax = plt.subplots()
        plotting.plot_beam_runs(ax, [tmp / "beam"])
        c.check(list(ax.lines[0].get_xdata()) == [d * 1e3 for d in cols["deflection_m"]], "beam curve = CSV")
        plt.close(fig)
        rc, out = tool(repo, "plot_runs.py", "beam", tmp / "nothing", "--out", tmp / "x.png")
        c.check(rc == 1 and "load_deflection.csv: missing" in out, f"missing beam run: {out}")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
