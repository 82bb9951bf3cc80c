"""The measured reasons of tools/make_results.py's "Differences and their reasons": for each of
the paper's numbers that OrthoPD misses by more than one sample (0.1 us) or 10 %, the checks
that show what would be needed to match, each computed from run files (series.csv, fields.h5,
metrics.json, docs/ensembles/summary.csv, docs/edge-damage/breaks.csv)."""

import csv
from dataclasses import dataclass

from orthopd_tools.paper import DAMAGE_AT, PAPER, US, damage_points_at
from orthopd_tools.runs import RunError, read_series, read_snapshot

SAMPLE = 0.1 * US      # s: metrics.interval of the paper scenes, one sample of series.csv
COUNT_SHARE = 0.10     # a count further than this share from the paper's differs
DAMAGE_THRESHOLD = 0.5  # the paper's damage point: local damage above 0.5 (sec. 6.4)

# The OrthoPD metric of each of the paper's quantities: metrics.json key, summary.csv metric.
METRICS = {
    "start": ("t_init_flaw", "t_init_flaw"),
    "edge": ("t_edge", "t_edge"),
    "fail": ("t_fail", "t_fail"),
    "n_11_3": (None, "damage_points_at_11.3us"),
}

# The columns of docs/ensembles/summary.csv this page reads; any other column names a reading.
SUMMARY_COLUMNS = {"scene", "m", "seeds", "metric", "unit", "n", "mean", "sd", "median", "min", "max",
                   "ci95_low", "ci95_high", "never_share"}


@dataclass
class Check:
    """One measured reason: its sentence; the value of the metric it gives (None when it gives
    none, e.g. a threshold) and that value's short name; `reading` for another reading of the
    paper; `need` what would be needed to match, in a few words."""
    text: str
    value: float = None
    reading: bool = False
    name: str = ""
    need: str = ""


def is_count(key):
    return key == "n_11_3"


def differs(key, value, paper):
    """Whether OrthoPD's value misses the paper's by more than one sample or 10 %."""
    if value is None:
        return True
    if is_count(key):
        return abs(value - paper) > COUNT_SHARE * paper
    return abs(value - paper) > SAMPLE + 1e-12


def shown(key, value):
    if value is None:
        return "never" if not is_count(key) else "not sampled"
    return f"{value:.0f}" if is_count(key) else f"{value / US:.2f} us"


def gap(key, value, paper):
    """OrthoPD minus paper, in us or percent."""
    if value is None:
        return "—"
    if is_count(key):
        return f"{(value - paper) / paper * 100:+.1f} %"
    return f"{(value - paper) / US:+.2f} us"


def run_value(metrics, key):
    name = METRICS[key][0]
    return damage_points_at(metrics, DAMAGE_AT) if name is None else metrics.get(name)


# ---- docs/ensembles/summary.csv -------------------------------------------------------------

def read_summary(path):
    """{scene: {reading: {metric: row}}} of summary.csv, by column name. The reading is "" for the
    scene's own rows; another reading comes from the `reading` column, a column outside SUMMARY_COLUMNS (its value
    when it differs from that of the scene's first row) or a suffix of the scene's name."""
    if not path.is_file():
        return {}
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    # tools/ensembles.py names its readings in a `reading` column ("mean": the scenes as they
    # are) and gives each reading's mean critical stretch in `s_mean`.
    extra = [c for c in (rows[0].keys() if rows else []) if c not in SUMMARY_COLUMNS | {"reading", "s_mean"}]
    first, out = {}, {}
    for row in rows:
        base, reading = split_scene(row["scene"])
        if row.get("reading") not in (None, "", "mean"):
            reading = ", ".join(x for x in (reading, f"'{row['reading']}' (ensembles.md)") if x)
        first.setdefault(base, {c: row[c] for c in extra})
        for c in extra:
            if row[c] not in ("", first[base][c]):
                reading = ", ".join(x for x in (reading, f"{c} = {row[c]}") if x)
        out.setdefault(base, {}).setdefault(reading, {})[row["metric"]] = row
    return out


def split_scene(scene):
    """(paper scene, suffix) of a summary.csv scene name: "concrete-iso-m10-x" -> x."""
    if scene in PAPER:
        return scene, ""
    bases = [p for p in PAPER if scene.startswith(p + "-")]
    if not bases:
        return scene, ""
    base = max(bases, key=len)
    return base, scene[len(base) + 1:]


def stat(row, column):
    v = row.get(column, "")
    return None if v in ("", "nan", "None") else float(v)


def ensemble_value(row):
    """The ensemble mean, None when no seed has the metric."""
    return None if not row or not stat(row, "n") else stat(row, "mean")


# ---- the checks -----------------------------------------------------------------------------

def time_to_reach(series, paper_n):
    """When series.csv's damage-point count first reaches the paper's count."""
    for t, n in zip(series["t"], series["damage_points"]):
        if n >= paper_n:
            return Check(f"the count reaches {paper_n} at {t / US:.2f} us "
                         f"({(t - DAMAGE_AT) / US:+.2f} us from 11.3 us)",
                         need=f"counting at {t / US:.2f} us instead of 11.3 us")
    return Check(f"the count never reaches {paper_n} (at most {max(series['damage_points']):.0f} "
                 f"by {series['t'][-1] / US:.2f} us)")


def threshold_for(phi, paper_n):
    """The damage threshold t with as many points phi > t at 11.3 us as the paper counts."""
    ranked = sorted(phi, reverse=True)
    at_half = sum(1 for p in ranked if p > DAMAGE_THRESHOLD)
    if paper_n > sum(1 for p in ranked if p > 0.0):
        return Check(f"no damage threshold gives {paper_n}: only "
                     f"{sum(1 for p in ranked if p > 0.0)} points have any damage at 11.3 us")
    low = ranked[paper_n] if paper_n < len(ranked) else 0.0
    high = ranked[paper_n - 1]
    if low == high:
        return tied_threshold(ranked, paper_n, high, at_half)
    return Check(f"a damage threshold in [{low:.3f}, {high:.3f}) instead of {DAMAGE_THRESHOLD} gives "
                 f"{paper_n} points at 11.3 us (phi > {DAMAGE_THRESHOLD}: {at_half})",
                 need=f"a damage threshold of {low:.3f} to {high:.3f}")


def tied_threshold(ranked, paper_n, phi, at_half):
    """No threshold gives the paper's count exactly when many points share the damage phi
    there (a fraction of the same number of bonds): the counts on either side of it."""
    above = sum(1 for p in ranked if p > phi)
    at_or_above = sum(1 for p in ranked if p >= phi)
    return Check(f"no damage threshold gives exactly {paper_n} points at 11.3 us ({at_or_above - above} points "
                 f"share phi = {phi:.3f}): phi >= {phi:.3f} counts {at_or_above}, phi > {phi:.3f} counts {above} "
                 f"(phi > {DAMAGE_THRESHOLD}: {at_half})", need=f"a damage threshold of about {phi:.3f}")


def snapshot_threshold(folder, paper_n, label=""):
    try:
        snap = read_snapshot(folder, DAMAGE_AT)
    except (RunError, OSError, KeyError) as e:
        return Check(f"no damage threshold measured{label}: {e}")
    if abs(snap["t"] - DAMAGE_AT) > SAMPLE / 2:
        return Check(f"no damage threshold measured{label}: the snapshot nearest 11.3 us is at "
                     f"{snap['t'] / US:.2f} us")
    check = threshold_for(snap["phi"].tolist(), paper_n)
    check.text += label
    return check


def edge_share(series, t_flaw, n_at):
    """The damage points already there before the crack started at the flaw (edge damage)."""
    if t_flaw is None or not n_at:
        return None
    before = [n for t, n in zip(series["t"], series["damage_points"]) if t < t_flaw - 1e-12]
    k = before[-1] if before else 0.0
    return Check(f"{k:.0f} of the {n_at:.0f} points ({k / n_at * 100:.1f} %) were damaged before the crack "
                 f"started at the flaw ({t_flaw / US:.2f} us: edge damage, edge-damage.md); "
                 f"without them {n_at - k:.0f}", value=n_at - k, name="the count without the edge damage")


def other_reading(key, alt_run):
    value = run_value(alt_run["metrics"], key)
    return Check(f"fiber angle from the load axis ({alt_run['name']}): {shown(key, value)}",
                 value=value, reading=True, name=f"the fiber angle from the load axis ({alt_run['name']})")


def ensemble_spread(key, row, paper):
    """The 95 % interval and the seeds that never reached the metric."""
    lo, hi = stat(row, "ci95_low"), stat(row, "ci95_high")
    if lo is None:
        return Check(f"no seed of {stat(row, 'seeds'):.0f} reaches it"
                     + (" (separation.md: plates that are not separated)" if key == "fail" else ""))
    mn, mx = stat(row, "min"), stat(row, "max")
    text = (f"ensemble: 95 % interval of the mean {shown(key, lo)} to {shown(key, hi)}, seeds from "
            f"{shown(key, mn)} to {shown(key, mx)}")
    never = stat(row, "never_share") or 0.0
    if never > 0:
        text += f"; {never * 100:.0f} % of the seeds never reach it"
        if key == "fail":
            text += " (separation.md: plates that are not separated)"
    closest = min((mn, mx), key=lambda v: abs(v - paper))
    return Check(text, value=closest, name="the " + ("fastest" if closest == mn else "slowest") + " seed")


def weibull_readings(key, readings):
    out = []
    for reading, rows in readings.items():
        if reading and METRICS[key][1] in rows:
            value = ensemble_value(rows[METRICS[key][1]])
            out.append(Check(f"Weibull reading {reading}: ensemble mean {shown(key, value)}",
                             value=value, reading=True, name=f"the Weibull reading {reading}"))
    return out


def dt_spread(name, key, breaks, paper):
    """t_init_flaw, t_edge or t_fail over the time steps of docs/edge-damage/breaks.csv."""
    column = METRICS[key][0] if not is_count(key) else "n_11_3"
    rows = [r for r in breaks if r["scene"] == name and (r["variant"] == "paper" or r["variant"].startswith("dt "))]
    values = [(r["variant"], float(r[column])) for r in rows if r.get(column)]
    if len(values) < 2:
        return None
    scale = 1.0 if is_count(key) else US
    low, high = min(v for _, v in values), max(v for _, v in values)
    unit = "" if is_count(key) else " us"
    text = (f"time step 1e-8 s to 5e-8 s (edge-damage.md): {low / scale:.{0 if is_count(key) else 2}f} to "
            f"{high / scale:.{0 if is_count(key) else 2}f}{unit}")
    variant, closest = min(values, key=lambda v: abs(v[1] - paper))
    return Check(text, value=closest, name=f"the time step of the {variant} run" if variant.startswith("dt ")
                 else "the scene's time step (1e-8 s)")


def read_breaks(path):
    if not path.is_file():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def calibration_note(name, scene):
    """Where the sensitivity of the section's loading is measured."""
    on = "plate-crack-0" if scene.get("loading", {}).get("grips") == "left-right" else "concrete-iso"
    section = "5.2" if on == "plate-crack-0" else "6"
    return Check(f"loading velocity ±5 %: measured on {on} only (calibration.md, sensitivity of section {section})")


# ---- one difference -------------------------------------------------------------------------

@dataclass
class Sources:
    """What the checks read: the scene runs by name, the other fiber-angle runs by base scene,
    the section 5.2 plates' check runs (a longer run, the other loading) by plate,
    summary.csv (read_summary) and breaks.csv (read_breaks) rows."""
    runs: dict
    alt_runs: dict
    check_runs: dict  # scene -> [(run, what the run checks, whether it is another reading)]
    ensembles: dict
    breaks: list
    runs_dir: object


def count_checks(name, run, paper_n, src, label):
    folder = src.runs_dir / name
    out = []
    try:
        series = read_series(folder)
    except RunError as e:
        return [Check(f"no series.csv: {e}")]
    out.append(time_to_reach(series, paper_n))
    out[-1].text += label
    out.append(snapshot_threshold(folder, paper_n, label))
    share = edge_share(series, run["metrics"].get("t_init_flaw"), damage_points_at(run["metrics"], DAMAGE_AT))
    if share:
        share.text += label
        out.append(share)
    if name in src.alt_runs:
        alt = other_reading("n_11_3", src.alt_runs[name])
        out.append(alt)
        out.append(snapshot_threshold(src.runs_dir / src.alt_runs[name]["name"], paper_n,
                                      f" ({src.alt_runs[name]['name']})"))
    return out


def check_run(key, run, what, reading):
    value = run_value(run["metrics"], key)
    return Check(f"{what} ({run['name']}): {shown(key, value)}", value=value, reading=reading, name=what)


def time_checks(name, key, run, paper, src):
    out = []
    if name in src.alt_runs:
        out.append(other_reading(key, src.alt_runs[name]))
    # A check that is no other reading and gives the scene run's own value says nothing new.
    own = run_value(run["metrics"], key)
    out += [check_run(key, r, what, reading) for r, what, reading in src.check_runs.get(name, [])
            if reading or run_value(r["metrics"], key) != own]
    dt = dt_spread(name, key, src.breaks, paper)
    if dt:
        out.append(dt)
    out.append(calibration_note(name, run["scene"]))
    return out


def checks_of(name, key, paper, src):
    """The checks of one (scene, metric) difference, in the order of the page."""
    run = src.runs[name]
    readings = src.ensembles.get(name, {})
    row = readings.get("", {}).get(METRICS[key][1])
    out = []
    if row:
        out.append(ensemble_spread(key, row, paper))
        out += weibull_readings(key, readings)
    label = " (seed-1 scene run)" if row else ""
    if is_count(key):
        out += count_checks(name, run, paper, src, label)
    else:
        out += time_checks(name, key, run, paper, src)
    return out


def conclusion(key, paper, checks):
    """The plain sentence of a difference: which checks reproduce the paper's value, or the
    closest one when none does."""
    valued = [c for c in checks if c.value is not None]
    hits = [c for c in valued if not differs(key, c.value, paper)]
    needs = [c.need for c in checks if c.need]
    tail = f" Matching needs {' or '.join(needs)}." if needs else ""
    if hits:
        return ("Reproduced within one sample or 10 % by " +
                "; ".join(f"{c.name} ({shown(key, c.value)})" for c in hits) + "." + tail)
    readings = [c for c in checks if c.reading]
    lead = ("No reading of the paper tried reproduces it" if readings
            else "No other reading of the paper applies here, and no check tried reproduces it")
    if not valued:
        return lead + ": no run here measures another value of it." + tail
    best = min(valued, key=lambda c: abs(c.value - paper))
    return (f"{lead}: closest is {best.name}, {shown(key, best.value)} "
            f"({gap(key, best.value, paper)} from the paper)." + tail)
