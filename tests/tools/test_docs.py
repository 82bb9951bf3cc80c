"""The README is the short manual and docs/ holds the rest: README.md is at most 12,000
characters and starts with the two commands that .ci/run and users depend on, lists the
exit codes once, every docs/*.md page is listed in docs/index.md, each generated page there
names a generator in tools/ that writes it, and every relative link of README.md,
tests/README.md and docs/*.md reaches an existing file (and heading, for a link with #).

    python3 test_docs.py ORTHOPD FIXTURE REPO
"""

import re
import sys
from pathlib import Path
from urllib.parse import unquote

from common import Checks

README_LIMIT = 12000
COMMANDS = (
    "bash tools/setup.sh && bash tools/build.sh && ./build/orthopd run scenes/concrete-iso.toml --out runs/concrete-iso",
    "bash tools/setup.sh && bash tools/build.sh && ctest --test-dir build --output-on-failure",
)
README_START = "# OrthoPD\n\n```sh\n" + "\n".join(COMMANDS) + "\n```\n"

FENCE = re.compile(r"^(```|~~~).*?^\1[ \t]*$", re.M | re.S)
CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1", re.S)
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HEADING = re.compile(r"^#{1,6}[ \t]+(.+?)[ \t#]*$", re.M)


def prose(text):
    """The text without fenced code blocks and code spans, where brackets are not links."""
    return CODE_SPAN.sub("", FENCE.sub("", text))


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"`([^`]*)`", r"\1", heading)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # a link's text only
    text = re.sub(r"[^\w\- ]", "", text.lower())
    return text.replace(" ", "-")


def anchors(path):
    seen, out = {}, set()
    for h in HEADING.findall(FENCE.sub("", path.read_text())):
        s = slug(h)
        n = seen.get(s, 0)
        seen[s] = n + 1
        out.add(s if n == 0 else f"{s}-{n}")
    return out


def links(path):
    for target in LINK.findall(prose(path.read_text())):
        if re.match(r"[a-z][a-z0-9+.-]*:", target, re.I):  # https:, mailto:, ...
            continue
        yield target


def check_links(c, repo, page):
    rel = page.relative_to(repo)
    for target in links(page):
        file_part, _, anchor = target.partition("#")
        dest = (page.parent / unquote(file_part)).resolve() if file_part else page.resolve()
        inside = dest == repo.resolve() or repo.resolve() in dest.parents
        c.check(inside and dest.exists(), f"{rel}: link '{target}' reaches no file of the repository")
        if anchor and inside and dest.is_file() and dest.suffix == ".md":
            c.check(anchor in anchors(dest), f"{rel}: link '{target}': {dest.name} has no heading '#{anchor}'")


def check_readme(c, repo):
    readme = repo / "README.md"
    text = readme.read_text()
    c.check(len(text) <= README_LIMIT, f"README.md is {len(text)} characters, at most {README_LIMIT}")
    c.check(text.startswith(README_START),
            "README.md starts with its title and one code block of exactly the two commands:\n  "
            + "\n  ".join(COMMANDS))
    ci = repo / ".ci" / "run"
    if ci.is_file():
        c.check(COMMANDS[1] in ci.read_text(), ".ci/run runs the README's test command")
    exit_lists = re.findall(r"^\s*(?:[-*]\s*)?\**Exit codes\**", prose(text), flags=re.M | re.I)
    c.check(len(exit_lists) == 1, f"README.md lists the exit codes once ({len(exit_lists)} lists)")


def generated_rows(index_text):
    """(page, generator) of each row of the index's table of generated pages."""
    part = index_text.split("## Generated pages", 1)
    if len(part) < 2:
        return []
    section = part[1].split("\n## ", 1)[0]
    rows = []
    for line in section.splitlines():
        cells = [x.strip() for x in line.strip().strip("|").split("|")]
        if len(cells) < 3 or not LINK.search(cells[0]):
            continue
        page = LINK.search(cells[0]).group(1)
        tools = re.findall(r"`(tools/[\w./-]+)`", cells[2])
        rows.append((page, tools))
    return rows


def check_index(c, repo):
    docs = repo / "docs"
    index = docs / "index.md"
    c.check(index.is_file(), "docs/index.md exists")
    if not index.is_file():
        return
    text = index.read_text()
    listed = {(docs / unquote(t.partition("#")[0])).resolve() for t in links(index) if t.partition("#")[0]}
    for page in sorted(docs.glob("*.md")):
        c.check(page.resolve() in listed, f"docs/{page.name} is listed in docs/index.md")
    rows = generated_rows(text)
    c.check(len(rows) >= 6, f"docs/index.md has a table of the generated pages ({len(rows)} rows)")
    for page, tools in rows:
        stem = Path(page).stem  # tools/mpi_scaling.py writes OUT.md, OUT.json and OUT.png
        c.check(len(tools) == 1, f"docs/index.md: {page} names exactly one generator ({tools})")
        for tool in tools:
            f = repo / tool
            c.check(f.is_file() and stem in f.read_text(), f"docs/index.md: {tool} exists and names {stem}")


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    repo = Path(repo)
    check_readme(c, repo)
    check_index(c, repo)
    for page in [repo / "README.md", repo / "tests" / "README.md", *sorted((repo / "docs").glob("*.md"))]:
        if page.is_file():
            check_links(c, repo, page)
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
