#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Runs every libFuzzer target (fuzz/*_fuzzer.cpp) for a bounded time from its seed corpus
# (fuzz/corpus/NAME/, NAME = the file name without _fuzzer). The fuzzers live in the
# sanitizer tree (the "sanitize" preset: clang++-14, ASan + UBSan, TET_BUILD_FUZZERS):
#  - given BUILD_DIR (ctest's fuzz_readers_briefly gives its own tree), it runs the fuzzers
#    built there and builds nothing;
#  - without it, it configures build-sanitize/ with the preset when that is not done yet,
#    and builds the fuzzers there (and only what they need).
# Exits non-zero on the first finding; the crashing input is left in BUILD_DIR/fuzz/findings/.
#   scripts/fuzz.sh [SECONDS_PER_TARGET [BUILD_DIR]]     (default 20 s, build-sanitize)
set -euo pipefail
seconds="${1:-20}"
given="${2:-}"
[ -z "$given" ] || given="$(cd "$given" && pwd)"
cd "$(dirname "$0")/.."
targets=()
for source in fuzz/*_fuzzer.cpp; do targets+=("$(basename "$source" .cpp)"); done
if [ -n "$given" ]; then
  build="$given"
  for target in "${targets[@]}"; do
    if [ ! -x "$build/fuzz/$target" ]; then
      echo "fuzz.sh: $build/fuzz/$target is not built (cmake --preset sanitize, then" \
        "cmake --build --preset sanitize)" >&2
      exit 1
    fi
  done
else
  build=build-sanitize
  if ! command -v clang++-14 >/dev/null; then
    echo "fuzz.sh: clang++-14 not found (scripts/install-deps.sh installs clang-14)" >&2
    exit 1
  fi
  [ -f "$build/CMakeCache.txt" ] || cmake --preset sanitize >/dev/null
  cmake --build --preset sanitize --target "${targets[@]}"
fi
mkdir -p "$build/fuzz/findings"
for target in "${targets[@]}"; do
  corpus="$build/fuzz/corpus/$target"
  mkdir -p "$corpus"
  seeds="fuzz/corpus/${target%_fuzzer}"
  [ -d "$seeds" ] || seeds=""
  echo "== $target: ${seconds} s"
  # A lying header must fail before allocating: 1 GB is plenty for inputs of 64 KiB.
  "$build/fuzz/$target" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=1024 \
    -malloc_limit_mb=1024 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$build/fuzz/findings/$target-" "$corpus" $seeds 2>&1 |
    grep -E '^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ *DONE)|ERROR|SUMMARY|Test unit written' || true
  if ls "$build/fuzz/findings/$target-"* >/dev/null 2>&1; then
    echo "$target: finding(s) in $build/fuzz/findings/" >&2
    exit 1
  fi
done
echo "fuzz: no findings"
