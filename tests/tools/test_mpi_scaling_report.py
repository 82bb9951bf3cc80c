"""tools/mpi_scaling.py --redraw: docs/mpi-scaling.md is what the script makes of the
committed docs/mpi-scaling.json (so the report's prose and tables are not edited by hand and
the script still reads its own JSON), and it draws the figure.

    python3 test_mpi_scaling_report.py ORTHOPD FIXTURE REPO
"""

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    repo = Path(repo)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "mpi-scaling"
        shutil.copy(repo / "docs" / "mpi-scaling.json", str(out) + ".json")
        r = subprocess.run([sys.executable, str(repo / "tools" / "mpi_scaling.py"), "--redraw", "--out", str(out)],
                           capture_output=True, text=True)
        c.check(r.returncode == 0, f"mpi_scaling.py --redraw exits 0: {r.stdout}{r.stderr}")
        made = Path(str(out) + ".md").read_text()
        c.check(made == (repo / "docs" / "mpi-scaling.md").read_text(),
                "docs/mpi-scaling.md is what mpi_scaling.py writes from docs/mpi-scaling.json")
        png = Path(str(out) + ".png")
        c.check(png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", "the figure is a PNG")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
