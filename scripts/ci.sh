#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# The whole test suite, as CI runs it (.ci/run) and as the README tells a new user to:
#  1. installs every package (scripts/install-deps.sh);
#  2. builds in build/ (Release, GCC) and runs every test there but the fuzz test (the
#     fuzzers are built only in the sanitizer tree);
#  3. builds again with clang++-14, AddressSanitizer + UndefinedBehaviorSanitizer and the
#     libFuzzer targets in build-sanitize/ (the "sanitize" preset of CMakePresets.json: -O1,
#     assertions on, no benchmarks) and runs every test again there, the fuzz test
#     (scripts/fuzz.sh on the fuzzers of that tree, 10 s each) included. Any sanitizer
#     report aborts its test, so the run fails. The performance suite's smoke test (a script
#     timing the release binary) is left out there.
# Exits non-zero on the first failure.
#   scripts/ci.sh            (TET_CI_SANITIZE=0 skips step 3)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja
cmake --build build
ctest --test-dir build --output-on-failure -j2
echo "ci: release build and tests done in $((SECONDS - start)) s"
if [ "${TET_CI_SANITIZE:-1}" != 0 ]; then
  cmake --preset sanitize
  cmake --build --preset sanitize
  echo "ci: sanitizer build done in $((SECONDS - start)) s"
  # The environment (ASAN_OPTIONS with halt_on_error, UBSAN_OPTIONS, the adversarial ray
  # count) is the test preset's; ctest -j2 uses both cores.
  ctest --preset sanitize -j2
  echo "ci: sanitizer build and tests done in $((SECONDS - start)) s"
fi
echo "ci: all passed in $((SECONDS - start)) s"
