#!/usr/bin/env bash
# Fuzzes the scene loader with libFuzzer (clang, AddressSanitizer, UndefinedBehaviorSanitizer)
# for SECONDS (default 60): builds build-fuzz/fuzz_scene_loader, replays the kept crashing
# inputs (tests/fuzz/crashes/: each must now pass), then fuzzes from the shipped and broken
# scenes. A new crashing input is written to build-fuzz/ (crash-<sha1>); copy it into
# tests/fuzz/crashes/ with the fix, so that it stays a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
mkdir -p build-fuzz/corpus
: > build-fuzz/build.log
# toml++ is compiled in (header-only) so that libFuzzer sees its branches, with NDEBUG as in
# Debian's library that OrthoPD links: toml++ 3.3's internal assertions fire on inputs its
# parser then rejects properly (tests/fuzz/crashes/toml-assert-nul-in-table-header.toml).
flags=(-std=c++20 -O1 -g -DNDEBUG -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -DTOML_HEADER_ONLY=1
       -Iinclude)
objects=()
for src in tests/fuzz/fuzz_scene_loader.cpp src/scene_loader.cpp src/law.cpp src/stencil.cpp; do
  obj=build-fuzz/$(basename "$src" .cpp).o
  if [ ! -e "$obj" ] || [ "$src" -nt "$obj" ] || [ -n "$(find include -newer "$obj" -name '*.hpp')" ]; then
    clang++ "${flags[@]}" -c "$src" -o "$obj" >> build-fuzz/build.log 2>&1 || { cat build-fuzz/build.log; exit 1; }
  fi
  objects+=("$obj")
done
clang++ "${flags[@]}" "${objects[@]}" -o build-fuzz/fuzz_scene_loader >> build-fuzz/build.log 2>&1 ||
  { cat build-fuzz/build.log; exit 1; }
crashes=(tests/fuzz/crashes/*)
if [ -e "${crashes[0]}" ]; then
  build-fuzz/fuzz_scene_loader "${crashes[@]}" > build-fuzz/replay.log 2>&1 || { tail -40 build-fuzz/replay.log; exit 1; }
  echo "fuzz: ${#crashes[@]} kept crashing inputs pass"
fi
build-fuzz/fuzz_scene_loader -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
  -artifact_prefix=build-fuzz/ build-fuzz/corpus scenes tests/bad_scenes tests/fixtures > build-fuzz/fuzz.log 2>&1 ||
  { tail -60 build-fuzz/fuzz.log; exit 1; }
echo "fuzz: $(grep -c . <(ls build-fuzz/corpus)) inputs in the corpus, no crash in ${seconds} s ($(tail -1 build-fuzz/fuzz.log))"
