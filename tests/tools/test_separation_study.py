"""tools/separation_study.py on states with known answers: the fewest parting bonds of a plate
whose bonds across a line are all broken but n (n), the damage-chain cost on a hand-made grid,
the bonds rebuilt from intact_bonds, and the walk against t_fail on a run of the fixture.

    python3 test_separation_study.py ORTHOPD FIXTURE REPO
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

from common import Checks


def lattice(nx, ny, offsets):
    """Full masks of an nx x ny plate (every bond inside it intact), and its site table."""
    iy, ix = np.divmod(np.arange(nx * ny), nx)
    site = np.arange(nx * ny).reshape(ny, nx)
    masks = np.zeros(nx * ny, dtype=np.int64)
    for k, (a, b) in enumerate(offsets):
        inside = (ix + a >= 0) & (ix + a < nx) & (iy + b >= 0) & (iy + b < ny)
        masks |= inside.astype(np.int64) << k
    return ix, iy, site, masks


def cut_line(ix, iy, offsets, masks, row, keep):
    """Breaks every bond across the line between rows `row` and `row` + 1 except those from the
    first `keep` points of the row along offset (0, 1)."""
    masks = masks.copy()
    up = [k for k, (a, b) in enumerate(offsets) if b != 0]
    for k in up:
        a, b = offsets[k]
        crosses = (iy <= row) & (iy + b > row) if b > 0 else (iy > row) & (iy + b <= row)
        kept = (a == 0) & (abs(b) == 1) & (ix < keep)
        masks[crosses & ~kept] &= ~(np.int64(1) << k)
    return masks


def main(orthopd, fixture, repo):
    sys.path.insert(0, str(Path(repo) / "tools"))
    import separation_study as study

    c = Checks()
    r = 3
    offsets = np.array([(a, b) for b in range(-r, r + 1) for a in range(-r, r + 1)
                        if 0 < a * a + b * b <= 3.015 ** 2])
    nx, ny = 30, 20
    ix, iy, site, full = lattice(nx, ny, offsets)
    bottom, top = np.flatnonzero(iy < 3), np.flatnonzero(iy >= ny - 3)
    bi, bj = study.bonds_of(ix, iy, site, offsets, full)
    pairs = sum(int(np.sum((ix + a >= 0) & (ix + a < nx) & (iy + b >= 0) & (iy + b < ny)))
                for a, b in offsets) // 2
    c.check(len(bi) == pairs, f"bonds rebuilt from full masks: {len(bi)}, expected {pairs}")
    n_intact, _ = study.fewest_parting_bonds(nx * ny, bi, bj, bottom, top)
    across = int(np.sum((iy[bi] <= 9) != (iy[bj] <= 9)))
    c.check(n_intact == across, f"intact plate: fewest parting bonds {n_intact}, a section has {across}")
    for keep in (0, 1, 5):
        masks = cut_line(ix, iy, offsets, full, 9, keep)
        bi, bj = study.bonds_of(ix, iy, site, offsets, masks)
        n, cut = study.fewest_parting_bonds(nx * ny, bi, bj, bottom, top)
        c.check(n == keep, f"all bonds across a line broken but {keep}: fewest parting bonds {n}")
        c.check(len(cut) == keep and np.all((iy[bi[cut]] == 9) & (iy[bj[cut]] == 10)),
                f"the parting bonds are the {keep} kept across the line")
        phi = np.zeros(nx * ny)
        c.check(study.walk_separated(nx * ny, bi, bj, phi, bottom, top) == (keep == 0),
                f"walk with {keep} bonds across: separated = {keep == 0}")
    # Damage points at both ends of the one bond left: the walk is parted, the bonds are not.
    masks = cut_line(ix, iy, offsets, full, 9, 1)
    bi, bj = study.bonds_of(ix, iy, site, offsets, masks)
    phi = np.zeros(nx * ny)
    phi[site[9, 0]] = 0.6
    c.check(study.walk_separated(nx * ny, bi, bj, phi, bottom, top), "a damage point at the last bond parts the walk")

    # The damage chain: a row of damage sites with two gaps, one crossed by a diagonal.
    g = np.zeros((7, 12), dtype=bool)
    g[3, :] = True
    g[3, 4] = False  # bridged by (2, 4)
    g[2, 4] = True
    g[3, 8] = g[2, 8] = g[4, 8] = False  # no bridge: one point missing
    g[3, 9] = False
    g[2, 9] = True
    missing, path = study.chain_cost(g)
    c.check(missing == 1 and len(path) == 1 and path[0][1] == 8, f"chain with one gap: {missing} missing at {path}")
    c.check(study.chain_cost(np.zeros((4, 5), dtype=bool))[0] == 5, "an undamaged grid: one point per column")
    c.check(study.chain_cost(np.ones((4, 5), dtype=bool))[0] == 0, "a damaged grid: nothing missing")
    ring = np.zeros((9, 9), dtype=bool)
    ring[4, :3] = ring[4, 6:] = True
    c.check(not study.joined_within_horizon(ring, [(1, 0), (-1, 0)], 1), "a gap of 3 sites, joined at 1: not joined")
    c.check(study.joined_within_horizon(ring, [(a, 0) for a in (-4, -3, -1, 1, 3, 4)], 1), "the same gap joined at 4: joined")

    # A run of the fixture with the three fields: the walk agrees with its t_fail.
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        times = "[0.0,1e-6,2e-6,2.5e-6,3e-6,3.5e-6,4e-6]"
        cmd = [orthopd, "run", fixture, "--out", str(out), "--threads", "1", "--set",
               f"output.fields={study.FIELDS}", "--set", f"output.snapshot_at={times}"]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
        with h5py.File(out / "fields.h5", "r") as h5:
            c.check(h5["points/family_offsets"].shape == (28, 2), "28 family offsets")
            c.check(h5["snapshots/000000/intact_bonds"].dtype == np.uint32, "intact_bonds is uint32")
        result = study.study_run(out)
        t_fail = study.t_fail_of(result["metrics"])
        c.check(t_fail is not None, f"the fixture separates (t_fail = {t_fail})")
        walk = [s["walk_separated"] for s in result["states"]]
        c.check(any(walk) and not all(walk), f"the walk over the snapshots: {walk}")
        try:
            study.check_walk("small-crack", result)
            c.check(True, "")
        except study.StudyError as e:
            c.check(False, f"walk against t_fail: {e}")
        last = result["states"][-1]
        c.check(last["parting_bonds"] >= 0 and last["chain_missing"] >= 0, "the other searches ran")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
