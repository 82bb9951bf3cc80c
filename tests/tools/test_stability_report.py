"""tools/make_stability.py: docs/stability.md and the Stability section of docs/accuracy.md
are what the script makes of the committed docs/stability.json (so the report is not edited
by hand and the script still reads its own JSON), and the script replaces only its own
section of an accuracy.md that has others.

    python3 test_stability_report.py ORTHOPD FIXTURE REPO
"""

import re
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks


def section(text):
    m = re.search(r"## Stability\n.*?(?=\n## |\Z)", text, flags=re.S)
    return m.group(0) if m else None


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    repo = Path(repo)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        other = "# Accuracy\n\n## Error against run time\n\nkept as it is\n\n## Stability\n\nold\n\n## Later\n\nkept too\n"
        (tmp / "accuracy.md").write_text(other)
        r = subprocess.run([sys.executable, str(repo / "tools" / "make_stability.py"), "--json",
                            str(repo / "docs" / "stability.json"), "--out", str(tmp / "stability.md"),
                            "--accuracy", str(tmp / "accuracy.md")], capture_output=True, text=True)
        c.check(r.returncode == 0, f"make_stability.py exits 0 (Eq. 29 safe in every case): {r.stdout}{r.stderr}")
        made = (tmp / "stability.md").read_text()
        c.check(made == (repo / "docs" / "stability.md").read_text(),
                "docs/stability.md is what make_stability.py writes from docs/stability.json")
        acc = (tmp / "accuracy.md").read_text()
        c.check("kept as it is" in acc and "kept too" in acc and "\nold\n" not in acc,
                "only the Stability section of accuracy.md is replaced")
        committed = section((repo / "docs" / "accuracy.md").read_text())
        c.check(committed is not None and committed == section(acc),
                "the Stability section of docs/accuracy.md is the script's")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
