#!/usr/bin/env python3
"""Scaling of OrthoPD over MPI ranks on this machine, and the communication model.

    python3 tools/mpi_scaling.py [--orthopd build-mpi/orthopd] [--repeats 3] [--out docs/mpi-scaling]
    python3 tools/mpi_scaling.py --redraw     # OUT.md and OUT.png again from OUT.json

Runs the paper's concrete plate (scenes/concrete-iso.toml, 2,200 steps, no images):
  strong scaling  the 68k-point plate on 1 rank x 1 and 2 threads, 2 ranks x 1 thread and
                  4 ranks x 1 thread (4 ranks oversubscribe a 2-core machine); 1 and 2
                  ranks over ranges of the Morton order instead of the column strips; and 1
                  and 2 ranks writing fields.h5 every 1 us (the root writes what it gathers);
  weak scaling    about 34k points per rank: the plate 20, 40 and 80 mm high (33k, 68k,
                  138k points) on 1, 2 and 4 ranks of 1 thread;
  memory          the plate at dx = 0.025 mm (4.35M points, 300 steps) on 1 process and
                  1, 2, 4 and 8 ranks of 1 thread: each rank's peak resident memory
                  (metrics.json peak_resident_bytes) against one process's peak over the
                  ranks plus the rank's ghost layer's share;
and, without running, the model of what a rank exchanges (orthopd info --ranks N) for the
plate at dx = 0.2, 0.1 and 0.05 mm (68k, 272k, 1.1M points) on 2 to 64 ranks, and for
the 1.1M plate in Morton order.
Each run is repeated; the tables give medians. Writes OUT.md, OUT.json and OUT.png.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

SCENE = "scenes/concrete-iso.toml"
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")


def run(orthopd, ranks, threads, args, work):
    out = os.path.join(work, f"r{ranks}t{threads}")
    cmd = [orthopd, "run", SCENE, "--out", out, "--no-images", "--threads", str(threads)] + args
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks)] + cmd
    subprocess.run(cmd, check=True, env=ENV, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    return {"loop_s": m["loop_s"], "communication_s": m["phases_s"].get("communication", 0.0),
            "halo_s": m["phases_s"].get("halo_exchange", 0.0), "output_s": m["phases_s"]["output"],
            "points": m["points"], "steps": m["steps"], "bonds": m["bonds"]}


def measure(orthopd, configs, repeats, work):
    """configs: (label, ranks, threads, run arguments); repetitions interleaved, medians kept."""
    samples = {c[0]: [] for c in configs}
    for _ in range(repeats):
        for label, ranks, threads, sets in configs:
            samples[label].append(run(orthopd, ranks, threads, sets, work))
    rows = []
    for label, ranks, threads, sets in configs:
        s = samples[label]
        loop = statistics.median(x["loop_s"] for x in s)
        comm = statistics.median(x["communication_s"] for x in s)
        halo = statistics.median(x["halo_s"] for x in s)
        output = statistics.median(x["output_s"] for x in s)
        p, n = s[0]["points"], s[0]["steps"]
        rows.append({"label": label, "ranks": ranks, "threads": threads, "points": p, "steps": n,
                     "loop_s": loop, "loop_s_all": [x["loop_s"] for x in s], "communication_s": comm, "halo_s": halo, "output_s": output,
                     "ms_per_step": 1e3 * loop / n, "ns_per_point_step": 1e9 * loop / (p * n),
                     "bond_updates_per_s": s[0]["bonds"] * n / loop})
    return rows


MEMORY_DX, MEMORY_DT, MEMORY_END = 0.025e-3, 5e-9, 1.5e-6  # 4.35M points; 300 steps


def memory(orthopd, ranks_list, work):
    """Each rank's peak resident memory on the large plate, with the rank's points and ghosts."""
    sets = ["--set", f"lattice.dx={MEMORY_DX}", "--set", f"time.dt={MEMORY_DT}", "--set", f"time.end={MEMORY_END}",
            "--set", "metrics.damage_at=[]", "--set", "output.image_at=[]"]
    rows = []
    for ranks in ranks_list:
        out = os.path.join(work, f"memory{ranks}")
        cmd = [orthopd, "run", SCENE, "--out", out, "--no-images", "--threads", "1"] + sets
        if ranks > 0:  # 0: one process without mpirun
            cmd = ["mpirun", "-np", str(ranks)] + cmd
        subprocess.run(cmd, check=True, env=ENV, stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "metrics.json")) as f:
            peaks = json.load(f)["peak_resident_bytes"]
        info = json.loads(subprocess.run([orthopd, "info", SCENE, "--ranks", str(max(ranks, 1))] + sets, check=True,
                                         capture_output=True, text=True, env=ENV).stdout)
        rows.append({"ranks": ranks, "points": info["points"], "peaks": peaks,
                     "rank_points": [r["points"] for r in info["per_rank"]],
                     "rank_ghosts": [r["ghost_points"] for r in info["per_rank"]]})
    return rows


def memory_lines(rows):
    one = next(r for r in rows if r["ranks"] == 0)
    p1, n = one["peaks"][0], one["points"]
    lines = ["", f"## Memory per rank: the plate at dx = {MEMORY_DX * 1e3:g} mm ({n:,} points), "
             f"{MEMORY_END * 1e6:g} us, 1 thread per rank", "",
             "Each rank's peak resident memory (`metrics.json` `peak_resident_bytes`, from getrusage) against the goal "
             "of one process's peak over the ranks plus the rank's ghost layer's share (one process's peak per point "
             "times the rank's ghosts), for the busiest rank.", "",
             "| ranks | points per rank | ghosts per rank | peak per rank, largest [MB] | smallest [MB] | "
             "one process / ranks + ghosts [MB] | largest / that |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["ranks"] == 0:
            lines.append(f"| one process | {n:,} | 0 | {p1 / 1e6:,.0f} | {p1 / 1e6:,.0f} | {p1 / 1e6:,.0f} | 1.00 |")
            continue
        goal = max(p1 * (pts + g) / n for pts, g in zip(r["rank_points"], r["rank_ghosts"]))
        lines.append(f"| {r['ranks']} | {max(r['rank_points']):,} | {max(r['rank_ghosts']):,} | "
                     f"{max(r['peaks']) / 1e6:,.0f} | {min(r['peaks']) / 1e6:,.0f} | {goal / 1e6:,.0f} | "
                     f"{max(r['peaks']) / goal:.2f} |")
    widest = max(rows, key=lambda r: r["ranks"])
    lines += ["", f"Every rank still builds and holds the whole model, so the peak per rank stays near one process's "
              f"({max(widest['peaks']) / 1e6:,.0f} MB on each of {widest['ranks']} ranks against {p1 / 1e6:,.0f} MB): "
              "a plate must fit in one process's memory, and the ranks spread the time of a run, not its memory "
              "(docs/mpi.md, \"Limits\")."]
    return lines


def model(orthopd, dxs, ranks_list, order="strips"):
    rows = []
    for dx in dxs:
        for ranks in ranks_list:
            text = subprocess.run([orthopd, "info", SCENE, "--set", f"lattice.dx={dx}", "--ranks", str(ranks),
                                   "--point-order", order], check=True, capture_output=True, text=True, env=ENV).stdout
            d = json.loads(text)
            per_rank = max(r["points"] for r in d["per_rank"])
            rows.append({"order": order, "dx_mm": dx * 1e3, "points": d["points"], "ranks": ranks,
                         "points_per_rank": per_rank,
                         "ghosts_per_point": d["ghosts_per_point_max"], "bytes_per_step": d["bytes_per_step_max"],
                         "bytes_per_step_with_samples": d["bytes_per_step_with_samples_max"],
                         "bytes_per_sample": d["bytes_per_sample"], "sample_every": d["sample_every_steps"]})
    return rows


def markdown(strong, weak, comm, comm_morton, cmd, cores, mem=None):
    lines = ["# Scaling over MPI ranks", "",
             f"Made by `{cmd}` on this project's 2-core machine; medians of the repeated runs.", "",
             "## Strong scaling: the 68k-point plate, 2,200 steps", "",
             "| ranks x threads | time loop [s] | ms/step | bond updates/s | communication [s] | of which halo [s] | output [s] | speed-up |",
             "|---|---|---|---|---|---|---|---|"]
    base = strong[0]["loop_s"]
    for r in strong:
        if "Morton" in r["label"] or "fields" in r["label"]:  # against its own 1 x 1
            base = next(x["loop_s"] for x in strong if x["label"] == "1x1" + r["label"][3:])
        lines.append(f"| {r['label'].replace('x', ' x ', 1).replace(' Morton', ', Morton order').replace(' fields', ', fields.h5')} | {r['loop_s']:.2f} | {r['ms_per_step']:.3f} | "
                     f"{r['bond_updates_per_s']:.2e} | {r['communication_s']:.2f} | {r['halo_s']:.3f} | "
                     f"{r['output_s']:.2f} | {base / r['loop_s']:.2f} |")
    lines += ["", "## Weak scaling: about 34k points per rank, 1 thread each", "",
              "| ranks | points | time loop [s] | ns per point-step | communication [s] | of which halo [s] | efficiency |",
              "|---|---|---|---|---|---|---|"]
    # Efficiency: the 1-rank time per point-step over the time per point-step on the
    # cores the ranks run on (at most the measuring machine's: 4 ranks on 2 cores share them).
    base = weak[0]["ns_per_point_step"]
    for r in weak:
        eff = base / (min(r["ranks"], cores) * r["ns_per_point_step"])
        lines.append(f"| {r['ranks']} | {r['points']:,} | {r['loop_s']:.2f} | {r['ns_per_point_step']:.1f} | "
                     f"{r['communication_s']:.2f} | {r['halo_s']:.3f} | {eff:.2f} |")
    lines += ["", "## What a rank exchanges (orthopd info --ranks N)", "",
              "Received by the busiest rank: every step its ghosts' displacements and the reductions (the grips'",
              "exact force sums); every sampling step (here every 10th) the energies' exact sums and the counts and,",
              "after a bond broke, the ghosts' damage and the crack walks' flags (8 rounds each, docs/model.md section 20),",
              "which the last column spreads over the steps. No point is gathered to sample.", "",
              "| dx [mm] | points | ranks | points per rank | ghosts per point | bytes per step | bytes per sample | bytes per step with samples |",
              "|---|---|---|---|---|---|---|---|"]
    for r in comm:
        lines.append(f"| {r['dx_mm']:.2f} | {r['points']:,} | {r['ranks']} | {r['points_per_rank']:,} | "
                     f"{r['ghosts_per_point']:.3f} | {r['bytes_per_step']:,} | {r['bytes_per_sample']:,} | "
                     f"{r['bytes_per_step_with_samples']:,.0f} |")
    by = {r["label"]: r for r in strong}
    two, threads = by["2x1"], by["1x2"]
    big = [r for r in comm if r["points"] == max(x["points"] for x in comm)]
    widest = max(big, key=lambda r: r["ranks"])
    lines += ["", "What the tables say:", "",
              f"- On this machine 2 ranks of 1 thread are {strong[0]['loop_s'] / two['loop_s']:.2f}x one rank, and 2 threads "
              f"in one process {strong[0]['loop_s'] / threads['loop_s']:.2f}x: within a machine, threads; across machines, ranks.",
              f"- Of the 2 ranks' {two['communication_s']:.2f} s of communication, the halo exchange is "
              f"{two['halo_s']:.3f} s; the rest is the step's reductions and the sampling steps' sums and "
              "searches, each rank waiting there for the slower one included. Overlapping the halo "
              "exchange with the interior bonds could save at most the halo's share.",
              "- 4 ranks share 2 cores, so their time is not a scaling result (the MPI tier runs 4 ranks for "
              "their bits, not their speed).",
              f"- Ranges of the Morton order: 2 ranks took {by['2x1 Morton']['loop_s']:.2f} s against "
              f"{two['loop_s']:.2f} s in the default column strips (the Morton order's kernel is the slower "
              "per-point layout), and the table below gives them more ghosts up to 16 ranks: the ranks keep "
              "the default order.",
              f"- Gathered writes: with fields.h5 written every 1 us, 2 ranks spent {by['2x1 fields']['output_s']:.2f} s "
              f"writing against {by['1x1 fields']['output_s']:.2f} s for one process, and their communication "
              f"{by['2x1 fields']['communication_s']:.2f} s against {two['communication_s']:.2f} s without fields.",
              f"- For a cluster: at {widest['points']:,} points on {widest['ranks']} ranks a rank computes "
              f"{widest['points_per_rank']:,} points a step and receives {widest['bytes_per_step']:,} bytes of halo "
              f"and reductions; the sampling steps add at most {widest['bytes_per_sample']:,} bytes every "
              f"{widest['sample_every']} steps ({widest['bytes_per_step_with_samples'] - widest['bytes_per_step']:,.0f} "
              "a step), so the halo sets the communication. The halo per rank stays nearly "
              "constant as ranks are added (a range is a band of rows of one column strip, so its halo is "
              "set by the strip's width, not by the number of ranks). What limits how far a run spreads "
              "is memory: every rank still holds the whole model (docs/mpi.md)."]
    if mem:
        lines += memory_lines(mem)
    lines += ["", "The same ranges of the Morton order (`--point-order morton`) against the default column strips,",
              "1.1M points:", "",
              "| ranks | ghosts per point, strips | ghosts per point, Morton | bytes per step, strips | bytes per step, Morton |",
              "|---|---|---|---|---|"]
    for r in comm_morton:
        s = next(x for x in comm if x["dx_mm"] == r["dx_mm"] and x["ranks"] == r["ranks"])
        lines.append(f"| {r['ranks']} | {s['ghosts_per_point']:.3f} | {r['ghosts_per_point']:.3f} | "
                     f"{s['bytes_per_step']:,} | {r['bytes_per_step']:,} |")
    return "\n".join(lines) + "\n"


def figure(strong, weak, comm, path, cores):
    from orthopd_tools.plotting import plt  # matplotlib only for the figure
    fig, ax = plt.subplots(1, 3, figsize=(17, 4.2))
    strong = [r for r in strong if r["label"] in ("1x1", "1x2", "2x1", "4x1")]
    labels = [f"{r['ranks']}x{r['threads']}" for r in strong]
    ax[0].bar(labels, [r["loop_s"] - r["communication_s"] for r in strong], label="compute")
    ax[0].bar(labels, [r["communication_s"] for r in strong], bottom=[r["loop_s"] - r["communication_s"] for r in strong],
              label="communication")
    ax[0].set_title("strong: 68k points, 2,200 steps")
    ax[0].set_xlabel("ranks x threads")
    ax[0].set_ylabel("time loop [s]")
    ax[0].legend()
    ax[1].plot([r["ranks"] for r in weak], [r["ns_per_point_step"] for r in weak], "o-", label="measured")
    ax[1].plot([r["ranks"] for r in weak], [weak[0]["ns_per_point_step"] / min(r["ranks"], cores) for r in weak], "k--",
               label=f"ideal on {cores} cores")
    ax[1].legend()
    ax[1].set_title("weak: ~34k points per rank, 1 thread")
    ax[1].set_xlabel("ranks (2 cores: 4 oversubscribe)")
    ax[1].set_ylabel("ns per point-step (lower is better)")
    ax[1].set_ylim(bottom=0)
    for color, dx in zip(("C0", "C1", "C2"), sorted({r["dx_mm"] for r in comm})):
        rows = [r for r in comm if r["dx_mm"] == dx]
        ax[2].loglog([r["points_per_rank"] for r in rows], [r["bytes_per_step"] for r in rows], "o-", color=color,
                     label=f"dx = {dx:.2f} mm ({rows[0]['points']:,} points): halo")
        ax[2].loglog([r["points_per_rank"] for r in rows], [r["bytes_per_step_with_samples"] for r in rows], "s--",
                     color=color, label="  with the sampling steps")
    ax[2].set_title("model: received per step by the busiest rank")
    ax[2].set_xlabel("points per rank")
    ax[2].set_ylabel("bytes per step")
    ax[2].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))  # beside the plot, off the data
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--orthopd", default="build-mpi/orthopd")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default="docs/mpi-scaling")
    ap.add_argument("--redraw", action="store_true", help="only rewrite OUT.md and OUT.png from OUT.json")
    a = ap.parse_args()
    if a.redraw:
        with open(a.out + ".json") as f:
            d = json.load(f)
        with open(a.out + ".md", "w") as f:
            f.write(markdown(d["strong"], d["weak"], d["communication"], d["communication_morton"], d["command"],
                             d["cores"], d.get("memory")))
        figure(d["strong"], d["weak"], d["communication"], a.out + ".png", d["cores"])
        print(f"redrew {a.out}.md and {a.out}.png from {a.out}.json")
        return 0
    cmd = "python3 tools/mpi_scaling.py" + (f" --repeats {a.repeats}" if a.repeats != 3 else "")
    cores = os.cpu_count() or 1  # of the machine that measures
    with tempfile.TemporaryDirectory() as work:
        morton = ["--point-order", "morton"]
        # Displacement, velocity and damage every 1 us (23 snapshots): the gathered writes.
        fields = ["--set", 'output.fields=["displacement","velocity","damage"]', "--set", "output.snapshot_interval=1e-6"]
        strong = measure(a.orthopd, [("1x1", 1, 1, []), ("1x2", 1, 2, []), ("2x1", 2, 1, []), ("4x1", 4, 1, []),
                                     ("1x1 Morton", 1, 1, morton), ("2x1 Morton", 2, 1, morton),
                                     ("1x1 fields", 1, 1, fields), ("2x1 fields", 2, 1, fields)], a.repeats, work)
        weak = measure(a.orthopd, [(f"weak{n}", n, 1, ["--set", f"plate.height={h}"]) for n, h in
                                   ((1, "20e-3"), (2, "40e-3"), (4, "80e-3"))], a.repeats, work)
        mem = memory(a.orthopd, [0, 1, 2, 4, 8], work)
    comm = model(a.orthopd, [0.2e-3, 0.1e-3, 0.05e-3], [2, 4, 16, 64])
    comm_morton = model(a.orthopd, [0.05e-3], [4, 16, 64], "morton")
    with open(a.out + ".json", "w") as f:
        json.dump({"command": cmd, "cores": cores, "strong": strong, "weak": weak, "communication": comm,
                   "communication_morton": comm_morton, "memory": mem}, f, indent=2)
    with open(a.out + ".md", "w") as f:
        f.write(markdown(strong, weak, comm, comm_morton, cmd, cores, mem))
    figure(strong, weak, comm, a.out + ".png", cores)
    print(f"wrote {a.out}.md, {a.out}.json, {a.out}.png")


if __name__ == "__main__":
    sys.exit(main())
