"""Where the repository is; command-line paths are taken from its root, and the pages print
paths relative to it (never a machine's own path)."""

from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent


def repo_path(arg):
    """A command-line path: a relative one is taken from the repository root."""
    p = Path(arg)
    return p if p.is_absolute() else REPO / p


def relative(path):
    """The path relative to the repository (with /), or None when it lies outside."""
    try:
        return Path(path).resolve().relative_to(REPO).as_posix()
    except ValueError:
        return None


def shown(path):
    """A path for messages and commands: relative to the repository when inside it."""
    inside = relative(path)
    return str(path) if inside is None else inside


def display_path(path):
    """A path a generated page may print: relative to the repository; outside it, its name."""
    inside = relative(path)
    return Path(path).name if inside is None else inside
