#!/usr/bin/env python3
"""LAMMPS peri/pmb as a peer in the benchmark: OrthoPD's plate (scenes/concrete-iso.toml: 70 mm
x 40 mm at dx = 0.2 mm, 68,024 points, horizon 3.015 dx, 940,980 bonds) run by LAMMPS and by
OrthoPD alternately on the same cores, each round in the opposite order to the last
(LAMMPS, OrthoPD, OrthoPD, LAMMPS, ...), so that the two runs of a round are seconds apart
and see the same machine speed. Both are timed the same way, the time-stepping loop divided
by its steps (LAMMPS's "Loop time", OrthoPD's metrics.json loop_s), and the tool prints each
round, the median ms/step of each, and the median and quartiles of the rounds' LAMMPS/OrthoPD
ratios (docs/performance.md, "Against LAMMPS").

LAMMPS's input deck is written here at run time (tools/orthopd_tools/lammps_deck.py: the same
points and bonds, the plane-stress micromodulus of the plate's E, the scene's s0, rho and dt;
the physics match is approximate, the cost per step is what is compared). Both codes pull the
plate by its grips at --pull m/s, gently enough that no bond breaks in the window (checked:
LAMMPS's largest damage and OrthoPD's t_break). Debian's LAMMPS (bash tools/setup.sh --lammps)
has no OPENMP, KOKKOS or INTEL package and no opt variant of peri/pmb, so --threads N runs it
as a new user would, on N MPI ranks (mpirun -np N lmp), one thread each; OrthoPD runs on N
OpenMP threads.

    python3 tools/lammps_peer.py [--rounds 8] [--threads 2] [--steps 2000] [--pull 1.0]
        [--orthopd-set KEY=VALUE ...] [--json OUT] [--orthopd build/orthopd] [--lmp lmp]
    python3 tools/lammps_peer.py --deck OUT   # only write LAMMPS's deck, print the plate

--orthopd-set passes --set KEY=VALUE to orthopd (repeatable, e.g.
--orthopd-set numerics.precision="mixed"); keys the deck reads (lattice, plate, holes,
material, time.dt) change LAMMPS's plate as well.
"""
import argparse
import json
import os
import platform
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
from datetime import datetime, timezone
from pathlib import Path

from orthopd_tools import lammps_deck, stats
from orthopd_tools.repo import REPO, repo_path, shown

SCENE = "scenes/concrete-iso.toml"
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def arguments(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=8, help="alternated rounds (default 8)")
    p.add_argument("--threads", type=int, default=2, help="OrthoPD threads = LAMMPS MPI ranks (default 2)")
    p.add_argument("--steps", type=int, default=2000, help="time steps of each run (default 2000)")
    p.add_argument("--pull", type=float, default=1.0, help="grip speed, m/s each (default 1.0: no bond breaks)")
    p.add_argument("--skin", type=float, default=0.5,
                   help="LAMMPS neighbour skin in lattice spacings (default 0.5: no rebuild in the window)")
    p.add_argument("--orthopd-set", action="append", default=[], metavar="KEY=VALUE",
                   help="passed to orthopd as --set KEY=VALUE (repeatable)")
    p.add_argument("--scene", default=SCENE, help=f"the plate's scene (default {SCENE})")
    p.add_argument("--orthopd", default="build/orthopd", help="the orthopd binary (default build/orthopd)")
    p.add_argument("--lmp", default="lmp", help="the LAMMPS binary (default lmp, Debian's package lammps)")
    p.add_argument("--mpirun", default="mpirun", help="MPI launcher for --threads above 1 (default mpirun)")
    p.add_argument("--json", metavar="OUT", help="also write every round and the summary as JSON")
    p.add_argument("--deck", metavar="OUT", help="write LAMMPS's input deck to OUT and run nothing")
    a = p.parse_args(argv)
    for name in ("rounds", "threads", "steps"):
        if getattr(a, name) < 1:
            p.error(f"--{name} {getattr(a, name)}: must be at least 1")
    if a.pull < 0 or a.skin <= 0:
        p.error(f"--pull {a.pull} must be >= 0 and --skin {a.skin} > 0")
    return a


def model(a):
    """The plate, its points and bonds, and the deck for these arguments."""
    scene = lammps_deck.load_scene(repo_path(a.scene), a.orthopd_set)
    plate = lammps_deck.plate_of(scene)
    sites = lammps_deck.points(plate)
    run = lammps_deck.Run(steps=a.steps, pull=a.pull, skin=a.skin * plate.dx)
    return plate, len(sites), lammps_deck.pairs(plate, sites), lammps_deck.deck(plate, run, len(sites))


def run_child(cmd, **kw):
    """subprocess.run, but a stopped benchmark (Ctrl-C, SIGTERM) first asks the child to stop
    with SIGTERM, which mpirun passes on to its ranks, instead of killing mpirun alone."""
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw) as child:
        try:
            out, err = child.communicate()
        except BaseException:
            child.terminate()
            try:
                child.wait(timeout=10)
            except subprocess.TimeoutExpired:
                child.kill()
            raise
    return subprocess.CompletedProcess(cmd, child.returncode, out, err)


def lammps_command(a, deck_path):
    lmp = [a.lmp, "-in", str(deck_path), "-log", "none", "-nocite"]
    return lmp if a.threads == 1 else [a.mpirun, "-np", str(a.threads), *lmp]


def lammps_env():
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if os.geteuid() == 0:  # Open MPI refuses root unless told (a container, CI)
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return env


def run_lammps(a, deck_path, points):
    """One LAMMPS run: its ms/step and largest damage at the end."""
    cmd = lammps_command(a, deck_path)
    r = run_child(cmd, cwd=deck_path.parent, env=lammps_env())
    if r.returncode != 0:
        sys.exit(f"lammps_peer: {' '.join(cmd)} failed (exit {r.returncode}):\n{r.stdout[-3000:]}{r.stderr[-2000:]}")
    m = LOOP.search(r.stdout)
    damage = re.search(r"^PEER max_damage (\S+)", r.stdout, flags=re.M)
    if not m or not damage:
        sys.exit(f"lammps_peer: no loop time or damage in LAMMPS's output:\n{r.stdout[-3000:]}")
    loop_s, procs, steps, atoms = float(m[1]), int(m[2]), int(m[3]), int(m[4])
    if (procs, steps, atoms) != (a.threads, a.steps, points):
        sys.exit(f"lammps_peer: LAMMPS ran {steps} steps on {procs} procs with {atoms} atoms, "
                 f"not {a.steps} on {a.threads} with {points}")
    return {"ms_per_step": 1e3 * loop_s / steps, "loop_s": loop_s, "max_damage": float(damage[1])}


def orthopd_command(a, plate, out):
    end = a.steps * plate.dt
    sets = [f"time.end={end!r}", f"loading.velocity={a.pull!r}", "metrics.damage_at=[]", "output.image_at=[]",
            *a.orthopd_set]
    return [str(repo_path(a.orthopd)), "run", str(repo_path(a.scene)), "--threads", str(a.threads), "--out",
            str(out), "--no-images", "--no-fields", *[x for s in sets for x in ("--set", s)]]


def run_orthopd(a, plate, out, points):
    """One OrthoPD run: its ms/step and whether a bond broke (t_break)."""
    shutil.rmtree(out, ignore_errors=True)
    cmd = orthopd_command(a, plate, out)
    r = run_child(cmd)
    if r.returncode != 0:
        sys.exit(f"lammps_peer: {' '.join(cmd)} failed (exit {r.returncode}):\n{r.stdout[-3000:]}{r.stderr[-2000:]}")
    m = json.loads((out / "metrics.json").read_text())
    if (m["steps"], m["points"]) != (a.steps, points):
        sys.exit(f"lammps_peer: OrthoPD ran {m['steps']} steps with {m['points']} points, not {a.steps} with {points}")
    return {"ms_per_step": 1e3 * m["loop_s"] / m["steps"], "loop_s": m["loop_s"], "t_break": m["t_break"],
            "bonds": m["bonds"], "kernel": m["kernel"]}


def alternate(a, deck_path, plate, points, work):
    """rounds x (LAMMPS, OrthoPD) in alternating order: per arm the list of its runs."""
    runs = {"lammps": [], "orthopd": []}
    for r in range(a.rounds):
        for arm in (("lammps", "orthopd") if r % 2 == 0 else ("orthopd", "lammps")):
            result = (run_lammps(a, deck_path, points) if arm == "lammps" else
                      run_orthopd(a, plate, work / "orthopd-run", points))
            runs[arm].append(result)
        lm, op = runs["lammps"][-1]["ms_per_step"], runs["orthopd"][-1]["ms_per_step"]
        print(f"  round {r + 1}: LAMMPS {lm:.4g}  OrthoPD {op:.4g} ms/step  ratio {lm / op:.2f}", flush=True)
    return runs


def lammps_version(a):
    r = subprocess.run([a.lmp, "-h"], capture_output=True, text=True)
    m = re.search(r"Large-scale Atomic/Molecular Massively Parallel Simulator - (.+)", r.stdout)
    return m[1].strip() if m else "unknown"


def cpu():
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown"


def revision():
    r = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=REPO, capture_output=True, text=True)
    return r.stdout.strip() or "unknown"


def summary(a, runs, plate, points, bonds):
    lm = [r["ms_per_step"] for r in runs["lammps"]]
    op = [r["ms_per_step"] for r in runs["orthopd"]]
    s = stats.spread(stats.ratios(op, lm))
    broke = any(r["max_damage"] > 0 for r in runs["lammps"]) or any(r["t_break"] is not None for r in runs["orthopd"])
    return {
        "what": "LAMMPS peri/pmb against OrthoPD, ms per time step on the same plate and cores, alternated",
        "command": "python3 tools/lammps_peer.py " + " ".join(sys.argv[1:]),
        "revision": revision(),
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d"),
        "cpu": cpu(),
        "cores": os.cpu_count(),
        "rounds": a.rounds,
        "steps": a.steps,
        "threads": a.threads,
        "plate": {"scene": shown(repo_path(a.scene)), "points": points, "bonds": bonds,
                  "horizon_m": plate.horizon, "horizon_dx": plate.horizon_ratio, "dx_m": plate.dx,
                  "dt_s": plate.dt, "pull_m_per_s": a.pull, "lammps_c_N_per_m6": plate.micromodulus,
                  "lammps_s00": plate.s0, "lammps_skin_m": a.skin * plate.dx},
        "lammps": {"version": lammps_version(a), "style": "pair_style peri/pmb, fix nve",
                   "configuration": (f"{a.threads} MPI ranks x 1 thread (mpirun -np {a.threads} lmp)"
                                     if a.threads > 1 else "1 process, 1 thread (lmp)"),
                   "median_ms_per_step": statistics.median(lm), "ms_per_step": lm},
        "orthopd": {"configuration": f"{a.threads} OpenMP threads, {runs['orthopd'][0]['kernel']} kernel",
                    "sets": a.orthopd_set, "median_ms_per_step": statistics.median(op), "ms_per_step": op},
        "ratio_lammps_over_orthopd": {"median": s.median, "q1": s.q1, "q3": s.q3, "low": s.low, "high": s.high},
        "bonds_broke": broke,
    }


def report(out):
    r = out["ratio_lammps_over_orthopd"]
    print(f"LAMMPS ({out['lammps']['configuration']}): median {out['lammps']['median_ms_per_step']:.4g} ms/step")
    print(f"OrthoPD ({out['orthopd']['configuration']}): median {out['orthopd']['median_ms_per_step']:.4g} ms/step")
    print(f"median ratio LAMMPS/OrthoPD: {r['median']:.2f} (quartiles {r['q1']:.2f} and {r['q3']:.2f}; "
          f"rounds from {r['low']:.2f} to {r['high']:.2f}), {out['rounds']} rounds of {out['steps']} steps")
    print(f"machine's 1-minute load average before and after: {out['load_average_1min_before_after'][0]:.2f}, "
          f"{out['load_average_1min_before_after'][1]:.2f} (on {out['cores']} cores)")
    if out["bonds_broke"]:
        print("WARNING: bonds broke in the window; lower --pull or --steps to time intact-bond work")


def stop(signum, frame):
    raise KeyboardInterrupt


def main(argv):
    signal.signal(signal.SIGTERM, stop)
    a = arguments(argv)
    try:
        plate, points, bonds, deck = model(a)
    except (ValueError, KeyError) as e:
        sys.exit(f"lammps_peer: {shown(repo_path(a.scene))}: {e}")
    if a.deck:
        Path(a.deck).write_text(deck)
        print(f"{points} points, {bonds} bonds, horizon {plate.horizon!r} m ({plate.horizon_ratio} dx), "
              f"c {plate.micromodulus:.6g} N/m^6: {a.deck}")
        return 0
    if shutil.which(a.lmp) is None:
        sys.exit(f"lammps_peer: {a.lmp} not found: bash tools/setup.sh --lammps installs Debian's lammps")
    if not repo_path(a.orthopd).is_file():
        sys.exit(f"lammps_peer: {shown(repo_path(a.orthopd))} not found: bash tools/build.sh builds it")
    if a.threads > 1 and shutil.which(a.mpirun) is None:
        sys.exit(f"lammps_peer: {a.mpirun} not found for {a.threads} LAMMPS ranks: bash tools/setup.sh --lammps")
    print(f"plate: {points} points, {bonds} bonds; {a.rounds} rounds of {a.steps} steps on {a.threads} cores",
          flush=True)
    with tempfile.TemporaryDirectory(prefix="lammps-peer-") as tmp:
        work = Path(tmp)
        deck_path = work / "in.plate"
        deck_path.write_text(deck)
        load = [os.getloadavg()[0]]  # other work on the cores slows one arm more than the other
        runs = alternate(a, deck_path, plate, points, work)
        load.append(os.getloadavg()[0])
    out = summary(a, runs, plate, points, bonds)
    out["load_average_1min_before_after"] = load
    report(out)
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except KeyboardInterrupt:
        sys.exit("lammps_peer: stopped")
