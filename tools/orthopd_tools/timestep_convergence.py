"""Which metrics of the time-step study converge in dt, and why the others do not: the
spread of each metric's difference from the reference over the scenes at each dt, what the
finer run (5e-9 s) says of the reference itself, and the section's sentences that read them
(docs/edge-damage.md and docs/model.md section 11 give the mechanism)."""

from orthopd_tools.markdown import table
from orthopd_tools.timestep import REFERENCE_DT, REFERENCE_PRECISION, is_finer
from orthopd_tools.timestep_choice import DAMAGE_TOLERANCE, SAMPLE, damage_difference, time_difference

# The metrics whose convergence in dt the section reads: (key, label, tolerance); "damage first"
# and "damage last" are the scene's earliest and latest damage_at counts.
CONVERGENCE = [("t_break", "first broken bond", SAMPLE), ("t_init", "t_init", SAMPLE),
               ("t_init_flaw", "t_init_flaw", SAMPLE), ("t_edge", "t_edge", SAMPLE), ("t_fail", "t_fail", SAMPLE),
               ("damage first", "damage points, earliest damage_at", DAMAGE_TOLERANCE),
               ("damage last", "damage points, latest damage_at", DAMAGE_TOLERANCE)]


def convergence(scenes):
    """{metric key: {dt: Spread}} over the double runs other than the reference."""
    out = {}
    for key, _, tol in CONVERGENCE:
        out[key] = {}
        for ref, rows in scenes.values():
            for r in rows:
                if r is not ref and r["precision"] == REFERENCE_PRECISION:
                    out[key].setdefault(r["dt_s"], Spread(tol)).add(metric_difference(key, r, ref))
    return out


class Spread:
    """The differences of one metric at one dt over the scenes: how many are within the
    tolerance, the largest of those that exist, and how many happened in one run only."""

    def __init__(self, tol):
        self.tol, self.within, self.n, self.worst, self.one_only = tol, 0, 0, 0.0, 0

    def add(self, d):
        self.n += 1
        if d is None:
            self.one_only += 1
            return
        self.worst = max(self.worst, abs(d))
        self.within += abs(d) <= self.tol * (1 + 1e-9)


def metric_difference(key, row, ref):
    if key.startswith("damage"):
        t = min(ref["damage"]) if key == "damage first" else max(ref["damage"])
        return damage_difference(row["damage"].get(t), ref["damage"][t])
    return time_difference(row[key], ref[key])


def convergence_lines(scenes):
    conv = convergence(scenes)
    dts = sorted({dt for per in conv.values() for dt in per})
    header = ["metric (tolerance)"] + [f"dt = {dt:.3g} s" for dt in dts] + ["reading"]
    body = []
    for key, name, tol in CONVERGENCE:
        tol_text = f"{tol * 1e6:g} us" if tol == SAMPLE else f"{100 * tol:g} %"
        body.append([f"{name} ({tol_text})"] + [spread_text(key, conv[key][dt]) for dt in dts] + [reading(key, conv[key])])
    return table(header, body)


def diff_text(key, d, digits=1):
    return f"{100 * d:.0f} %" if key.startswith("damage") else f"{d * 1e6:.{digits}f} us"


def spread_text(key, sp):
    return f"{sp.within}/{sp.n} ({diff_text(key, sp.worst)}" + (f"; {sp.one_only} in one run only)" if sp.one_only else ")")


def reading(key, per_dt):
    """What the spreads say: within the tolerance everywhere; the reference off the finer run
    in one scene at most, by two tolerances at most; not converged (the finer run moves the
    metric about as far as the next coarser dt); or converging."""
    if all(sp.within == sp.n for sp in per_dt.values()):
        return "within it at every dt"
    finer = [per_dt[dt] for dt in per_dt if is_finer(dt)]
    coarser = [per_dt[dt] for dt in sorted(per_dt) if not is_finer(dt)]
    if not finer or not coarser:
        return "moves with dt"
    f, c = finer[0], coarser[0]
    if f.within == f.n:
        return "converged at 1e-8 s (5e-9 s within it everywhere); coarser dt move it"
    if f.n - f.within <= 1 and f.worst <= 2 * f.tol * (1 + 1e-9):
        return f"converged but for {f.n - f.within} scene at 5e-9 s, off by {diff_text(key, f.worst)}"
    if f.n - f.within >= 0.5 * (c.n - c.within) and f.worst >= 0.5 * c.worst:
        return "not converged at 1e-8 s: 5e-9 s moves it about as far as 2e-8 s"
    return "converging: 5e-9 s moves it less than 2e-8 s"


def worst(scenes, names, key, pick):
    """The spread of metric `key` over the double runs of `names` whose dt `pick` accepts."""
    sp = Spread(SAMPLE if key.startswith("t") else DAMAGE_TOLERANCE)
    for s in names:
        ref, rows = scenes[s]
        for r in rows:
            if r is not ref and r["precision"] == REFERENCE_PRECISION and pick(r["dt_s"]):
                sp.add(metric_difference(key, r, ref))
    return sp


def by_place(sp_text, names):
    return f"{sp_text} ({len(names)} scene{'s' if len(names) != 1 else ''})"


def why_lines(scenes):
    """Why the metrics that move with dt do: numbers from the runs, the mechanism from
    docs/edge-damage.md (docs/model.md section 11)."""
    places = {}
    for s, (ref, _) in scenes.items():
        places.setdefault(ref["t_break_where"] or "none", []).append(s)
    early = [s for s, (ref, _) in scenes.items()
             if ref["t_init_flaw"] is not None and min(ref["damage"]) * 1e-9 < ref["t_init_flaw"]]
    finer, next_dt = is_finer, (lambda dt: abs(dt - 2 * REFERENCE_DT) <= 1e-9 * dt)
    coarse = lambda dt: not is_finer(dt)  # noqa: E731
    moves = "; ".join(f"{where} {by_place(diff_text('t', worst(scenes, names, 't_break', coarse).worst, 2), names)}"
                      for where, names in sorted(places.items()))
    init = "; ".join(f"{where} {diff_text('t', worst(scenes, names, 't_init', coarse).worst)}"
                     for where, names in sorted(places.items()))
    lines = ["Why (the mechanism: [edge-damage.md](edge-damage.md), docs/model.md section 11):", "",
             "- **The first broken bond and `t_init`.** Where the reference's first bond breaks, and how far "
             f"`t_break` moves over the grid: {moves}. `t_init`, the first damage point anywhere: {init}. At a "
             "free edge the front of the loading stretches the bonds to within a fraction of a percent of their "
             "critical stretch (edge-damage.md's probe), so the O(dt) change of that front decides when, and "
             "whether, they break; a bond at a grip's corner (the Weibull variants' weakest) or at a flaw breaks "
             "well above its threshold and hardly moves."]
    if early:
        lines.append(f"- **The early damage.** In {len(early)} scenes the earliest `damage_at` count comes before "
                     "`t_init_flaw`: it counts the edge and grip damage alone. It moves by up to "
                     f"{spread_note('damage', worst(scenes, early, 'damage first', next_dt))} at 2e-8 s and by "
                     f"{spread_note('damage', worst(scenes, early, 'damage first', finer))} at 5e-9 s: halving the "
                     "reference's dt moves it about as far as doubling it, so it has no converged value at these dt.")
    everywhere = list(scenes)
    lines.append("- **`t_fail` and the later counts.** `t_fail` moves by up to "
                 f"{spread_note('t', worst(scenes, everywhere, 't_fail', next_dt))} at 2e-8 s and by "
                 f"{spread_note('t', worst(scenes, everywhere, 't_fail', finer))} at 5e-9 s, the latest count by "
                 f"{spread_note('damage', worst(scenes, everywhere, 'damage last', finer))} at 5e-9 s. The "
                 "cracks from the flaws grow into a plate whose early damage differs from run to run, and "
                 "where they meet it decides when the grips separate. In section 5.2, where nothing breaks "
                 f"before the flaw, the latest counts are {plate_counts(scenes)} points: a few points are 5 %. These "
                 "differences are the spread of the metric at the paper's dt, not an error a smaller dt removes.")
    lines.append("- **`t_init_flaw` and `t_edge`** are read at the flaw's own crack: their rows in the table above.")
    lines.append(energy_line(scenes))
    return lines


def plate_counts(scenes):
    counts = [max(ref["damage"].items())[1] for s, (ref, _) in scenes.items() if ref["section"] == "5.2"]
    return f"{min(counts)} to {max(counts)}" if counts else "none"


def spread_note(key, sp):
    note = diff_text(key, sp.worst)
    return note + (f" ({sp.one_only} of {sp.n} happen in one run only)" if sp.one_only else "")


def energy_line(scenes):
    per = [(r["max_energy_ratio"] - 1) / r["dt_s"] for _, rows in scenes.values() for r in rows
           if r["precision"] == REFERENCE_PRECISION and r["max_energy_ratio"] > 1.001]
    if not per:
        return "- **Energy ratio**: within 0.1 % of 1 in every run."
    return (f"- **Energy ratio.** Where it exceeds 1 by more than 0.1 %, its excess is in proportion to dt: "
            f"{min(per) * 1e-8:.4f} to {max(per) * 1e-8:.4f} per 1e-8 s of dt over those runs: a term of first "
            "order in dt between the energies the detector compares (its source is not examined here), far "
            "below the blow-up detector's threshold of 2.")
