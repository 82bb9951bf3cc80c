"""Google Benchmark's JSON as OrthoPD's benchmarks (bench/) write it: the medians of a result
file under their plain names, and one run of a benchmark binary."""

import json
import subprocess
from pathlib import Path

TO_MS = {"s": 1e3, "ms": 1.0, "us": 1e-3, "ns": 1e-6}


def normal(name):
    """Scene/concrete-iso/avx512/per-point/row-major/2/iterations:1/manual_time -> .../row-major/2"""
    return "/".join(p for p in name.split("/") if not p.startswith("iterations:") and not p.endswith("_time"))


def is_benchmark_file(path):
    """Whether a JSON file is Google Benchmark's output (it has the "benchmarks" list)."""
    return "benchmarks" in json.loads(Path(path).read_text())


def medians(path):
    """(context, plain name -> benchmark entry) of one result file, medians only."""
    data = json.loads(Path(path).read_text())
    out = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median":
            out[normal(b["run_name"])] = b
    return data["context"], out


def run(binary, benchmark_filter):
    """One repetition of the benchmarks the filter selects: run_name -> (real_time, time_unit)."""
    out = subprocess.run([str(binary), f"--benchmark_filter={benchmark_filter}", "--benchmark_format=json"],
                         stdout=subprocess.PIPE, text=True, check=True).stdout
    return {b["run_name"]: (b["real_time"], b["time_unit"]) for b in json.loads(out)["benchmarks"]}
