#!/usr/bin/env python3
"""Writes docs/stability.md (and the "## Stability" section of docs/accuracy.md) from the
stability matrix: `orthopd stability` over E1/E2 x Weibull m x horizon ratio, each at
dt = 0.5, 0.9, 1.0, 1.1 x dt_crit, plus the bisected blow-up threshold of dt.

    python3 tools/make_stability.py [--orthopd build/orthopd] [--json FILE] [--out docs/stability.md]

Without --json it runs `orthopd stability --threads 2` (the full factorial, 64 cases: a few
minutes on 2 cores) and keeps its JSON in docs/stability.json; with --json it reads an
earlier one. Every number in the output comes from that JSON. Relative paths are taken from
the repository root, wherever the script is started from.
"""

import argparse
import json
import re
import statistics
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
COMMAND = "python3 tools/make_stability.py"


def fmt_ratio(x):
    return f"{x:.3f}"


def by(cases, key):
    out = {}
    for c in cases:
        out.setdefault(c[key], []).append(c)
    return out


def run_of(case, factor):
    for r in case["runs"]:
        if abs(r["dt_over_crit"] - factor) < 1e-12:
            return r
    raise KeyError(factor)


def breaking_outcome(run):
    if not run["breaking_error"]:
        return f"ran, {run['broken_bonds']} bonds broke"
    if run["breaking_blew_up"]:
        return "blow-up detected"
    return "non-finite"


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


def threshold_table(s):
    cases = s["cases"]
    ratios = sorted({c["stiffness_ratio"] for c in cases})
    horizons = sorted({c["horizon_ratio"] for c in cases})
    lines = ["| E1/E2 \\ delta/dx | " + " | ".join(f"{h:g}" for h in horizons) + " |",
             "|---|" + "---:|" * len(horizons)]
    for e in ratios:
        row = []
        for h in horizons:
            sel = [c for c in cases if c["stiffness_ratio"] == e and c["horizon_ratio"] == h]
            lo = min(c["stable_below"] for c in sel)
            hi = max(c["blows_up_at"] for c in sel)
            row.append(f"{lo:.3f} .. {hi:.3f}")
        lines.append(f"| {e:g} | " + " | ".join(row) + " |")
    return "\n".join(lines)


def full_table(s):
    f = s["factors"]
    head = ("| E1/E2 | m | delta/dx | dt_crit [s] | " + " | ".join(f"drift at {x:g}" for x in f) +
            " | growth (<= 1.0) | breaking runs (<= 1.0): max E/budget | breaking at " +
            ", ".join(f"{x:g}" for x in s["above"]) + " | stable .. blows up [dt_crit] |")
    lines = [head, "|" + "---:|" * (4 + len(f) + 2) + "---|---:|"]
    for c in s["cases"]:
        drifts = []
        for x in f:
            r = run_of(c, x)
            drifts.append("blew up" if r["elastic_blew_up"] else f"{r['energy_drift']:.2e}")
        growth = max(run_of(c, x)["energy_growth"] for x in f if x <= 1.0)
        ratio = max(run_of(c, x)["max_energy_ratio"] for x in f if x <= 1.0)
        above = "; ".join(breaking_outcome(run_of(c, x)) for x in s["above"])
        lines.append(f"| {c['stiffness_ratio']:g} | {c['weibull_m']:g} | {c['horizon_ratio']:g} | {c['dt_crit_s']:.4e} | " +
                     " | ".join(drifts) + f" | {growth:.4f} | {ratio:.4f} | {above} | "
                     f"{c['stable_below']:.3f} .. {c['blows_up_at']:.3f} |")
    return "\n".join(lines)


def headline(s):
    lo, hi = min(s["thresholds"]), max(s["upper"])
    med = statistics.median(s["thresholds"])
    return lo, med, hi


def write_stability(data, s, out):
    lo, med, hi = headline(s)
    drift_lines = "\n".join(
        f"| {f:g} | {s['drift'][f]:.3f} | {s['growth'][f]:.4f} |" for f in s["factors"] if f in s["drift"])
    above = s["above"]
    above_counts = {}
    for f in above:
        runs = [run_of(c, f) for c in s["cases"]]
        above_counts[f] = (sum(1 for r in runs if r["elastic_blew_up"]),
                           sum(1 for r in runs if r["breaking_blew_up"]),
                           sum(1 for r in runs if r["breaking_error"] and not r["breaking_blew_up"]))
    above_text = "; ".join(
        f"at {f:g} dt_crit the elastic run blew up in {a[0]} of {len(s['cases'])} cases, the breaking run was stopped "
        f"by the detector in {a[1]} and went non-finite in {a[2]}" for f, a in above_counts.items())
    text = f"""# Stability of the explicit step on stiff and extreme cases

Generated by `{COMMAND}` (it runs `orthopd stability`, {len(s['cases'])} cases in
{s['seconds']:.0f} s of run time here, and keeps the raw results in
[stability.json](stability.json)); revision `{data['revision']}`. The physics tier runs each
axis around a base case of the same matrix in CI (`ctest -R StabilityMatrix`).

## What is run

Every combination of E1/E2 in {{1, 12.5, 100, 1000}}, Weibull m in {{1, 2, 5, 100}} and
horizon ratio delta/dx in {{2.015, 3.015, 4.015, 5.015}} (full factorial, {len(s['cases'])}
cases), on a 12 mm x 12 mm plate of 24 x 24 points (dx = 0.5 mm, E2 = 8.6 GPa,
rho = 1800 kg/m^3, fibers along x, the plate pulled along y). E1/E2 = 1 is the
improved-isotropic model: the orthotropic model with E1 = E2 is the same micromodulus with no
fiber part, and the orthotropic model refuses E1 <= E2. Each case runs at dt = {', '.join(f'{f:g}' for f in s['factors'])} x dt_crit
(paper Eq. 29; the refusal overridden with `time.allow_unstable_dt` above 1):

- **elastic run**: the plate with its grips held and critical stretch 1000 (no bond breaks),
  started from random velocities (every lattice mode excited, the fastest included),
  {data['elastic_steps']} steps; the energy E = kinetic + strain every 10 steps. *Drift* is
  max |E - E0| / E0, *growth* the peak of E over the second half of the run over its peak
  over the first half;
- **breaking run**: the same plate with a 4 mm central crack, critical stretch 0.003 times
  the Weibull factor, contact on, both grips pulled apart at 5 m/s (reached by a 0.5 us ramp)
  for {data['breaking_end_s'] * 1e6:g} us, sampled every 5 steps, through `run_model` (the run
  loop of every scene): it stops on a non-finite value or when the blow-up detector fires;
- **threshold**: bisection of dt (in multiples of dt_crit, to {data['bisection_tolerance']:g})
  between the largest dt whose elastic run stays below {data['growth_factor']:g} E0 for
  {data['bisection_steps']} steps and the smallest that goes above (or non-finite). A mode
  just above its limit grows by about 1 + 2 sqrt(2 eps) per step (dt = (1 + eps) x its
  limit), so {data['bisection_steps']} steps resolve the threshold to well below the
  bisection's step. The factor is large on purpose: a *stable* mode near its limit swings,
  Verlet's measured energy of a mode reaching 1 / (1 - (omega dt / 2)^2) times its start, so
  with every mode excited a factor of 2 calls dt a few percent below the limit unstable (it
  did, in a first version of this study: thresholds down to 1.04 dt_crit for E1/E2 = 1000,
  where the loaded plate still ran stably at 1.1).

## Results

- **No NaN or Inf at or below dt_crit**: {s['nonfinite_below']} non-finite runs and
  {s['blowup_below']} detected blow-ups among the {2 * len(s['cases']) * sum(1 for f in s['factors'] if f <= 1.0)}
  elastic and breaking runs at dt <= dt_crit.
- **Eq. 29 is safe in every case**: {'yes' if s['safe'] else 'NO'}: the measured threshold
  is {lo:.3f} to {hi:.3f} dt_crit (median {med:.3f}), so Eq. 29 is conservative by a factor
  {lo:.2f} to {hi:.2f}. It is least conservative for stiff fibers (large E1/E2: the fiber
  bonds along one line dominate the sum of Eq. 29, and the fastest mode of such a line
  comes close to that sum) and most for the isotropic material with a large horizon (the
  sum of Eq. 29 counts every bond at full strength in every direction).
- **Energy drift in the elastic run**, the bound with energy spread over every mode (growth:
  the peak energy of the second half of each run over that of the first half; an unstable run
  grows by orders of magnitude):

  | dt / dt_crit | max drift, all cases | max growth |
  |---:|---:|---:|
{chr(10).join('  ' + l for l in drift_lines.splitlines())}

  This is Verlet's bounded energy error, not a drift that accumulates: its size is that
  of the fastest modes, which carry their share of the energy here; near its stability
  limit a mode's measured energy swings by a factor 1 / (1 - (omega dt / 2)^2). In a run
  loaded by its grips the fastest modes carry almost nothing: the physics tier's balance
  over 2,000 steps at 0.8 dt_crit is 1e-4 % of the grip work
  (`Dynamics.EnergyIsConservedOver2000Steps`).
- **Breaking runs** at dt <= dt_crit held at most {s['energy_ratio']:.4f} times the energy
  they were given (at t = 0 plus grip work; bonds breaking only dissipate, so above 1 is the
  integration error of the energies and of the grip work, largest where the 0.5 us ramp is
  only a few steps long): the run loop's detector, at {data['blow_up_energy_factor']:g}, leaves a margin
  of {data['blow_up_energy_factor'] / s['energy_ratio']:.2f}. In a loaded run the fastest modes carry
  little of the energy, which is why a factor of 2 is safe there and not in the free
  vibration above.
  Above dt_crit: {above_text}.
- **The Weibull shape m changes nothing in the elastic runs**: {'yes, the same drift and thresholds to the bit for every m' if s['m_independent'] else 'NO: they differ'}
  (no bond breaks, so the critical stretches play no part); it changes the breaking runs.

Threshold (stable .. blows up, in dt_crit) by stiffness ratio and horizon, over the four m:

{threshold_table(s)}

## The blow-up detector

An unstable step does not go NaN quickly in a run whose bonds can break: the unstable mode
breaks its bonds, the pieces fly apart at tens of m/s, and the run goes on (measured on the
command-line test plate, `tests/fixtures/small-crack.toml`, at dt = 2 dt_crit with
`--set time.dt=3.8256e-7 --set metrics.interval=3.8256e-7 --set time.allow_unstable_dt=true`
and velocity snapshots: the fastest point moves at 56 m/s after 4 us, against a P-wave speed
of 2,318 m/s). What no
stable run can do is hold more energy than it was given, so at every sampling step the run
loop compares kinetic + strain energy (kinetic alone in a run that does not track the
strain energy: never larger) with the energy at t = 0 plus the work of the grips, and stops
above {data['blow_up_energy_factor']:g} times that: exit code 3, the step, the fastest point and its
coordinates, and the likely cause ("dt = 2 dt_crit is above the stable step dt_crit = ...");
the series and snapshots written before stay, `metrics.json` says `"status": "partial"`.
It costs one pass over the points per sample (the kinetic energy, which runs that write a
series compute anyway). A speed limit (a point faster than the P-wave speed) was not taken:
in the breaking runs above the blow-up saturates far below it.

## All cases

Drift at each dt (elastic run; "blew up" where it did), the largest growth and breaking-run
energy ratio at dt <= dt_crit, the breaking runs above dt_crit, and the threshold bracket.

{full_table(s)}
"""
    out.write_text(text)
    return lo, med, hi


def write_accuracy_section(data, s, path):
    lo, med, hi = headline(s)
    worst = max(s["drift"][f] for f in s["drift"] if f <= 1.0)
    section = f"""## Stability

The explicit step is stable at every dt up to dt_crit (paper Eq. 29) in all {len(s['cases'])}
cases of the stability matrix (E1/E2 up to 1000, Weibull m from 1 to 100, horizon ratio
2.015 to 5.015): no NaN, no Inf, no detected blow-up. The measured blow-up threshold is
{lo:.3f} to {hi:.3f} dt_crit (median {med:.3f}): Eq. 29 is safe, and conservative by that factor,
least for stiff fibers. The elastic energy error stays below {worst:.2f} of the energy with every
mode excited, without growth. A dt above dt_crit runs only with `time.allow_unstable_dt = true`,
with a warning; a run that blows up stops with exit code 3 and a partial result.
Details, method and every case: [stability.md](stability.md) (`{COMMAND}`).
"""
    if path.exists():
        text = path.read_text()
        if "## Stability" in text:
            text = re.sub(r"## Stability\n.*?(?=\n## |\Z)", section.rstrip("\n") + "\n", text, flags=re.S)
        else:
            text = text.rstrip("\n") + "\n\n" + section
    else:
        text = "# Accuracy\n\n" + section
    path.write_text(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--orthopd", default="build/orthopd")
    ap.add_argument("--json", help="read this stability JSON instead of running orthopd stability")
    ap.add_argument("--out", default="docs/stability.md")
    ap.add_argument("--accuracy", default="docs/accuracy.md")
    a = ap.parse_args()
    out = REPO / a.out
    if a.json:
        data = json.loads((REPO / a.json).read_text())
    else:
        raw = out.with_suffix(".json")
        subprocess.run([str(REPO / a.orthopd), "stability", "--threads", "2", "--out", str(raw)], check=True)
        data = json.loads(raw.read_text())
    s = summarise(data)
    lo, med, hi = write_stability(data, s, out)
    write_accuracy_section(data, s, REPO / a.accuracy)
    print(f"wrote {out}: threshold {lo:.3f} .. {hi:.3f} dt_crit (median {med:.3f}), "
          f"safe: {s['safe']}")
    return 0 if s["safe"] and s["nonfinite_below"] == 0 and s["blowup_below"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
