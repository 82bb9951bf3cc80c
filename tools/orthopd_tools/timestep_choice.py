"""What the time-step study accepts and picks: a setting's differences from its scene's
reference, whether they are within the criteria, the cheapest setting of a scene and the one
setting (dt, precision) that meets the criteria in every scene.

Rows are tools/orthopd_tools/timestep.py's: times in s (None: never happened), "damage" the
damage points by sample time (ns), "loop_s" the time loop's wall time."""

FLAW_METRICS = ("t_init_flaw", "t_edge", "t_fail")
SAMPLE = 1e-7              # s: one sample of the crack times (metrics.interval)
DAMAGE_TOLERANCE = 0.05    # relative, each of the scene's damage_at counts
SLACK = 1e-9               # of a tolerance: a difference of exactly one sample is within it


def time_difference(value, ref):
    """value - ref (s); 0 when neither happened; None when only one of them did."""
    if value is None and ref is None:
        return 0.0
    if value is None or ref is None:
        return None
    return value - ref


def damage_difference(count, ref):
    """(count - ref) / ref; 0 for two zeros, None for a count missing or a zero reference
    against a non-zero count (no relative difference is small then)."""
    if count is None:
        return None
    if ref == 0:
        return 0.0 if count == 0 else None
    return (count - ref) / ref


def failures(row, ref, sample=SAMPLE, damage_tolerance=DAMAGE_TOLERANCE):
    """The criteria a row misses against its reference, by name ([] when it meets them all):
    each flaw metric within one sample (a metric missing in one run only fails), each damage
    count of the reference within damage_tolerance (a count the row lacks fails)."""
    out = []
    for key in FLAW_METRICS:
        d = time_difference(row[key], ref[key])
        if d is None or abs(d) > sample * (1 + SLACK):
            out.append(key)
    for t, n in sorted(ref["damage"].items()):
        d = damage_difference(row["damage"].get(t), n)
        if d is None or abs(d) > damage_tolerance * (1 + SLACK):
            out.append(f"damage at {t / 1e3:g} us")
    return out


def largest_errors(row, ref):
    """The largest |difference| of the flaw metrics (s; None when one of them happened in one
    run only) and of the damage counts (relative; None likewise)."""
    times = [time_difference(row[k], ref[k]) for k in FLAW_METRICS]
    counts = [damage_difference(row["damage"].get(t), n) for t, n in ref["damage"].items()]
    return (None if None in times else max(map(abs, times)), None if None in counts else max(map(abs, counts), default=0.0))


def flaw_failures(row, ref):
    """The flaw metrics alone of failures()."""
    return [f for f in failures(row, ref) if f in FLAW_METRICS]


def candidate(row, ref):
    """A setting to choose: not finer than the reference (a finer run checks the reference)."""
    return row["dt_s"] >= ref["dt_s"] * (1 - 1e-9)


def cheapest(rows, ref, missed=failures):
    """The candidate row of least loop time among those that miss none of the criteria
    against ref (ref itself meets them), or None when none does."""
    ok = [r for r in rows if candidate(r, ref) and not missed(r, ref)]
    return min(ok, key=lambda r: r["loop_s"]) if ok else None


def setting(row):
    return (row["dt_s"], row["precision"])


def common_setting(rows_by_scene, refs, precision, missed=failures):
    """The largest dt at which every scene has a candidate run in `precision` that misses none
    of the criteria, or None. rows_by_scene and refs are keyed by scene; a scene with no run at
    a dt fails it."""
    passing = None
    for scene, rows in rows_by_scene.items():
        ref = refs[scene]
        ok = {r["dt_s"] for r in rows if r["precision"] == precision and candidate(r, ref) and not missed(r, ref)}
        passing = ok if passing is None else {dt for dt in passing if any(abs(dt - o) <= 1e-9 * dt for o in ok)}
    return max(passing) if passing else None
