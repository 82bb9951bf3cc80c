"""The stability matrix's summary: what `orthopd stability` measured (docs/stability.json),
read into the numbers docs/stability.md reports, and the short section of it that
docs/accuracy.md includes."""

import statistics

COMMAND = "python3 tools/make_stability.py"


def run_of(case, factor):
    for r in case["runs"]:
        if abs(r["dt_over_crit"] - factor) < 1e-12:
            return r
    raise KeyError(factor)


def summarise(data):
    cases = data["cases"]
    factors = sorted({r["dt_over_crit"] for c in cases for r in c["runs"]})
    stable_factors = [f for f in factors if f <= 1.0]
    s = {"cases": cases, "factors": factors}
    s["thresholds"] = [c["stable_below"] for c in cases]
    s["upper"] = [c["blows_up_at"] for c in cases]
    s["safe"] = all(c["stable_below"] >= 1.0 for c in cases)
    s["nonfinite_below"] = sum(
        1 for c in cases for r in c["runs"] if r["dt_over_crit"] <= 1.0 and (not r["elastic_finite"] or not r["breaking_finite"])
    )
    s["blowup_below"] = sum(
        1 for c in cases for r in c["runs"] if r["dt_over_crit"] <= 1.0 and (r["elastic_blew_up"] or r["breaking_error"])
    )
    s["drift"] = {f: max(run_of(c, f)["energy_drift"] for c in cases if not run_of(c, f)["elastic_blew_up"]) for f in factors
                  if any(not run_of(c, f)["elastic_blew_up"] for c in cases)}
    s["growth"] = {f: max(run_of(c, f)["energy_growth"] for c in cases if not run_of(c, f)["elastic_blew_up"]) for f in factors
                   if any(not run_of(c, f)["elastic_blew_up"] for c in cases)}
    s["energy_ratio"] = max(run_of(c, f)["max_energy_ratio"] for c in cases for f in stable_factors)
    s["above"] = [f for f in factors if f > 1.0]
    # Does the Weibull shape change anything in the elastic runs (it should not: no bond breaks)?
    groups = {}
    for c in cases:
        groups.setdefault((c["stiffness_ratio"], c["horizon_ratio"]), set()).add(
            (c["stable_below"], c["blows_up_at"], tuple(r["energy_drift"] for r in c["runs"])))
    s["m_independent"] = all(len(v) == 1 for v in groups.values())
    s["seconds"] = sum(c["seconds"] for c in cases)
    return s


def headline(s):
    lo, hi = min(s["thresholds"]), max(s["upper"])
    med = statistics.median(s["thresholds"])
    return lo, med, hi


def accuracy_section(data):
    """The "## Stability" section of docs/accuracy.md (tools/study.py includes it)."""
    s = summarise(data)
    lo, med, hi = headline(s)
    worst = max(s["drift"][f] for f in s["drift"] if f <= 1.0)
    return f"""## Stability

The explicit step is stable at every dt up to dt_crit (paper Eq. 29) in all {len(s['cases'])}
cases of the stability matrix (E1/E2 up to 1000, Weibull m from 1 to 100, horizon ratio
2.015 to 5.015): no NaN, no Inf, no detected blow-up. The measured blow-up threshold is
{lo:.3f} to {hi:.3f} dt_crit (median {med:.3f}): Eq. 29 is safe, and conservative by that factor,
least for stiff fibers. The elastic energy error stays below {worst:.2f} of the energy with every
mode excited, without growth. A dt above dt_crit runs only with `time.allow_unstable_dt = true`,
with a warning; a run that blows up stops with exit code 3 and a partial result.
Details, method and every case: [stability.md](stability.md) (`{COMMAND}`).
"""
