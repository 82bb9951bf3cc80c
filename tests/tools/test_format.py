"""tools/format.sh and .clang-format: --check lists every C++ file of src/, include/, apps/,
bench/ and tests/ whose layout differs and exits 1, changing nothing; without arguments the
script formats those files in place, after which --check passes; files outside those folders
are not its business. The style keeps what the code relies on: comment tables are not
reflowed, OpenMP pragmas stay whole, include groups stay apart.

    python3 test_format.py ORTHOPD FIXTURE REPO
"""

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from common import Checks

# Laid out as the style wants it: a long comment table that reflowing would break, an
# OpenMP pragma with its loop, short if/else on one line, the include groups.
FORMATTED = """\
#include "orthopd/discretization/fields.hpp"

#include <cstdint>

#include "orthopd/discretization/bonds.hpp"
#include "private.hpp"

// | column a | column b | column c | column d | column e | column f | column g | column h | column i | column j | column k | l |
void kick(double* v, const double* f, double k, std::int64_t n) {
#pragma omp parallel for simd schedule(static) reduction(+ : not_finite) if (n > 1000)
  for (std::int64_t i = 0; i < n; ++i) v[i] += k * f[i];
  if (n == 0) return;
  else v[0] = 0;
}
"""
UNFORMATTED = "int  f( int x ){return x;}\n"


def run(tree, *args):
    return subprocess.run(["bash", "tools/format.sh", *args], cwd=tree, capture_output=True, text=True)


def main(orthopd, fixture, repo):
    del orthopd, fixture
    c = Checks()
    repo = Path(repo)
    if shutil.which("clang-format-14") is None:
        print("clang-format-14 is missing: bash tools/setup.sh installs it")
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp)
        (tree / "tools").mkdir()
        shutil.copy(repo / "tools" / "format.sh", tree / "tools")
        shutil.copy(repo / ".clang-format", tree)
        good = {"src/good.cpp": FORMATTED, "include/orthopd/good.hpp": "#pragma once\n\nint g();\n"}
        bad = ["src/layer/bad.cpp", "include/orthopd/bad.hpp", "apps/orthopd/main.cpp", "bench/bad.cpp",
               "tests/unit/bad.cpp"]
        outside = "build/generated.cpp"
        for path, text in [*good.items(), *((p, UNFORMATTED) for p in bad), (outside, UNFORMATTED)]:
            (tree / path).parent.mkdir(parents=True, exist_ok=True)
            (tree / path).write_text(text)

        r = run(tree, "--check")
        listed = {line.strip() for line in r.stderr.splitlines()[1:]}
        c.check(r.returncode == 1, f"--check fails on unformatted files (exit {r.returncode}): {r.stderr}")
        c.check(listed == set(bad), f"--check lists exactly the unformatted files: {sorted(listed)}")
        c.check(all((tree / p).read_text() == UNFORMATTED for p in bad), "--check changes no file")

        r = run(tree)
        c.check(r.returncode == 0, f"format.sh formats in place: {r.stderr}")
        c.check(all((tree / p).read_text() != UNFORMATTED for p in bad), "every listed file was rewritten")
        for path, text in good.items():
            c.check((tree / path).read_text() == text, f"{path}, formatted already, is left as it was")
        c.check((tree / outside).read_text() == UNFORMATTED, f"{outside} is outside the formatted folders")
        r = run(tree, "--check")
        c.check(r.returncode == 0, f"--check passes once formatted: {r.stderr}")

        c.check(run(tree, "--fix").returncode == 2, "an unknown argument is refused")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
