"""The formatting shared by the generated pages, and writing a file whole."""

import csv
from pathlib import Path

from orthopd_tools.paper import US


def us(t):
    """A time in microseconds, two decimals; None: "never"."""
    return "never" if t is None else f"{t / US:.2f}"


def diff_time(t, paper):
    """OrthoPD's time and its difference from the paper's, in us."""
    if t is None:
        return "never"
    return f"{t / US:.2f} ({(t - paper) / US:+.2f} us)"


def diff_count(n, paper):
    """OrthoPD's count and its difference from the paper's, in percent."""
    if n is None:
        return "not sampled"
    return f"{n} ({(n - paper) / paper * 100:+.1f} %)"


def table(header, rows):
    """A Markdown table as a list of lines."""
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out


def write_atomic(path, text):
    """Writes text under a temporary name and renames it: a reader never sees half a page."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(path.name + ".part")
    part.write_text(text)
    part.replace(path)


def write_csv(path, rows):
    """Writes dict rows (the first row's keys the header, None as an empty cell) as
    write_atomic writes text."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(path.name + ".part")
    with part.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    part.replace(path)


def block(name, lines):
    """A generated block of a page: its lines between two markers that name it, so that the
    part of a generator that makes it can rewrite it alone (splice_block)."""
    return [f"<!-- begin {name}: written whole by its generator -->"] + lines + [f"<!-- end {name} -->"]


def find_block(text, name):
    """The block `name` of a page's text (markers included), or None."""
    start = text.find(f"<!-- begin {name}:")
    end = text.find(f"<!-- end {name} -->", start)
    if start < 0 or end < 0:
        return None
    return text[start:end + len(f"<!-- end {name} -->")]


def splice_block(text, name, new, before):
    """The page's text with its block `name` replaced by `new` (block()'s lines as text);
    without one, `new` goes in before the first line that is `before` (a heading), or at the end."""
    old = find_block(text, name)
    if old is not None:
        return text.replace(old, new, 1)
    lines = text.split("\n")
    at = lines.index(before) if before in lines else len(lines)
    return "\n".join(lines[:at] + new.split("\n") + [""] + lines[at:])
