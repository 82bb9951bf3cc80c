"""Mixed precision against double at the same dt (docs/model.md section 19), for the time-step
study's section of docs/accuracy.md: per scene and dt, the largest difference of the flaw
metrics and of the damage counts of the mixed run from the double run of that dt, and whether
it is within one sample (0.1 us) and MIXED_DAMAGE_TOLERANCE."""

from orthopd_tools.markdown import table
from orthopd_tools.timestep_choice import SAMPLE, failures, largest_errors

MIXED_DAMAGE_TOLERANCE = 0.02  # relative: what mixed precision may move a damage count at a fixed dt


def pairs(scenes):
    """{dt: [(scene, double row, mixed row)]} over the dt where both precisions ran."""
    out = {}
    for scene, (_, rows) in scenes.items():
        double = {r["dt_s"]: r for r in rows if r["precision"] == "double"}
        for r in rows:
            if r["precision"] == "mixed" and r["dt_s"] in double:
                out.setdefault(r["dt_s"], []).append((scene, double[r["dt_s"]], r))
    return dict(sorted(out.items()))


def within(mixed, double):
    return not failures(mixed, double, SAMPLE, MIXED_DAMAGE_TOLERANCE)


def cell(mixed, double):
    t_err, n_err = largest_errors(mixed, double)
    t = "n/a" if t_err is None else f"{t_err * 1e6:.1f}"
    n = "n/a" if n_err is None else f"{100 * n_err:.1f} %"
    return f"{t} / {n}" + ("" if within(mixed, double) else " (out)")


def precision_lines(scenes):
    """The table (a row per scene, a column per dt) and a line per dt of the scenes within."""
    by_dt = pairs(scenes)
    if not by_dt:
        return []
    names = list(scenes)
    cells = {(s, dt): cell(m, d) for dt, ps in by_dt.items() for s, d, m in ps}
    body = [[s] + [cells.get((s, dt), "") for dt in by_dt] for s in names]
    lines = ["### Mixed against double at the same dt", "",
             "Each mixed-precision run against the double run of the same dt: the largest difference of",
             "`t_init_flaw`, `t_edge` and `t_fail` (us) / of the damage counts; *(out)* where it is more than",
             f"one sample or {100 * MIXED_DAMAGE_TOLERANCE:g} % (a metric in one run only counts as out).", ""]
    lines += table(["scene"] + [f"dt = {dt:.3g} s" for dt in by_dt], body) + [""]
    for dt, ps in by_dt.items():
        out = [s for s, d, m in ps if not within(m, d)]
        energy = max(abs(m["max_energy_ratio"] - d["max_energy_ratio"]) for _, d, m in ps)
        lines.append(f"- dt = {dt:.3g} s: {len(ps) - len(out)} of {len(ps)} scenes within"
                     + (f" (out: {', '.join(out)})" if out else "")
                     + f"; the energy ratio moves by at most {energy:.1e}.")
    return lines + [""]
