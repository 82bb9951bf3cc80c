"""Shared by the tools tests: a small run of the command-line fixture with output."""

import subprocess
import sys
from pathlib import Path

SKIP = 77  # CTest SKIP_RETURN_CODE of the tools tests

# Every kind of output at a few times of the 4 us fixture (tests/fixtures/small-crack.toml).
OUTPUT = [
    "--set", 'output.fields=["displacement", "damage", "velocity"]',
    "--set", "output.snapshot_interval=1e-6",
    "--set", "output.snapshot_at=[2.5e-6]",
    "--set", "output.image_at=[0.0, 2e-6, 4e-6]",
    "--set", "output.image_scale=6",
]


def run_fixture(orthopd, fixture, out, extra=()):
    cmd = [orthopd, "run", fixture, "--out", str(out), "--threads", "1", *OUTPUT, *extra]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}{r.stderr}")
    return Path(out)


class Checks:
    """Collects failures instead of stopping at the first, and exits 1 if any."""

    def __init__(self):
        self.failures = 0
        self.passed = 0

    def check(self, ok, what):
        if ok:
            self.passed += 1
        else:
            self.failures += 1
            print(f"FAILED: {what}")

    def done(self):
        print(f"{self.passed} passed, {self.failures} failed")
        return 1 if self.failures else 0
