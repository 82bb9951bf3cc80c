#!/usr/bin/env bash
# Regenerates tests/golden/*.json from the scenes in scenes/, on purpose: after a change of
# the physics (or of a scene) that you mean to make. Shows what moved; commit the diff with
# the reason in the message.
#
#   bash tools/regenerate-golden.sh [--only GTEST_FILTER]   e.g. --only '*concrete_iso*'
set -euo pipefail
cd "$(dirname "$0")/.."
filter='*'
if [[ "${1:-}" == "--only" ]]; then filter="${2:?--only needs a gtest filter}"; fi
cmake --build build --target regression_tests > /dev/null
ORTHOPD_REGENERATE_GOLDEN=1 ./build/tests/regression_tests --gtest_filter="$filter" | grep -E "regenerated|FAILED" || true
git --no-pager diff --stat -- tests/golden
