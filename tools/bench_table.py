#!/usr/bin/env python3
"""Markdown summary of one benchmark result folder (kernels.json, scene.json) from
tools/bench.sh: whole-scene throughput with ratios to the scalar reference of the same
run, kernel variants, mixed precision and time to solution, the LAMMPS peer (lammps*.json
of tools/lammps_peer.py, when the folder has them), scaling with the number of points, the
pair layout's strip width, and memory per bond."""
import json
import sys
from pathlib import Path

from orthopd_tools.bench import medians


def split(name):
    return name.split("/")


def mixed_tables(folder, scene, kernels):
    """Double against mixed precision (whole runs and the kernel), the whole paper run at each
    setting of TimeToSolution/, and the LAMMPS peer's rounds."""
    mixed = {n: b for n, b in scene.items() if n.startswith("Mixed/")}
    if mixed:
        print("**Mixed precision: whole run, concrete-iso, 2,000 steps (ms/step)**\n")
        print("| config | threads | double | mixed | mixed / double |")
        print("|---|---:|---:|---:|---:|")
        for n, b in sorted(mixed.items()):
            double = scene.get("Scene/" + n[len("Mixed/"):])
            if double:
                print(f"| {'/'.join(split(n)[2:5])} | {split(n)[-1]} | {double['ms_per_step']:.3f} | "
                      f"{b['ms_per_step']:.3f} | {b['ms_per_step'] / double['ms_per_step']:.3f} |")
        print()
        print("**Mixed precision: force kernel, one evaluation of the 70k plate, column strips (ms)**\n")
        print("| variant | config | threads | double | mixed | mixed / double |")
        print("|---|---|---:|---:|---:|---:|")
        for n, b in sorted(kernels.items()):
            parts = split(n)
            if n.startswith("Forces/") and parts[1].endswith("-mixed") and parts[4] == "strips":
                double = kernels.get("/".join([parts[0], parts[1][:-len("-mixed")]] + parts[2:]))
                if double:
                    print(f"| {parts[1][:-len('-mixed')]} | {'/'.join(parts[2:5])} | {parts[5]} | "
                          f"{double['real_time']:.3f} | {b['real_time']:.3f} | {b['real_time'] / double['real_time']:.3f} |")
        print()
    runs = {n: b for n, b in scene.items() if n.startswith("TimeToSolution/")}
    if runs:
        print("**Time to solution: the whole concrete-iso run (22 us), 2 threads**\n")
        print("| setting | time loop [s] | ms/step | sampling share |")
        print("|---|---:|---:|---:|")
        for n, b in runs.items():
            print(f"| {split(n)[2]} | {b['real_time']:.3f} | {b['ms_per_step']:.3f} | {b.get('sampling_share', float('nan')):.3f} |")
        print()
    peers = sorted(folder.glob("lammps*.json"))
    if peers:
        print("**LAMMPS peri/pmb against OrthoPD, the same plate and cores, alternated (`tools/lammps_peer.py`)**\n")
        print("| OrthoPD settings | LAMMPS ms/step | OrthoPD ms/step | LAMMPS / OrthoPD (quartiles) | rounds x steps |")
        print("|---|---:|---:|---:|---:|")
        for f in peers:
            j = json.loads(f.read_text())
            r = j["ratio_lammps_over_orthopd"]
            print(f"| {' '.join(j['orthopd']['sets']) or 'the scene'} | {j['lammps']['median_ms_per_step']:.2f} | "
                  f"{j['orthopd']['median_ms_per_step']:.3f} | {r['median']:.1f} ({r['q1']:.1f}, {r['q3']:.1f}) | "
                  f"{j['rounds']} x {j['steps']} |")
        print()


def main():
    folder = Path(sys.argv[1])
    ctx, scene = medians(folder / "scene.json")
    _, kernels = medians(folder / "kernels.json")
    print(f"Revision `{ctx.get('orthopd_revision')}`, {ctx.get('cpu_model')}, {ctx.get('num_cpus')} cores, "
          f"kernel builds {ctx.get('orthopd_isas')}; medians of 3 repetitions interleaved in random order (`bash tools/bench.sh`).\n")

    runs = {n: b for n, b in scene.items() if n.startswith("Scene/")}
    ref = {int(split(n)[-1]): b for n, b in runs.items() if "/scalar/" in n}
    ref1 = ref.get(1, {}).get("ms_per_step")
    print("**Whole run, concrete-iso (68,024 points, 940,980 bonds), 2,000 steps**\n")
    print("| kernel | layout | order | threads | time loop [s] | ms/step | bond updates/s | x scalar (1 thread) | x own 1 thread |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|")
    one = {}
    for n, b in runs.items():
        p = split(n)
        if int(p[-1]) == 1:
            one[tuple(p[2:5])] = b["ms_per_step"]
    for n, b in sorted(runs.items(), key=lambda kv: (split(kv[0])[2:5], int(split(kv[0])[-1]))):
        p = split(n)
        isa, layout, order, threads = p[2], p[3], p[4], int(p[5])
        ms = b["ms_per_step"]
        own = one.get((isa, layout, order))
        print(f"| {isa} | {layout} | {order} | {threads} | {ms * 2000 / 1e3:.2f} | {ms:.3f} | {b['bond_updates_per_s']:.3g} | "
              f"{ref1 / ms:.1f} | {own / ms:.2f} |" if ref1 and own else "")
    print()

    scaling = {n: b for n, b in scene.items() if n.startswith("Scaling/")}
    if scaling:
        rows = sorted((b["points"], n, b) for n, b in scaling.items())
        print("**Scaling with the number of points (200 steps, 2 threads)**\n")
        print("| dx [mm] | points | layout/order | ns per point-step | vs 68k points, same layout | bytes/bond |")
        print("|---:|---:|---|---:|---:|---:|")
        bases = {"/".join(split(n)[3:5]): b["ns_per_point_step"] for p, n, b in rows if abs(p - 68024) < 1}
        for points, n, b in rows:
            dx = float(split(n)[1].split("=")[1]) * 1e3
            layout = "/".join(split(n)[3:5])
            base = bases.get(layout)
            rel = f"{b['ns_per_point_step'] / base:.2f}" if base else "-"
            print(f"| {dx:g} | {int(points):,} | {layout} | {b['ns_per_point_step']:.1f} | {rel} | {b['bytes_per_bond']:.1f} |")
        print()

    wide = {n: b for n, b in scene.items() if n.startswith("WidePlate/")}
    if wide:
        # WidePlate/10000x100/avx512/per-point/strips/2
        print("**A plate 10,000 columns wide (2 m x 20 mm, dx = 0.2 mm; 200 steps, 2 threads)**\n")
        print("| kernel/layout/order | points | strip columns | ms/step | ns per point-step |")
        print("|---|---:|---:|---:|---:|")
        for n, b in sorted(wide.items()):
            config = "/".join(split(n)[2:5])
            print(f"| {config} | {int(b['points']):,} | {int(b.get('strip_columns', 0)):,} | {b['ms_per_step']:.2f} | "
                  f"{b['ns_per_point_step']:.1f} |")
        print()

    print("**Force kernel, one evaluation of the 70k plate (ms; bond updates/s)**\n")
    variants = ["Forces/iso", "Forces/iso-no-contact", "Forces/weibull", "Forces/fiber", "ForcesWithEnergy/iso", "Damage/iso"]
    configs = sorted({"/".join(split(n)[2:5]) for n in kernels if split(n)[0] != "StripWidth"})
    labels = {"Forces/iso": "iso", "Forces/iso-no-contact": "iso, no contact", "Forces/weibull": "Weibull",
              "Forces/fiber": "fibers", "ForcesWithEnergy/iso": "iso + energy", "Damage/iso": "damage"}
    print("| kernel/layout/order | threads | " + " | ".join(labels[v] for v in variants) + " |")
    print("|---|---:|" + "---:|" * len(variants))
    for c in configs:
        for threads in (1, 2):
            cells = []
            for v in variants:
                b = kernels.get(f"{v}/{c}/{threads}")
                cells.append(f"{b['real_time']:.2f} ({b['bond_updates_per_s']:.2g})" if b else "-")
            print(f"| {c} | {threads} | " + " | ".join(cells) + " |")
    print()

    mixed_tables(folder, scene, kernels)

    strips = {n: b for n, b in kernels.items() if n.startswith("StripWidth/")}
    if strips:
        # StripWidth/dx=0.2e-3/w=128/avx512/pairs/strips/2
        plates = sorted({split(n)[1] for n in strips}, key=lambda d: -float(d.split("=")[1]))
        widths = sorted({int(split(n)[2].split("=")[1]) for n in strips})
        points = {"dx=0.2e-3": 68024, "dx=0.05e-3": 1088572}
        print("**Strip width of the pair layout (columns at most; 0: the model's choice), force kernel, "
              "2 threads: ms, and ns per point**\n")
        print("| plate | " + " | ".join(f"w = {w}" for w in widths) + " |")
        print("|---|" + "---:|" * len(widths))
        for d in plates:
            cells = []
            for w in widths:
                b = next((b for n, b in strips.items() if split(n)[1] == d and split(n)[2] == f"w={w}"), None)
                per_point = f", {1e6 * b['real_time'] / points[d]:.1f}" if b and d in points else ""
                cells.append(f"{b['real_time']:.2f}{per_point}" if b else "-")
            print(f"| {d} | " + " | ".join(cells) + " |")
        print()


if __name__ == "__main__":
    main()
