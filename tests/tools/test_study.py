"""tools/study.py: the concrete series' substitute dx tiles the plate and keeps the scene's
dt/dx or below with a dt that divides the sampling interval; the cheapest-run choice; and a
quasi-static run read back as a row of the beam table (its error as metrics.json says, Eq. 30
over the free span as this file computes it); and the page it writes ends with the stability
matrix's section, from docs/stability.json (the page's one generator is this script); the
surface part: a small run with and without material.surface_correction read back as rows of
its tables, and the section of the page they make.

    python3 test_study.py ORTHOPD FIXTURE REPO
"""

import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks


def main(orthopd, fixture, repo):
    c = Checks()
    sys.path.insert(0, str(Path(repo) / "tools"))
    import study

    for requested in study.CONCRETE_DX_MM:
        dx, dt = study.concrete_dx(requested)
        nx, ny = 70e-3 / dx, 40e-3 / dx
        c.check(abs(nx - round(nx)) < 1e-9 * nx and abs(ny - round(ny)) < 1e-9 * ny, f"{requested}: dx = {dx} tiles the plate")
        c.check(abs(dx - requested * 1e-3) <= 0.011e-3, f"{requested}: dx = {dx} is the nearest tile")
        k = 1e-7 / dt
        c.check(abs(k - round(k)) < 1e-9 * k, f"{requested}: dt = {dt} divides 0.1 us")
        c.check(dt <= 1e-8 * dx / 0.2e-3 * (1 + 1e-12), f"{requested}: dt = {dt} keeps dt/dx at or below the scene's")
    c.check(study.concrete_dx(0.2) == (0.2e-3, 1e-8), f"0.2 mm is the scene as it is: {study.concrete_dx(0.2)}")

    rows = [{"wall_s": 3.0, "e": 0.01}, {"wall_s": 1.0, "e": -0.04}, {"wall_s": 2.0, "e": None}]
    c.check(study.cheapest(rows, lambda r: r["e"], 0.05)["wall_s"] == 1.0, "cheapest within 5 %")
    c.check(study.cheapest(rows, lambda r: r["e"], 0.02)["wall_s"] == 3.0, "cheapest within 2 %")
    c.check(study.cheapest(rows, lambda r: r["e"], 0.001) is None, "none within 0.1 %")

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "beam"
        scene = Path(repo) / "scenes" / "quasi-static" / "beam-improved.toml"
        wall = study.run(orthopd, scene, out, ["lattice.dx=0.02", "quasi_static.load_step=1e4"], 1, False)
        c.check(wall > 0 and (out / "study.json").is_file(), "study.json written")
        again = study.run(orthopd, scene, out, ["lattice.dx=0.02", "quasi_static.load_step=1e4"], 1, True)
        c.check(again == wall, "--reuse keeps the run of the same command")
        row = study.beam_row(out, "improved", 3, 20)
        c.check(row["points"] == 900 and row["force_evaluations"] > 0, f"row {row}")
        span = 1.2 - 3 * 0.02 - 0.01
        free = 1e4 * (span ** 3 / (3 * 19e9 * 0.3 ** 3 / 12) + span / (2 / 3 * 19e9 / (8 / 3) * 0.3))
        c.check(math.isclose(row["error_free_span"], (row["deflection_m"] - free) / free, rel_tol=1e-9),
                f"free-span error {row['error_free_span']}")
        c.check(math.isclose(row["error"], (row["deflection_m"] - row["eq30_m"]) / row["eq30_m"], rel_tol=1e-6),
                "error = (deflection - Eq. 30) / Eq. 30")
        surface(c, study, orthopd, fixture, scene, Path(tmp), row)
        bad = subprocess.run([sys.executable, str(Path(repo) / "tools" / "study.py"), "--report-only", "--runs",
                              str(Path(tmp) / "none"), "--docs", str(Path(tmp) / "docs")], capture_output=True, text=True)
        c.check(bad.returncode == 0 and "left out of the report" in bad.stderr, f"empty study: {bad.stderr}")
        from orthopd_tools.stability import accuracy_section
        page = (Path(tmp) / "docs" / "accuracy.md").read_text()
        section = accuracy_section(json.loads((Path(repo) / "docs" / "stability.json").read_text()))
        c.check(page.endswith("\n\n" + section) and page.count("## Stability") == 1,
                "accuracy.md ends with the stability matrix's section")
    return c.done()


def surface(c, study, orthopd, fixture, beam_scene, tmp, beam_row):
    """The surface part's rows: a crack run of the fixture with and without the correction,
    and the beam row above against the same beam with it."""
    cracks = []
    for correction in study.SURFACE_CORRECTIONS:
        out = tmp / f"crack-{correction}"
        study.run(orthopd, fixture, out, [] if correction == "none" else [study.SURFACE_SET], 1, False)
        cracks.append(study.crack_row(out, "small-crack", correction))
        metrics = json.loads((out / "metrics.json").read_text())
        r = cracks[-1]
        c.check(r["t_break"] == metrics["t_break"] and r["t_fail"] == metrics["t_fail"] and r["loop_s"] == metrics["loop_s"],
                f"{correction}: times as metrics.json says: {r}")
        c.check(r["where"] in ("grip", "free edge", "flaw", "interior")
                and math.isclose(r["where_x_mm"], metrics["t_break_where"][0] * 1e3), f"{correction}: where {r}")
        c.check(r["damage_at"] == " / ".join(f"{d['damage_points']} at {d['t'] * 1e6:g} us"
                                             for d in metrics["damage_points_at"]), f"damage points {r['damage_at']}")
    none, energy = cracks
    c.check((none["t_break"], none["t_init"], none["damage_at"]) != (energy["t_break"], energy["t_init"], energy["damage_at"]),
            f"the correction changes the fixture's crack: {none} {energy}")
    try:
        study.crack_row(tmp / "crack-none", "small-crack", "energy")
        c.check(False, "a run without the correction read as one with it")
    except study.StudyError as e:
        c.check("surface_correction" in str(e), f"mismatch names the key: {e}")

    out = tmp / "beam-energy"
    study.run(orthopd, beam_scene, out, ["lattice.dx=0.02", "quasi_static.load_step=1e4", study.SURFACE_SET], 1, False)
    corrected = study.beam_row(out, "improved", 3, 20)
    c.check(corrected["deflection_m"] < beam_row["deflection_m"],
            f"the correction stiffens the beam: {corrected['deflection_m']} vs {beam_row['deflection_m']}")
    lines = study.surface_section([beam_row], [corrected], cracks, [20, 10])
    text = "\n".join(lines)
    shift = f"{100 * (corrected['error'] - beam_row['error']):+.2f} points"
    c.check(any(l.startswith("| improved | 3 | 20 |") and shift in l for l in lines), f"beam row with {shift}:\n{text}")
    c.check("10 mm not run here" in text, "the page names the dx not run")
    c.check(sum(l.startswith("| small-crack |") for l in lines) == 2, f"two crack rows:\n{text}")
    for bad in ("5", "10,x"):
        try:
            study.dx_list(bad)
            c.check(False, f"--surface-dx {bad} accepted")
        except Exception as e:
            c.check("--surface-dx" in str(e), f"--surface-dx {bad}: {e}")
    c.check(study.dx_list("10,2") == [10, 2], "--surface-dx 10,2")


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
