"""The paper's numbers (Zhou et al. 2022; docs/model.md section 15) and what it says a crack does:
the values every report and plot compares OrthoPD with, each with its section and figure."""

US = 1e-6

# The paper's reported values (Zhou et al. 2022; docs/model.md section 15), in seconds and
# damage-point counts. Keys: "start" = the crack starts at the flaw (initiation), "edge" = the
# crack reaches the specimen boundary, "fail" = the specimen fails, "hole" = cracks start at
# the hole, "n_11_3" = damage points (local damage > 0.5) at 11.3 us.
PAPER = {
    "plate-crack-0": {
        "start": (5.5 * US, "sec. 5.2, Fig. 9a"),
        "edge": (14.0 * US, "sec. 5.2, Fig. 9c"),
    },
    "plate-crack-45": {
        "start": (11.0 * US, "sec. 5.2, Fig. 10a"),
        "edge": (15.3 * US, "sec. 5.2, Fig. 10c"),
    },
    "plate-hole-0": {
        "start": (5.5 * US, "sec. 5.2, Fig. 11a"),
        "fail": (15.0 * US, "sec. 5.2, Fig. 11c"),
    },
    "plate-hole-45": {
        "start": (12.0 * US, "sec. 5.2, Fig. 12a"),
        "fail": (15.3 * US, "sec. 5.2, Fig. 12c"),
    },
    "concrete-iso": {
        "start": (8.8 * US, "sec. 6.1, Fig. 14a"),
        "fail": (11.3 * US, "sec. 6.1, Fig. 14e"),
        "n_11_3": (1330, "sec. 6.4, Fig. 20a"),
    },
    "concrete-iso-m10": {
        "fail": (10.1 * US, "sec. 6.1, Fig. 15a"),
        "n_11_3": (3800, "sec. 6.4, Fig. 20a"),
    },
    "concrete-iso-m20": {
        "fail": (11.3 * US, "sec. 6.1, Fig. 15b"),
        "n_11_3": (1920, "sec. 6.4, Fig. 20a"),
    },
    "concrete-iso-m30": {
        "fail": (11.3 * US, "sec. 6.1, Fig. 15c"),
        "n_11_3": (1740, "sec. 6.4, Fig. 20a"),
    },
    "concrete-0": {
        "start": (7.5 * US, "sec. 6.2, Fig. 16a"),
        "hole": (13.5 * US, "sec. 6.2, Fig. 16b"),
        "fail": (19.9 * US, "sec. 6.2, Fig. 16c"),
        "n_11_3": (84, "sec. 6.4, Fig. 20b"),
    },
    "concrete-0-m10": {"fail": (14.8 * US, "sec. 6.2, Fig. 17a")},
    "concrete-0-m20": {"fail": (18.8 * US, "sec. 6.2, Fig. 17b")},
    "concrete-0-m30": {"fail": (19.6 * US, "sec. 6.2, Fig. 17c")},
    "concrete-45": {
        "start": (7.5 * US, "sec. 6.3, Fig. 18a"),
        "fail": (12.8 * US, "sec. 6.3, Fig. 18c"),
        "n_11_3": (168, "sec. 6.4, Fig. 20c"),
    },
    "concrete-45-m10": {"fail": (12.2 * US, "sec. 6.3, Fig. 19a")},
    "concrete-45-m20": {"fail": (12.8 * US, "sec. 6.3, Fig. 19b")},
    "concrete-45-m30": {"fail": (12.8 * US, "sec. 6.3, Fig. 19c")},
}

PAPER_LABELS = {"start": "crack starts at the flaw", "edge": "reaches the boundary",
                "fail": "failure", "hole": "cracks start at the hole"}

DAMAGE_AT = 11.3 * US        # the paper's damage-point time (sec. 6.4)
DAMAGE_AT_TOLERANCE = 1e-9   # s, when matching metrics.damage_points_at[].t
ALONG_TOLERANCE_DEG = 15.0   # a crack path "runs along" a direction within this angle

# The paper's damage-point counts at 11.3 us (sec. 6.4, Fig. 20), by scene.
DAMAGE_AT_11_3 = {name: values["n_11_3"][0] for name, values in PAPER.items() if "n_11_3" in values}


def damage_points_at(metrics, t):
    """The damage points a run's metrics.json counted at time t, or None if not sampled."""
    for entry in metrics.get("damage_points_at", []):
        if abs(entry["t"] - t) <= DAMAGE_AT_TOLERANCE:
            return entry["damage_points"]
    return None


def beam_deflection_eq30(F, L, H, thickness, E, nu=1.0 / 3.0, kappa=2.0 / 3.0):
    """Deflection (m, downward positive) of the free end of a cantilever under an end load F
    (N): paper Eq. 30, u = F (L^3 / (3 E I) + L / (kappa G A)), I = h H^3 / 12, A = h H,
    G = E / (2 (1 + nu)), kappa = 2/3 as in docs/model.md section 14."""
    inertia = thickness * H ** 3 / 12.0
    area = thickness * H
    shear = E / (2.0 * (1.0 + nu))
    return F * (L ** 3 / (3.0 * E * inertia) + L / (kappa * shear * area))


# ---- the direction of a crack (sec. 5.2, 6.1 to 6.3) -----------------------------------------

def theta_of(scene):
    """The fiber angle of a scene (deg from +x), or None for an isotropic material."""
    material = scene.get("material", {})
    if material.get("model") == "improved-orthotropic":
        return float(material["theta"])
    return None


def load_axis_deg(scene):
    grips = scene.get("loading", {}).get("grips")
    return 90.0 if grips == "top-bottom" else 0.0


def angle_between(a, b):
    """The angle between two directions (deg), in [0, 90]."""
    d = abs(a - b) % 180.0
    return min(d, 180.0 - d)


def expectation(scene):
    """(text, expected direction from +x in degrees) of the crack path of a scene: along
    the fibers, or for an isotropic plate perpendicular to the load."""
    theta = theta_of(scene)
    if theta is None:
        across = (load_axis_deg(scene) + 90.0) % 180.0
        line = "y = 0" if across == 0.0 else "x = 0"
        return (f"isotropic: along the centreline {line}, perpendicular to the load "
                f"({across:g} deg)"), across
    along = theta % 180.0
    return f"along the fibers ({along:g} deg)", along
