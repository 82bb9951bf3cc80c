"""The LAMMPS deck of tools/lammps_peer.py, without LAMMPS: the plate it describes is
OrthoPD's concrete-iso plate (the same point count and bond count as orthopd's own run of
the scene), its horizon holds the 28 offsets of docs/model.md section 2 and no more, and the
deck says what docs/performance.md ("Against LAMMPS") says it does: atom_style peri,
pair_style peri/pmb with the plane-stress micromodulus of the plate's E, the scene's s0, rho,
volume and dt, fix nve for the steps asked, the grips, the neighbour and ghost cutoffs.
Overrides change the plate (--orthopd-set lattice.dx), and a plate the peer does not model
is refused with the key.

    python3 test_lammps_deck.py ORTHOPD FIXTURE REPO
"""

import json
import math
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks

SCENE = "scenes/concrete-iso.toml"
W, H, DX, RATIO, THICKNESS, E, RHO, S0 = 70e-3, 40e-3, 0.2e-3, 3.015, 1e-3, 8.6e9, 1800.0, 0.02


def orthopd_counts(orthopd, repo, out):
    """points and bonds of orthopd's own run of the scene (10 steps)."""
    cmd = [orthopd, "run", str(Path(repo) / SCENE), "--threads", "1", "--out", str(out), "--no-images", "--no-fields",
           "--set", "time.end=1e-7", "--set", "metrics.damage_at=[]", "--set", "output.image_at=[]"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}{r.stderr}")
    m = json.loads((out / "metrics.json").read_text())
    return m["points"], m["bonds"]


def peer(repo, *args):
    return subprocess.run([sys.executable, "tools/lammps_peer.py", *map(str, args)], cwd=repo, capture_output=True,
                          text=True)


def command(deck, name):
    """The arguments of the deck's one line starting with name."""
    found = [line.split()[len(name.split()):] for line in deck.splitlines() if line.startswith(name + " ")]
    return found[0] if len(found) == 1 else None


def check_plate(c, orthopd, repo, tmp):
    sys.path.insert(0, str(Path(repo) / "tools"))
    from orthopd_tools import lammps_deck

    plate = lammps_deck.plate_of(lammps_deck.load_scene(Path(repo) / SCENE))
    sites = lammps_deck.points(plate)
    points, bonds = orthopd_counts(orthopd, repo, tmp / "orthopd")
    c.check(len(sites) == points == 68024, f"the deck's plate has orthopd's points: {len(sites)}, {points}")
    # OrthoPD counts the bonds its cracks cut (they start broken); LAMMPS cuts none.
    pairs = lammps_deck.pairs(plate, sites)
    c.check(pairs == bonds == 940980, f"the deck's plate has orthopd's bonds: {pairs}, {bonds}")
    fam = lammps_deck.family(plate.horizon_ratio)
    c.check(len(fam) == 28, f"28 offsets within 3.015 dx: {len(fam)}")
    longest, next_out = max(math.hypot(*o) for o in fam), math.sqrt(10)
    # LAMMPS bonds every pair closer than the horizon: it must lie clear of both lengths.
    c.check(longest < plate.horizon_ratio - 0.01 and plate.horizon_ratio < next_out - 0.1,
            f"horizon {plate.horizon_ratio} dx clear of the offsets {longest} and {next_out}")
    c.check(lammps_deck.parse_value('"mixed"') == "mixed" and lammps_deck.parse_value("mixed") == "mixed"
            and lammps_deck.parse_value("5e-8") == 5e-8, "--orthopd-set values read as orthopd reads them")


def check_deck(c, repo, tmp):
    out = tmp / "in.plate"
    r = peer(repo, "--deck", out, "--steps", 300, "--pull", 2.0)
    c.check(r.returncode == 0 and "68024 points, 940980 bonds" in r.stdout, f"--deck: {r.stdout}{r.stderr}")
    deck = out.read_text() if out.exists() else ""
    for line in ("units si", "boundary f f f", "atom_style peri", "atom_modify map array", "pair_style peri/pmb",
                 "create_atoms 1 region plate", "delete_atoms region hole0", "fix integrate all nve",
                 "timestep 1e-08", "run 300", "velocity top set NULL 2.0 NULL units box",
                 "velocity bottom set NULL -2.0 NULL units box", "fix grip_top top setforce NULL 0.0 NULL",
                 "compute damage all damage/atom"):
        c.check(line in deck.splitlines(), f"the deck has '{line}'")
    c.check(command(deck, "lattice") == ["sc", "0.0002", "origin", "0.5", "0.5", "0.0"], "a square lattice of dx")
    c.check(command(deck, "region plate") == ["block", "-0.035", "0.035", "-0.02", "0.02", "-0.0001", "0.0001",
                                              "units", "box"], "the plate's block, one layer")
    c.check(command(deck, "region hole0") == ["cylinder", "z", "0.0", "0.0", "0.005", "INF", "INF", "units", "box"],
            "the hole")
    c.check(re.search(r'^if "\$\{points\} != 68024" then .*"quit 2"$', deck, flags=re.M) is not None,
            "the deck stops unless LAMMPS makes 68,024 points")
    coeff = command(deck, "pair_coeff")
    expected = 9 * E / (math.pi * THICKNESS * (RATIO * DX)**3)
    c.check(coeff is not None and coeff[:2] == ["*", "*"] and math.isclose(float(coeff[2]), expected, rel_tol=1e-14)
            and math.isclose(float(coeff[3]), RATIO * DX, rel_tol=1e-15) and float(coeff[4]) == S0
            and float(coeff[5]) == 0.0, f"pair_coeff c, horizon, s00, alpha: {coeff} (c {expected})")
    c.check(command(deck, "set group all density") == [repr(RHO)], "density rho")
    volume = command(deck, "set group all volume")
    c.check(volume is not None and math.isclose(float(volume[0]), DX * DX * THICKNESS, rel_tol=1e-15),
            f"volume dx^2 h: {volume}")
    skin = command(deck, "neighbor")
    c.check(skin is not None and math.isclose(float(skin[0]), DX / 2, rel_tol=1e-15) and skin[1] == "bin",
            f"skin half a spacing: {skin}")
    ghost = command(deck, "comm_modify")
    c.check(ghost is not None and ghost[0] == "cutoff" and float(ghost[1]) >= RATIO * DX,
            f"ghosts out to the horizon at least: {ghost}")
    top = command(deck, "region top")
    c.check(top is not None and math.isclose(float(top[3]), H / 2 - RATIO * DX, rel_tol=1e-12),
            f"the top grip is the rows within the horizon of the edge: {top}")


def check_overrides(c, repo, tmp):
    out = tmp / "coarse.in"
    r = peer(repo, "--deck", out, "--orthopd-set", "lattice.dx=0.5e-3", "--orthopd-set", 'numerics.precision="mixed"')
    # 140 x 80 sites less those inside the 5 mm hole.
    c.check(r.returncode == 0 and r.stdout.startswith("10884 points"), f"--orthopd-set lattice.dx: {r.stdout}{r.stderr}")
    c.check(out.exists() and command(out.read_text(), "lattice")[:2] == ["sc", "0.0005"], "the coarse deck's lattice")
    r = peer(repo, "--deck", tmp / "no.in", "--scene", "scenes/concrete-0.toml")
    c.check(r.returncode == 1 and "material.model = 'improved-orthotropic'" in r.stderr and not (tmp / "no.in").exists(),
            f"an orthotropic plate refused: {r.stderr}")
    r = peer(repo, "--deck", tmp / "no.in", "--orthopd-set", "time.dt")
    c.check(r.returncode == 1 and "expected KEY=VALUE" in r.stderr, f"a --orthopd-set without a value: {r.stderr}")
    r = peer(repo, "--deck", tmp / "no.in", "--steps", 0)
    c.check(r.returncode == 2 and "--steps 0" in r.stderr, f"--steps 0 refused: {r.stderr}")


def main(orthopd, fixture, repo):
    del fixture
    c = Checks()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        check_plate(c, orthopd, repo, tmp)
        check_deck(c, repo, tmp)
        check_overrides(c, repo, tmp)
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
