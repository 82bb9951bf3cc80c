"""tools/study.py's timestep part on synthetic rows: the criteria (flaw metrics within one
sample, a metric missing in both runs equal and in one a miss, damage counts within 5 %, a zero
reference count), the cheapest setting of a scene (never a run finer than the reference), the
one setting for every scene, mixed against double at the same dt (one sample, 2 %), the dt grid (steps dividing the sampling interval up to 0.9
dt_crit), and the page's time-step block rewritten alone, the rest of the page kept.

    python3 test_timestep_study.py ORTHOPD FIXTURE REPO
"""

import sys
from pathlib import Path

from common import Checks

US = 1e-6


def row(dt, loop, precision="double", t_init_flaw=8.0 * US, t_edge=10.0 * US, t_fail=12.0 * US, damage=None):
    return {"scene": "s", "dt_s": dt, "precision": precision, "loop_s": loop, "t_init_flaw": t_init_flaw,
            "t_edge": t_edge, "t_fail": t_fail, "damage": {7500: 100, 11300: 1000} if damage is None else damage}


def criteria(c, choice):
    ref = row(1e-8, 3.0)
    c.check(choice.failures(ref, ref) == [], "the reference meets its own criteria")
    c.check(choice.failures(row(2e-8, 1.5, t_fail=12.1 * US), ref) == [], "one sample (0.1 us) is within")
    c.check(choice.failures(row(2e-8, 1.5, t_fail=12.2 * US), ref) == ["t_fail"], "two samples are not")
    c.check(choice.failures(row(2e-8, 1.5, t_edge=9.85 * US), ref) == ["t_edge"], "1.5 samples early are not")
    never = row(1e-8, 3.0, t_fail=None)
    c.check(choice.failures(row(2e-8, 1.5, t_fail=None), never) == [], "never in both runs counts as equal")
    c.check(choice.failures(row(2e-8, 1.5), never) == ["t_fail"], "a failure only in the row is a miss")
    c.check(choice.failures(never, ref) == ["t_fail"], "a failure only in the reference is a miss")
    c.check(choice.failures(row(2e-8, 1.5, damage={7500: 105, 11300: 950}), ref) == [], "5 % either way is within")
    c.check(choice.failures(row(2e-8, 1.5, damage={7500: 106, 11300: 1000}), ref) == ["damage at 7.5 us"],
            "6 % is not, and names the count's time")
    c.check(choice.failures(row(2e-8, 1.5, damage={7500: 100}), ref) == ["damage at 11.3 us"], "a count missing")
    zero = row(1e-8, 3.0, damage={7500: 0})
    c.check(choice.failures(row(2e-8, 1.5, damage={7500: 0}), zero) == [], "0 against 0 is equal")
    c.check(choice.failures(row(2e-8, 1.5, damage={7500: 2}), zero) == ["damage at 7.5 us"], "2 against 0 is a miss")
    c.check(choice.largest_errors(row(2e-8, 1.5, t_edge=10.3 * US, damage={7500: 90, 11300: 1020}), ref)
            == (abs(10.3 * US - 10.0 * US), abs(90 - 100) / 100), "largest errors")
    c.check(choice.largest_errors(row(2e-8, 1.5, t_fail=None), ref)[0] is None, "largest error of a missing metric")
    c.check(choice.flaw_failures(row(2e-8, 1.5, t_fail=13 * US, damage={7500: 10}), ref) == ["t_fail"],
            "the flaw metrics alone")


def mixed_against_double(c, precision):
    double = row(1e-8, 3.0)
    double["max_energy_ratio"] = 1.01
    same = dict(row(1e-8, 1.8, precision="mixed", t_fail=12.1 * US, damage={7500: 102, 11300: 980}), max_energy_ratio=1.01)
    off = dict(row(1e-8, 1.8, precision="mixed", damage={7500: 103, 11300: 1000}), max_energy_ratio=1.01)
    c.check(precision.within(same, double), "one sample and 2 % are within")
    c.check(not precision.within(off, double), "3 % is not")
    scenes = {"a": (double, [double, same]), "b": (double, [double, off])}
    lines = "\n".join(precision.precision_lines(scenes))
    c.check("1 of 2 scenes within (out: b)" in lines, "the line per dt names the scene out")
    c.check("(out)" in lines and "0.1 / 2.0 %" in lines, f"the table's cells: {lines}")


def choosing(c, choice):
    ref = row(1e-8, 3.0)
    rows = [ref, row(5e-9, 0.5),  # finer than the reference and (on a busy machine) quicker: never chosen
            row(2e-8, 1.6), row(2.5e-8, 1.2, t_fail=12.3 * US), row(5e-8, 0.7, damage={7500: 50, 11300: 1000}),
            row(1e-8, 1.4, precision="mixed")]
    best = choice.cheapest(rows, ref)
    c.check((best["dt_s"], best["precision"]) == (1e-8, "mixed"), f"cheapest within the criteria: {best}")
    c.check(choice.cheapest(rows, ref, choice.flaw_failures)["dt_s"] == 5e-8, "cheapest within the flaw metrics")
    c.check(choice.cheapest([ref, row(2e-8, 1.0, t_fail=None)], ref) is ref, "nothing cheaper: the reference")
    c.check(choice.cheapest([row(2e-8, 1.0, t_fail=None)], ref) is None, "none within the criteria")

    other_ref = row(1e-8, 3.0, t_fail=None)
    by_scene = {"a": rows, "b": [other_ref, row(2e-8, 1.6, t_fail=None), row(2.5e-8, 1.2, t_fail=None),
                                 row(5e-8, 0.7), row(1e-8, 1.4, precision="mixed", t_fail=None)]}
    refs = {"a": ref, "b": other_ref}
    c.check(choice.common_setting(by_scene, refs, "double") == 2e-8, "the largest dt within them in every scene")
    c.check(choice.common_setting(by_scene, refs, "mixed") == 1e-8, "mixed: 1e-8 s")
    by_scene["b"] = [other_ref, row(1e-8, 1.4, precision="mixed")]
    c.check(choice.common_setting(by_scene, refs, "double") == 1e-8, "a dt one scene lacks fails it: the reference")
    c.check(choice.common_setting(by_scene, refs, "mixed") is None, "mixed misses in scene b: none")


def grid(c, timestep):
    dts = timestep.dt_grid(6.95e-8, 1e-7)
    c.check(dts == [5e-9, 1e-8, 2e-8, 2.5e-8, 1e-7 / 3, 5e-8], f"concrete's grid {dts}")
    c.check(timestep.dt_grid(1.2e-7, 1e-7)[-1] == 1e-7, "0.9 dt_crit above the interval: the interval itself")
    c.check(timestep.dt_grid(4e-8, 1e-7)[-1] == 1e-7 / 3, "0.9 dt_crit = 3.6e-8 s: 1e-7 / 3")
    c.check(timestep.dt_grid(3e-8, 1e-7)[-1] == 1e-7 / 4, "0.9 dt_crit = 2.7e-8 s: 2.5e-8 s")
    c.check(timestep.setting_sets(2e-8, "double") == ["time.dt=2e-08"], "double passes no precision key")
    c.check(timestep.setting_sets(2e-8, "mixed")[1] == 'numerics.precision="mixed"', "mixed passes its key")
    c.check(len(timestep.SCENES) == 16 and "concrete-30" not in timestep.SCENES, "the paper's 16 dynamic scenes")


def page(c, markdown):
    text = "# Accuracy\n\n## Beam\n\nbeam\n\n## Stability\n\nend\n"
    first = "\n".join(markdown.block("timestep", ["## Time step and precision", "", "one"]))
    once = markdown.splice_block(text, "timestep", first, "## Stability")
    c.check(once.index("## Beam") < once.index("## Time step") < once.index("## Stability") and "beam" in once,
            f"inserted before the Stability section, the rest kept:\n{once}")
    second = "\n".join(markdown.block("timestep", ["## Time step and precision", "", "two"]))
    twice = markdown.splice_block(once, "timestep", second, "## Stability")
    c.check(twice == once.replace("\none\n", "\ntwo\n"), f"rewritten in place:\n{twice}")
    c.check(markdown.find_block(twice, "timestep") == second, "found again")
    c.check(markdown.find_block(text, "timestep") is None, "no block: None")


def main(orthopd, fixture, repo):
    c = Checks()
    sys.path.insert(0, str(Path(repo) / "tools"))
    from orthopd_tools import markdown, timestep, timestep_choice, timestep_precision

    criteria(c, timestep_choice)
    choosing(c, timestep_choice)
    mixed_against_double(c, timestep_precision)
    grid(c, timestep)
    page(c, markdown)
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
