"""tools/ensembles.py --report-only on stand-in ensembles: nine `orthopd ensemble` folders of
the command-line fixture made a Weibull scene (m = 10, 20, 30 for each fiber group's name;
2 seeds each, run to 12 us so that 11.3 us is sampled) for each reading of s0 (mean: the
fixture's s0; scale: s0 Gamma(1 + 1/m), in runs/scale/) and three plain runs as the
homogeneous references. The page, its CSV and its plot are written; each reading's tables
hold its ensembles' numbers as summary.json has them; each claim gets a verdict per reading;
the CSV has a row per reading, scene and metric; a scale folder made with the unscaled s0 is
refused.
    python3 test_ensembles.py ORTHOPD FIXTURE REPO
"""
import csv
import json
import math
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks

LONGER = ["--set", "time.end=1.2e-5", "--set", "metrics.damage_at=[2e-6, 1.13e-5]"]
S0 = 0.01  # the fixture's material.s0


def scaled(m):
    return S0 * math.gamma(1.0 + 1.0 / m)


def section(page, heading):
    """The text of a page from the `## ` heading that starts so to the next one."""
    start = page.find("\n" + heading)
    end = page.find("\n## ", start + 1)
    return "" if start < 0 else page[start:end if end > 0 else len(page)]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}{r.stderr}")


def main(orthopd, fixture, repo):
    c = Checks()
    with tempfile.TemporaryDirectory() as tmp:
        runs, docs = Path(tmp) / "runs", Path(tmp) / "docs"
        for group in ["iso", "0", "45"]:
            for m in [10, 20, 30]:
                run([orthopd, "ensemble", fixture, "--seeds", "2", "--threads", "1", "--out",
                     str(runs / f"concrete-{group}-m{m}"), "--set", f"material.weibull.m={m}", *LONGER])
                run([orthopd, "ensemble", fixture, "--seeds", "2", "--threads", "1", "--out",
                     str(runs / "scale" / f"concrete-{group}-m{m}"), "--set", f"material.weibull.m={m}",
                     "--set", f"material.s0={scaled(m)!r}", *LONGER])
            run([orthopd, "run", fixture, "--threads", "1", "--out", str(runs / "reference" / f"concrete-{group}"),
                 *LONGER])
        r = subprocess.run([sys.executable, str(Path(repo) / "tools" / "ensembles.py"), "--report-only", "--runs",
                            str(runs), "--docs", str(docs)], capture_output=True, text=True)
        c.check(r.returncode == 0, f"ensembles.py --report-only: {r.stdout}{r.stderr}")
        page = (docs / "ensembles.md").read_text() if (docs / "ensembles.md").is_file() else ""
        c.check(page.startswith("# The Weibull scenes as ensembles"), "the page is written")
        c.check("`nice -n 19 python3 tools/ensembles.py --seeds 2`" in page, "the page names its command")
        c.check((docs / "ensembles" / "metrics-vs-m.png").stat().st_size > 10000
                if (docs / "ensembles" / "metrics-vs-m.png").is_file() else False, "the plot is written")
        summary = json.loads((runs / "concrete-0-m20" / "summary.json").read_text())
        s = summary["metrics"]["t_init_flaw"]
        sections = {r: section(page, f"## The {r} reading: s0 is") for r in ["mean", "scale"]}
        c.check(all(sections.values()), "a section per reading (mean, scale)")
        c.check("0.951 s0 at m = 10" in page, "the page says what the scale reading does to the mean")
        for reading, folder in [("mean", runs), ("scale", runs / "scale")]:
            summary = json.loads((folder / "concrete-0-m20" / "summary.json").read_text())
            s = summary["metrics"]["t_init_flaw"]
            row = f"| `concrete-0-m20` | 20 | {s['n']}/2 | {s['mean'] / 1e-6:.2f} |"
            c.check(row in sections[reading], f"the {reading} reading's t_init_flaw table holds its mean ({row})")
            for claim in ["lower m -> earlier failure (t_fail): ",
                          "lower m -> more damage (damage points at 11.3 us): "]:
                verdicts = [line for line in sections[reading].splitlines() if claim in line]
                c.check(len(verdicts) == 3, f"{reading}: a verdict on '{claim}' per fiber group ({len(verdicts)})")
                c.check(all(any(v in line for v in ["supported", "not resolved", "contradicted"])
                            for line in verdicts),
                        f"{reading}: each verdict on '{claim}' says supported, not resolved or contradicted")
            f = json.loads((folder / "concrete-45-m10" / "summary.json").read_text())["metrics"]["t_fail"]
            said = f"m = 10: {f['mean'] / 1e-6:.2f} [{f['ci95_mean'][0] / 1e-6:.2f}, {f['ci95_mean'][1] / 1e-6:.2f}] us"
            c.check(any(line.startswith("- 45 deg fibers, lower m -> earlier failure") and said in line
                        for line in sections[reading].splitlines()),
                    f"the {reading} reading's verdict quotes its mean and interval ({said})")
        with (docs / "ensembles" / "summary.csv").open(newline="") as f:
            rows = list(csv.DictReader(f))
        c.check(len(rows) == 2 * 9 * len(summary["metrics"]),
                f"summary.csv: a row per reading, scene and metric ({len(rows)})")
        for reading, folder, s_mean in [("mean", runs, S0), ("scale", runs / "scale", scaled(20))]:
            mean = json.loads((folder / "concrete-0-m20" / "summary.json").read_text())["metrics"]["t_init_flaw"]
            mine = [x for x in rows if (x.get("reading"), x["scene"], x["metric"]) == (reading, "concrete-0-m20",
                                                                                   "t_init_flaw")]
            c.check(len(mine) == 1 and float(mine[0]["mean"]) == mean["mean"],
                    f"summary.csv holds the {reading} reading's mean to the bit")
            c.check(len(mine) == 1 and float(mine[0]["s_mean"]) == s_mean,
                    f"summary.csv: the {reading} reading's mean critical stretch is {s_mean!r}")
        # A scale folder made with the fixture's own s0 is not the scale reading.
        shutil.rmtree(runs / "scale" / "concrete-iso-m30")
        run([orthopd, "ensemble", fixture, "--seeds", "2", "--threads", "1", "--out",
             str(runs / "scale" / "concrete-iso-m30"), "--set", "material.weibull.m=30", *LONGER])
        r = subprocess.run([sys.executable, str(Path(repo) / "tools" / "ensembles.py"), "--report-only", "--runs",
                            str(runs), "--docs", str(Path(tmp) / "docs2")], capture_output=True, text=True)
        c.check(r.returncode == 1 and "concrete-iso-m30 (scale reading): material.s0 = 0.01" in r.stderr,
                f"an unscaled scale folder is refused, naming scene, reading and key: {r.stdout}{r.stderr}")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
