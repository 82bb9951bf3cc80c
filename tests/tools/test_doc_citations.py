"""The repository cites its own model: no code or doc names the spec kept outside it, every
"docs/model.md section N" names a numbered section docs/model.md has, and every quoted
section of docs/model-notes.md exists there.

    python3 test_doc_citations.py ORTHOPD FIXTURE REPO
"""

import re
import sys
from pathlib import Path

from common import Checks

OUTSIDE_SPEC = "MODEL" + ".md"  # spelled apart so that this file does not cite it
WHERE = ["src", "include", "apps", "tests", "bench", "tools", "docs", "README.md", "CMakeLists.txt"]
TEXT = {".cpp", ".hpp", ".h", ".py", ".sh", ".md", ".txt", ".toml", ".cmake"}

# "docs/model.md section 4", "[model.md](model.md) section 13", "model.md sections 2 and 4",
# "docs/model.md, section 11"; the numbers after "section(s)" up to the next word that is not one.
MODEL_CITE = re.compile(r"model\.md\)?,? sections? (\d+(?:(?:,| and| to) \d+)*)")
NOTES_CITE = re.compile(r"model-notes\.md\)?,\s+\"([^\"]+)\"")


def files(repo):
    for name in WHERE:
        p = repo / name
        if p.is_file():
            yield p
        elif p.is_dir():
            yield from (f for f in sorted(p.rglob("*")) if f.is_file() and f.suffix in TEXT)


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    repo = Path(repo)
    model, notes = repo / "docs" / "model.md", repo / "docs" / "model-notes.md"
    c.check(model.is_file(), "docs/model.md exists")
    sections = set(re.findall(r"^## (\d+) ", model.read_text(), flags=re.M)) if model.is_file() else set()
    headings = re.findall(r"^## (.+)$", notes.read_text(), flags=re.M) if notes.is_file() else []
    cited = 0
    for f in files(repo):
        text = f.read_text(errors="replace")
        rel = f.relative_to(repo)
        c.check(OUTSIDE_SPEC not in text, f"{rel} does not cite {OUTSIDE_SPEC}, a file outside the repository")
        for m in MODEL_CITE.finditer(text):
            for n in re.findall(r"\d+", m.group(1)):
                cited += 1
                c.check(n in sections, f"{rel}: '{m.group(0)}' names section {n}, which docs/model.md lacks")
        for m in NOTES_CITE.finditer(" ".join(text.split())):
            c.check(any(h.startswith(m.group(1)) for h in headings),
                    f"{rel}: '{m.group(0)}' names a section docs/model-notes.md lacks")
    c.check(cited >= 20, f"the code and docs cite docs/model.md sections ({cited} found)")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
