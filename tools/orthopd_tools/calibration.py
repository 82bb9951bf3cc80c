"""The loading calibrations, one per section of the paper, as data: the scene each one runs, the
paper's numbers it is scored against (PAPER, tools/orthopd_tools/paper.py), the OrthoPD metric
each number is compared with (docs/model.md section 13), the grid of loadings it searches and the
score. tools/calibrate.py runs them and writes docs/calibration.md."""

from dataclasses import dataclass

from orthopd_tools.paper import DAMAGE_AT, PAPER, damage_points_at

# The OrthoPD metric of each of the paper's quantities: (metrics.json key or None for the
# damage-point count at 11.3 us, the words of the page).
METRIC_OF = {
    "start": ("t_init_flaw", "crack starts at the flaw"),
    "edge": ("t_edge", "crack reaches the boundary"),
    "fail": ("t_fail", "failure"),
    "n_11_3": (None, "damage points at 11.3 us"),
}


@dataclass(frozen=True)
class Calibration:
    """One section's calibration: `scene` (path from the repository root) is run over `grid`
    ((loading.mode, loading.velocity m/s, loading.ramp s) each) with `sets` on every run, and
    scored against PAPER[`paper`][key] for each key of `targets`. The sensitivity reruns the best
    loading at its velocity times (1 - `neighbour`) and (1 + `neighbour`)."""
    name: str
    section: str
    scene: str
    paper: str
    targets: tuple
    grid: tuple
    sets: tuple = ()
    neighbour: float = 0.05

    def target(self, key):
        """(value, source) of one of the paper's numbers."""
        return PAPER[self.paper][key]

    def needs_damage_at(self):
        """Whether the runs must count the damage points at 11.3 us."""
        return "n_11_3" in self.targets


def metric_value(metrics, key):
    """The run's value of the paper's quantity `key` (None when it never happened or was not
    sampled)."""
    name = METRIC_OF[key][0]
    if name is None:
        return damage_points_at(metrics, DAMAGE_AT)
    return metrics.get(name)


def score_of(calibration, metrics):
    """(score, terms): the sum over the targets of |OrthoPD - paper| / paper, a target that
    never happened (or was not sampled) adding 1 instead; 0 is a perfect match."""
    terms = []
    for key in calibration.targets:
        value, target = metric_value(metrics, key), calibration.target(key)[0]
        terms.append(1.0 if value is None else abs(value - target) / target)
    return sum(terms), tuple(terms)


def neighbours(calibration, mode, velocity, ramp):
    """The loadings of the sensitivity: the best's velocity -+ calibration.neighbour, same mode
    and ramp (the velocities rounded to 6 significant digits so that tags stay short)."""
    return [(mode, float(f"{velocity * (1.0 + sign * calibration.neighbour):.6g}"), ramp)
            for sign in (-1.0, 1.0)]


# Section 6, concrete-iso: initiation 8.8 us, failure 11.3 us, 1330 damage points at 11.3 us.
SECTION_6 = Calibration(
    name="section-6",
    section="6",
    scene="scenes/concrete-iso.toml",
    paper="concrete-iso",
    targets=("start", "fail", "n_11_3"),
    grid=(
        ("edge-velocity", 26.0, 0.0),
        ("edge-velocity", 28.0, 0.0),
        ("edge-velocity", 30.0, 0.0),
        ("edge-velocity", 32.0, 0.0),
        ("edge-velocity", 30.0, 5e-7),
        ("edge-velocity", 33.0, 5e-7),
        ("edge-velocity", 34.0, 5e-7),
        ("edge-velocity", 35.0, 5e-7),
        ("edge-velocity", 33.0, 1e-6),
        ("edge-velocity", 35.0, 1e-6),
        ("strain-rate", 16.0, 0.0),
        ("strain-rate", 28.0, 0.0),
    ),
    sets=("time.end=16e-6",),
)

# Section 5.2, plate-crack-0 alone: the crack starts at 5.5 us and reaches the boundary at
# 14 us. The grid is centred on the estimate of docs/model.md section 11.
SECTION_5_2 = Calibration(
    name="section-5.2",
    section="5.2",
    scene="scenes/plate-crack-0.toml",
    paper="plate-crack-0",
    targets=("start", "edge"),
    grid=(
        ("edge-velocity", 40.0, 5e-7),
        ("edge-velocity", 50.0, 5e-7),
        ("edge-velocity", 60.0, 0.0),
        ("edge-velocity", 70.0, 5e-7),
        ("edge-velocity", 80.0, 5e-7),
        ("edge-velocity", 100.0, 5e-7),
        ("strain-rate", 45.0, 0.0),
        ("strain-rate", 50.0, 0.0),
        ("strain-rate", 55.0, 0.0),
        ("strain-rate", 57.5, 0.0),
        ("strain-rate", 60.0, 0.0),
        ("strain-rate", 65.0, 0.0),
        ("strain-rate", 70.0, 0.0),
        ("strain-rate", 80.0, 0.0),
    ),
)

CALIBRATIONS = (SECTION_6, SECTION_5_2)
