#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Builds every libFuzzer target (fuzz/*_fuzzer.cpp) with clang++-14, ASan and UBSan in
# build-fuzz/, and runs each for a bounded time from its seed corpus (fuzz/corpus/NAME/,
# NAME = the file name without _fuzzer). Exits non-zero on the first finding; the crashing
# input is left in build-fuzz/findings/.
#   scripts/fuzz.sh [SECONDS_PER_TARGET]     (default 20)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
build="${TET_FUZZ_BUILD_DIR:-build-fuzz}"
if ! command -v clang++-14 >/dev/null; then
  echo "fuzz.sh: clang++-14 not found (scripts/install-deps.sh installs clang-14)" >&2
  exit 1
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTET_BUILD_FUZZERS=ON -DTET_BUILD_TESTS=OFF -DTET_BUILD_BENCH=OFF >/dev/null
targets=()
for source in fuzz/*_fuzzer.cpp; do targets+=("$(basename "$source" .cpp)"); done
cmake --build "$build" --target "${targets[@]}"
mkdir -p "$build/findings"
for target in "${targets[@]}"; do
  corpus="$build/corpus/$target"
  mkdir -p "$corpus"
  seeds="fuzz/corpus/${target%_fuzzer}"
  [ -d "$seeds" ] || seeds=""
  echo "== $target: ${seconds} s"
  # A lying header must fail before allocating: 1 GB is plenty for inputs of 64 KiB.
  "$build/fuzz/$target" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=1024 \
    -malloc_limit_mb=1024 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$build/findings/$target-" "$corpus" $seeds 2>&1 |
    grep -E '^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ *DONE)|ERROR|SUMMARY|Test unit written' || true
  if ls "$build/findings/$target-"* >/dev/null 2>&1; then
    echo "$target: finding(s) in $build/findings/" >&2
    exit 1
  fi
done
echo "fuzz: no findings"
