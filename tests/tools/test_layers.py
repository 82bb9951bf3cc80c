"""The layers of docs/architecture.md: every C++ file of src/ and include/orthopd/ is in a
layer folder of that page's table, the same folders under both, and includes only its own
layer and the layers below it; a file the table does not name, or an include that runs up,
is listed with the line that makes it. The check itself is tried on a small tree that breaks
each rule once.

    python3 test_layers.py ORTHOPD FIXTURE REPO
"""

import re
import sys
import tempfile
from pathlib import Path

from common import Checks

INCLUDE = re.compile(r'^#include "(?:orthopd/)?([^"/]+)/[^"]+"', re.M)


def layers_of(architecture):
    """The layer names of the table under '## Layers', top to bottom."""
    section = architecture.split("## Layers", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^\| `([a-z_]+)` \|", section, re.M)


def problems(repo, order):
    """Every file outside a layer folder and every include that runs up, as text."""
    rank = {name: i for i, name in enumerate(reversed(order))}  # 0: the bottom layer
    found = []
    files = [*(repo / "src").rglob("*.[ch]pp"), *(repo / "include" / "orthopd").rglob("*.hpp")]
    for path in sorted(files):
        rel = path.relative_to(repo)
        layer = rel.parts[1] if rel.parts[0] == "src" else rel.parts[2]
        if layer not in rank or len(rel.parts) != (3 if rel.parts[0] == "src" else 4):
            found.append(f"{rel}: not in a layer folder of {sorted(rank)}")
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if m and m.group(1) in rank and rank[m.group(1)] > rank[layer]:
                found.append(f"{rel}:{number}: {line.strip()} ({layer} includes {m.group(1)}, above it)")
            elif m and m.group(1) not in rank:
                found.append(f"{rel}:{number}: {line.strip()} (no layer {m.group(1)})")
    return found


def main(_orthopd, _fixture, repo):
    repo = Path(repo)
    c = Checks()
    order = layers_of((repo / "docs" / "architecture.md").read_text())
    c.check(len(order) >= 5 and order[-1] == "support", f"docs/architecture.md's table of layers: {order}")

    found = problems(repo, order)
    c.check(not found, "every file in a layer, no include upward:\n  " + "\n  ".join(found))

    with tempfile.TemporaryDirectory() as tmp:  # the check finds each kind of breach
        tree = Path(tmp)
        files = {
            "src/low/a.cpp": '#include "orthopd/low/a.hpp"\n',
            "include/orthopd/low/a.hpp": '#include "orthopd/high/b.hpp"\n',  # up
            "src/high/b.cpp": '#include "orthopd/low/a.hpp"\n#include "high/private.hpp"\n',
            "src/high/private.hpp": "",
            "src/flat.cpp": "",  # outside the folders
            "src/high/c.cpp": '#include "orthopd/nowhere/c.hpp"\n',  # no such layer
        }
        for name, text in files.items():
            (tree / name).parent.mkdir(parents=True, exist_ok=True)
            (tree / name).write_text(text)
        got = problems(tree, ["high", "low"])
        c.check(len(got) == 3, f"a small tree's three breaches are found: {got}")
        c.check(any("a.hpp:1" in g and "above it" in g for g in got), "an include upward is named")
        c.check(any(g.startswith("src/flat.cpp") for g in got), "a file outside the layer folders is named")
        c.check(any("no layer nowhere" in g for g in got), "an include of no layer is named")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
