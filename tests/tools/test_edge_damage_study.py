"""tools/edge_damage_study.py on fields with known answers: the largest bond stretch of a lattice
under a uniform strain (the strain itself, along the stretched axis) and under a strain that
grows towards one edge, the region masks, where a first broken bond is classified, and the
one-sample tolerance of the flaw metrics.

    python3 test_edge_damage_study.py ORTHOPD FIXTURE REPO
"""

import math
import sys
from pathlib import Path

import numpy as np

from common import Checks


def lattice_field(nx, ny, dx, strain_of):
    """Displacement (ny, nx, 2) of u_y = integral of strain_of(x) along y, u_x = 0."""
    x = (np.arange(nx) - (nx - 1) / 2) * dx
    y = (np.arange(ny) - (ny - 1) / 2) * dx
    X, Y = np.meshgrid(x, y)
    u = np.zeros((ny, nx, 2))
    u[..., 1] = strain_of(X) * Y
    return u


def main(orthopd, fixture, repo):
    sys.path.insert(0, str(Path(repo) / "tools"))
    import edge_damage_study as study

    c = Checks()
    dx, nx, ny = 0.2e-3, 40, 30
    offsets = study.family_offsets(3.015)
    c.check(len(offsets) == 14, f"half the 3.015 dx family holds 14 offsets, got {len(offsets)}")

    # A uniform strain along y: the largest stretch is that of the bonds along y, the strain.
    s = study.largest_stretch(lattice_field(nx, ny, dx, lambda X: 1e-3 + 0 * X), dx, offsets)
    c.check(np.allclose(s, 1e-3, rtol=1e-9), f"uniform strain 1e-3: largest stretch {s.min()} .. {s.max()}")

    # A strain that grows with x: the largest stretch lies in the last column.
    s = study.largest_stretch(lattice_field(nx, ny, dx, lambda X: 1e-3 * (1 + X / 4e-3)), dx, offsets)
    row = s[ny // 2]
    c.check(int(np.argmax(row)) == nx - 1, f"growing strain: largest stretch in column {np.argmax(row)}")

    # A missing point (NaN displacement) neither gives nor takes a stretch.
    u = lattice_field(nx, ny, dx, lambda X: 1e-3 + 0 * X)
    u[10, 10] = np.nan
    s = study.largest_stretch(u, dx, offsets)
    c.check(s[10, 10] == -np.inf and np.allclose(s[11, 10], 1e-3), "a missing point has no stretch")

    # Regions of a 70 x 40 mm plate at 0.2 mm: the edge layer is delta wide and stops short of the grips.
    masks, X, Y = study.regions(350, 200, 0.2e-3, 3.015 * 0.2e-3, 3.015 * 0.2e-3)
    edge_cols = np.where(masks["edge"][100])[0]
    c.check(list(edge_cols) == [0, 1, 2, 347, 348, 349], f"edge layer columns {list(edge_cols)}")
    c.check(not (masks["edge"] & masks["grip"]).any(), "the edge layer and the grip zones do not overlap")
    c.check(not (masks["interior"] & masks["edge"]).any(), "the interior band does not overlap the edge layer")

    scene = {"plate": {"width": 70e-3, "height": 40e-3}, "lattice": {"dx": 0.2e-3, "horizon_ratio": 3.015},
             "loading": {}, "holes": [{"center": [0.0, 0.0], "radius": 5e-3}],
             "cracks": [{"a": [-23.5e-3, -3.5e-3], "b": [-16.5e-3, 3.5e-3]}]}
    for xy, want in [((-34.9e-3, -10.2e-3), "free edge"), ((-34.9e-3, -19.4e-3), "grip"),
                     ((-23.6e-3, -3.5e-3), "flaw"), ((0.0, 5.9e-3), "flaw"), ((10e-3, 0.0), "interior"),
                     ((-20e-3, 1.5e-3), "flaw")]:
        got = study.where_class(scene, xy)
        c.check(got == want, f"{xy}: {got}, want {want}")
    scene["loading"] = {"grip_depth": 2e-3}
    c.check(study.where_class(scene, (0.0, -17.5e-3)) == "grip", "a deeper grip widens the grip zone")

    c.check(study.same_within_sample(12.2e-6, 12.1e-6) and not study.same_within_sample(12.3e-6, 12.1e-6),
            "one sample is 0.1 us")
    c.check(study.same_within_sample(None, None) and not study.same_within_sample(None, 12.1e-6),
            "never against never is the same; never against a time is not")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
