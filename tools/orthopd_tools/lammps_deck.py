"""The LAMMPS input deck of the peer benchmark (tools/lammps_peer.py): OrthoPD's plate of a
section 6 scene as a LAMMPS peri/pmb model, on the same points and with the same bond family,
so that both codes do the work of a bond-based peridynamic step on the same bonds.

What matches and what does not (docs/performance.md, "Against LAMMPS"):
- Points: the square lattice's cell centres of docs/model.md section 2, one layer, less the
  points inside the holes; the deck checks LAMMPS's count against this module's.
- Bonds: every pair closer than the horizon (peri/pmb's PERI_NEIGH fix), the same family of
  offsets as OrthoPD's, and the same partial-volume weight near the horizon (LAMMPS scales
  the neighbour's volume linearly over half a lattice spacing either side of it, as section 2
  does). Cracks are not cut: LAMMPS has no input for pre-broken bonds.
- Law: peri/pmb's force density is c s V_j w e, OrthoPD's of docs/model.md section 3, with a
  constant c. LAMMPS documents c as 18 K / (pi delta^4), the constant of a 3D body; the plate
  is one layer, so the deck takes the plane-stress constant of the same E (section 4,
  classical-isotropic: 9 E / (pi h delta^3), the improved law's c0 g(L) averaged to a
  constant by the same energy argument). The physics is therefore close, not equal: the cost
  per step is what is compared.
- Critical stretch: s00 = the scene's s0 and alpha = 0, a constant threshold as in OrthoPD.
- Loading: the grips (the rows within the horizon of the top and bottom edges, section 11)
  move apart at a small speed with no force on them along the load axis, so that every bond
  is stretched a little and none breaks in the measured window.
"""

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

# Offsets with a^2 + b^2 <= r^2 + this are in the family (docs/model.md section 2).
FAMILY_ALLOWANCE = 1e-9


@dataclass(frozen=True)
class Plate:
    """The constants of one scene's plate that the deck needs (SI units)."""
    width: float
    height: float
    thickness: float
    dx: float
    horizon_ratio: float
    holes: tuple          # ((cx, cy, radius), ...)
    E: float
    rho: float
    s0: float
    dt: float

    @property
    def horizon(self):
        return self.horizon_ratio * self.dx

    @property
    def columns(self):
        return round(self.width / self.dx)

    @property
    def rows(self):
        return round(self.height / self.dx)

    @property
    def volume(self):
        """Every point's volume, dx^2 h (docs/model.md section 1)."""
        return self.dx * self.dx * self.thickness

    @property
    def micromodulus(self):
        """peri/pmb's c (N/m^6): the constant plane-stress micromodulus of the plate's E."""
        return 9.0 * self.E / (math.pi * self.thickness * self.horizon**3)


def parse_value(text):
    """A --set value as orthopd reads it: a TOML value, or else a bare word as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_set(scene, assignment):
    """Applies one KEY=VALUE (dotted key, [[array]] entries by index: holes[0].radius) to the
    scene's tables, creating missing tables as orthopd does."""
    key, sep, text = assignment.partition("=")
    if not sep or not key:
        raise ValueError(f"--orthopd-set '{assignment}': expected KEY=VALUE")
    node = scene
    parts = key.strip().split(".")
    for part in parts[:-1]:
        name, _, index = part.partition("[")
        node = node.setdefault(name, {})
        if index:
            node = node[int(index.rstrip("]"))]
    node[parts[-1]] = parse_value(text.strip())


def load_scene(path, assignments=()):
    scene = tomllib.loads(Path(path).read_text())
    for a in assignments:
        apply_set(scene, a)
    return scene


def plate_of(scene):
    """The Plate of a scene's tables; refuses what the peer does not model."""
    m = scene["material"]
    if m.get("model", "improved-isotropic") not in ("improved-isotropic", "classical-isotropic"):
        raise ValueError(f"material.model = '{m['model']}': the LAMMPS peer models isotropic plates only "
                         "(improved-isotropic, classical-isotropic)")
    if "weibull" in m:
        raise ValueError("material.weibull: the LAMMPS peer has one critical stretch for every bond")
    lat = scene["lattice"]
    if lat.get("orientation", "axes") not in ("axes",):
        raise ValueError(f"lattice.orientation = '{lat['orientation']}': the LAMMPS peer's lattice is axis-aligned")
    p = scene["plate"]
    return Plate(width=p["width"], height=p["height"], thickness=p.get("thickness", 1e-3), dx=lat["dx"],
                 horizon_ratio=lat["horizon_ratio"],
                 holes=tuple((h["center"][0], h["center"][1], h["radius"]) for h in scene.get("holes", [])),
                 E=m["E"], rho=m["rho"], s0=m["s0"], dt=scene["time"]["dt"])


def points(plate):
    """The plate's points (docs/model.md section 2): cell centres outside every hole, a point
    exactly on a hole's circle kept."""
    out = []
    for j in range(plate.rows):
        y = -plate.height / 2 + (j + 0.5) * plate.dx
        for i in range(plate.columns):
            x = -plate.width / 2 + (i + 0.5) * plate.dx
            if all((x - cx)**2 + (y - cy)**2 >= r * r for cx, cy, r in plate.holes):
                out.append((i, j))
    return out


def family(horizon_ratio):
    """The lattice offsets (a, b) != (0, 0) within the horizon."""
    n = int(math.floor(horizon_ratio)) + 1
    limit = horizon_ratio**2 + FAMILY_ALLOWANCE
    return [(a, b) for a in range(-n, n + 1) for b in range(-n, n + 1)
            if (a, b) != (0, 0) and a * a + b * b <= limit]


def pairs(plate, sites=None):
    """Bonds of the plate without cracks, each pair once: what peri/pmb builds."""
    sites = set(points(plate) if sites is None else sites)
    half = [(a, b) for a, b in family(plate.horizon_ratio) if (b, a) > (0, 0)]
    return sum(1 for i, j in sites for a, b in half if (i + a, j + b) in sites)


@dataclass(frozen=True)
class Run:
    """What one LAMMPS run does: steps, grip speed (m/s each), neighbour skin (m)."""
    steps: int
    pull: float
    skin: float


def deck(plate, run, expected_points):
    """The LAMMPS input deck (text) for the plate; it stops with exit status 2 when LAMMPS's
    point count is not expected_points."""
    w2, h2, dx, delta = plate.width / 2, plate.height / 2, plate.dx, plate.horizon
    margin = 2 * delta  # the box holds the plate as it stretches (fixed boundaries lose atoms)
    g = lambda v: repr(float(v))  # the shortest text that reads back as the same double
    lines = [
        "# OrthoPD's plate as a LAMMPS peri/pmb model, written by tools/lammps_peer.py",
        f"# {plate.columns} x {plate.rows} lattice sites of {g(dx)} m, {len(plate.holes)} holes, "
        f"horizon {g(plate.horizon_ratio)} dx; {expected_points} points",
        "units si",
        "dimension 3",
        "boundary f f f",
        "atom_style peri",
        "atom_modify map array",
        # The plate's cell centres: the lattice's sites sit half a cell off the origin in x and
        # y, and the one layer at z = 0.
        f"lattice sc {g(dx)} origin 0.5 0.5 0.0",
        f"region box block {g(-w2 - margin)} {g(w2 + margin)} {g(-h2 - margin)} {g(h2 + margin)} "
        f"{g(-dx / 2)} {g(dx / 2)} units box",
        "create_box 1 box",
        f"region plate block {g(-w2)} {g(w2)} {g(-h2)} {g(h2)} {g(-dx / 2)} {g(dx / 2)} units box",
        "create_atoms 1 region plate",
    ]
    for k, (cx, cy, r) in enumerate(plate.holes):
        lines += [f"region hole{k} cylinder z {g(cx)} {g(cy)} {g(r)} INF INF units box",
                  f"delete_atoms region hole{k}"]
    lines += [
        "variable points equal count(all)",
        f'if "${{points}} != {expected_points}" then '
        f'"print \'ERROR: LAMMPS made ${{points}} points, the OrthoPD plate has {expected_points}\'" "quit 2"',
        "pair_style peri/pmb",
        f"pair_coeff * * {g(plate.micromodulus)} {g(delta)} {g(plate.s0)} 0.0",
        f"set group all density {g(plate.rho)}",
        f"set group all volume {g(plate.volume)}",
        # Neighbour lists only feed peri/pmb's contact test; the bonds are fixed at the first
        # run. A skin larger than any displacement of the window means no rebuild.
        f"neighbor {g(run.skin)} bin",
        "neigh_modify every 1 delay 0 check yes",
        # Ghost atoms out to the neighbour cutoff, which covers every bond partner (horizon).
        f"comm_modify cutoff {g(delta + run.skin)}",
        # Grips: the points within the horizon of the top and bottom edges (docs/model.md 11).
        f"region top block INF INF {g(h2 - delta)} INF INF INF units box",
        f"region bottom block INF INF INF {g(-h2 + delta)} INF INF units box",
        "group top region top",
        "group bottom region bottom",
        "velocity all set 0.0 0.0 0.0 units box",
        f"velocity top set NULL {g(run.pull)} NULL units box",
        f"velocity bottom set NULL {g(-run.pull)} NULL units box",
        "fix grip_top top setforce NULL 0.0 NULL",
        "fix grip_bottom bottom setforce NULL 0.0 NULL",
        "fix integrate all nve",
        "compute damage all damage/atom",
        "compute max_damage all reduce max c_damage",
        f"timestep {g(plate.dt)}",
        f"thermo {run.steps}",
        "thermo_style custom step time ke c_max_damage",
        f"run {run.steps}",
        "variable md equal c_max_damage",
        'print "PEER max_damage ${md}"',
    ]
    return "\n".join(lines) + "\n"
