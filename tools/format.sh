#!/usr/bin/env bash
# Formats OrthoPD's C++ files (src/, include/, apps/, bench/, tests/) with clang-format 14 and
# the repository's .clang-format. Without arguments it rewrites the files in place; with
# --check it changes nothing, lists the files whose formatting differs and exits 1 (CI).
# The version is pinned: another clang-format release lays out some lines differently, so the
# check would disagree between machines.
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=clang-format-14
check=0
case "${1:-}" in
  --check) check=1 ;;
  "") ;;
  *) echo "usage: bash tools/format.sh [--check]" >&2; exit 2 ;;
esac
if ! command -v "$clang_format" > /dev/null; then
  echo "format: $clang_format not found: bash tools/setup.sh installs it (Debian package clang-format-14)" >&2
  exit 2
fi
[ -f .clang-format ] || { echo "format: no .clang-format at the repository root" >&2; exit 2; }
mapfile -t files < <(find src include apps bench tests -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) | LC_ALL=C sort)
if ((check == 0)); then
  "$clang_format" -i "${files[@]}"
  echo "format: ${#files[@]} files formatted"
  exit 0
fi
# One clang-format process for all files: --dry-run --Werror reports each differing line as
# "FILE:LINE:COL: error: code should be clang-formatted" and exits non-zero; the files named
# are the list. Any other failure (an unreadable .clang-format, say) is shown as it is.
status=0
report=$("$clang_format" --dry-run --Werror "${files[@]}" 2>&1) || status=$?
mapfile -t unformatted < <(sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' <<< "$report" | uniq)
if ((status != 0 && ${#unformatted[@]} == 0)); then
  echo "format: $clang_format failed:" >&2
  echo "$report" >&2
  exit 2
fi
if ((${#unformatted[@]})); then
  echo "format: ${#unformatted[@]} of ${#files[@]} files are not formatted (bash tools/format.sh formats them):" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  exit 1
fi
echo "format: all ${#files[@]} files formatted"
