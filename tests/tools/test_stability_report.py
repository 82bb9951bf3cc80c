"""tools/make_stability.py: docs/stability.md is what the script makes of the committed
docs/stability.json (so the report is not edited by hand and the script still reads its own
JSON), and it writes no other page: docs/accuracy.md belongs to tools/study.py, whose
Stability section is orthopd_tools.stability.accuracy_section of the same JSON.

    python3 test_stability_report.py ORTHOPD FIXTURE REPO
"""

import json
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
    sys.path.insert(0, str(repo / "tools"))
    from orthopd_tools.stability import accuracy_section

    script = [sys.executable, str(repo / "tools" / "make_stability.py"), "--json", str(repo / "docs" / "stability.json")]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        r = subprocess.run(script + ["--out", str(tmp / "stability.md")], capture_output=True, text=True)
        c.check(r.returncode == 0, f"make_stability.py exits 0 (Eq. 29 safe in every case): {r.stdout}{r.stderr}")
        c.check((tmp / "stability.md").read_text() == (repo / "docs" / "stability.md").read_text(),
                "docs/stability.md is what make_stability.py writes from docs/stability.json")
        c.check("out of date" not in r.stderr, f"the committed accuracy.md has this matrix's section: {r.stderr}")
        r = subprocess.run(script + ["--out", str(tmp / "s.md"), "--accuracy", str(tmp / "accuracy.md")],
                           capture_output=True, text=True)
        c.check(r.returncode == 2 and not (tmp / "accuracy.md").exists(),
                f"make_stability.py writes no part of accuracy.md (no --accuracy): {r.stderr}")
    expected = accuracy_section(json.loads((repo / "docs" / "stability.json").read_text()))
    committed = section((repo / "docs" / "accuracy.md").read_text())
    c.check(committed is not None and committed == expected.rstrip("\n") + "\n",
            "the Stability section of docs/accuracy.md is the package's, from docs/stability.json")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
