"""Where a point lies in a plate of the dynamic scenes (docs/model.md section 11): in a grip
zone, in the free-edge layer, near a flaw (a hole or a crack) or in the interior. The studies
class the first broken bond of a run (metrics.json's t_break_where) with it."""

import math


def where_class(scene, xy):
    """Free edge, grip, flaw or interior: where a point at xy lies in a plate gripped at its
    top and bottom edges (section 6) or at its left and right edges (section 5.2)."""
    hx, hy = scene["plate"]["width"] / 2, scene["plate"]["height"] / 2
    delta = scene["lattice"]["dx"] * scene["lattice"]["horizon_ratio"]
    depth = scene["loading"].get("grip_depth", delta)
    x, y = xy
    # along: the coordinate along the load, normal to the gripped edges; across: normal to
    # the free edges.
    if scene["loading"].get("grips") == "left-right":
        (along, half_along), (across, half_across) = (x, hx), (y, hy)
    else:
        (along, half_along), (across, half_across) = (y, hy), (x, hx)
    if abs(along) >= half_along - depth - delta:
        return "grip"
    if abs(across) >= half_across - delta:
        return "free edge"
    for h in scene.get("holes", []):
        if math.hypot(x - h["center"][0], y - h["center"][1]) <= h["radius"] + 2 * delta:
            return "flaw"
    for c in scene.get("cracks", []):  # the resolved scene gives a crack by its two ends
        if segment_distance((x, y), c["a"], c["b"]) <= 2 * delta:
            return "flaw"
    return "interior"


def segment_distance(p, a, b):
    ax, ay = b[0] - a[0], b[1] - a[1]
    q = max(0.0, min(1.0, ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / (ax * ax + ay * ay)))
    return math.hypot(p[0] - a[0] - q * ax, p[1] - a[1] - q * ay)
