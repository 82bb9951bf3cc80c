#!/usr/bin/env python3
"""Checks that two run folders hold the same results to the last bit.

    python3 tools/compare_runs.py RUN_A RUN_B

Compares metrics.json (every key but the run's own timings, memory and its thread and rank
counts), series.csv (text), the damage images (the same files, byte for byte), and, when
the runs wrote one, every dataset and attribute of fields.h5 byte for byte (its
metrics_json attribute as metrics.json). Prints what differs
and exits 1 if anything does: the check behind the MPI tier's "same bits on 1, 2 and 4
ranks" and usable for any two runs of one scene (thread counts, storage orders, kernels).
"""
import json
import os
import sys

# What may differ between runs of one scene: how long they took and on what.
RUN_KEYS = {"wall_s", "loop_s", "bond_updates_per_s", "phases_s", "peak_resident_bytes", "threads", "ranks",
            "kernel", "steps_opened_in_force_pass"}


def metrics_differences(a, b, where):
    out = []
    for key in sorted(set(a) | set(b)):
        if key in RUN_KEYS:
            continue
        if key not in a or key not in b:
            out.append(f"{where}: '{key}' only in one run")
        elif a[key] != b[key]:
            out.append(f"{where}: '{key}' differs: {a[key]!r} vs {b[key]!r}")
    return out


def load_json(path):
    with open(path) as f:
        return json.load(f)


def fields_differences(path_a, path_b):
    import h5py
    import numpy as np

    out = []
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        names_a, names_b = [], []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        if sorted(names_a) != sorted(names_b):
            return [f"fields.h5: different objects: {sorted(set(names_a) ^ set(names_b))}"]
        for name in [""] + sorted(names_a):
            oa, ob = (fa[name], fb[name]) if name else (fa, fb)
            for attr in sorted(set(oa.attrs) | set(ob.attrs)):
                if attr not in oa.attrs or attr not in ob.attrs:
                    out.append(f"fields.h5 /{name}: attribute '{attr}' only in one file")
                    continue
                va, vb = oa.attrs[attr], ob.attrs[attr]
                if attr == "metrics_json":
                    out += metrics_differences(json.loads(va), json.loads(vb), f"fields.h5 /{name} metrics_json")
                elif isinstance(va, h5py.Empty) or isinstance(vb, h5py.Empty):  # an empty list
                    if not (isinstance(va, h5py.Empty) and isinstance(vb, h5py.Empty) and va.dtype == vb.dtype):
                        out.append(f"fields.h5 /{name}: attribute '{attr}' differs")
                elif np.asarray(va).tobytes() != np.asarray(vb).tobytes():
                    out.append(f"fields.h5 /{name}: attribute '{attr}' differs")
            if isinstance(oa, h5py.Dataset):
                da, db = oa[()], ob[()]
                if da.dtype != db.dtype or da.shape != db.shape or da.tobytes() != db.tobytes():
                    out.append(f"fields.h5 /{name}: values differ")
    return out


def images_differences(a, b):
    def pngs(d):
        folder = os.path.join(d, "images")
        return sorted(f for f in os.listdir(folder) if f.endswith(".png")) if os.path.isdir(folder) else []
    names_a, names_b = pngs(a), pngs(b)
    if names_a != names_b:
        return [f"images: different files: {sorted(set(names_a) ^ set(names_b))}"]
    out = []
    for name in names_a:
        with open(os.path.join(a, "images", name), "rb") as fa, open(os.path.join(b, "images", name), "rb") as fb:
            if fa.read() != fb.read():
                out.append(f"images/{name} differs")
    return out


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    a, b = sys.argv[1], sys.argv[2]
    diffs = metrics_differences(load_json(os.path.join(a, "metrics.json")), load_json(os.path.join(b, "metrics.json")),
                                "metrics.json")
    with open(os.path.join(a, "series.csv")) as fa, open(os.path.join(b, "series.csv")) as fb:
        if fa.read() != fb.read():
            diffs.append("series.csv differs")
    diffs += images_differences(a, b)
    has_a, has_b = (os.path.exists(os.path.join(d, "fields.h5")) for d in (a, b))
    if has_a != has_b:
        diffs.append("fields.h5 is in one run only")
    elif has_a:
        diffs += fields_differences(os.path.join(a, "fields.h5"), os.path.join(b, "fields.h5"))
    for d in diffs:
        print(d)
    if diffs:
        print(f"{a} and {b} differ ({len(diffs)} differences)")
        return 1
    print(f"{a} and {b}: the same results")
    return 0


if __name__ == "__main__":
    sys.exit(main())
