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
# Exits non-zero on the first failure. Each stage prints its wall time and the CPU time
# (user + system) of what it ran: on this shared 2-core machine the CPU time, not the wall
# time, says whether the suite got faster.
#
# Where the time goes, and what was decided (issue 20; the figures are the README's CI
# measurements):
#  - ccache across clones: no test is compiled with a clone's absolute path (the tests get
#    their data and programs as paths relative to their executable, tests/test_paths.h), so
#    a second clone compiles nothing the first did; what is left to do in a warm clone is
#    linking, the test discovery, and two files: io/image_io.cpp (the image plugin's build
#    path) and tetrender/default_scene.cpp (.incbin, which ccache does not cache).
#  - Both stages run every test: no test is identical in the two trees (each runs the
#    project's code as that tree compiled it), so none is dropped from either.
#  - The sanitizer options stay as they are: measured on the heaviest sanitizer tests,
#    detect_stack_use_after_return costs 3-11 % and detect_leaks 10-23 % of their CPU time,
#    and both are checks this suite promises.
#  - ctest -j2: the tests are CPU-bound (the test stages keep both cores busy to within 1 %),
#    so more jobs would only share the same cores. The slow tests carry a COST
#    (tests/CMakeLists.txt), so a fresh clone starts them first.
#   scripts/ci.sh            (TET_CI_SANITIZE=0 skips step 3)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
# cpu sets cpu_now to the CPU time (user + system, s) of the children finished so far: the
# second line of bash's `times`, run in this shell (a subshell would count its own).
cpu_file=$(mktemp)
trap 'rm -f "$cpu_file"' EXIT
cpu() {
  times >"$cpu_file"
  cpu_now=$(awk 'NR == 2 { gsub(/[ms]/, " "); print int($1 * 60 + $2 + $3 * 60 + $4) }' "$cpu_file")
}
cpu
stage_start=$SECONDS
stage_cpu=$cpu_now
stage() {
  cpu
  echo "ci: $1: $((SECONDS - stage_start)) s, CPU $((cpu_now - stage_cpu)) s" \
    "(total $((SECONDS - start)) s, CPU ${cpu_now} s)"
  stage_start=$SECONDS
  stage_cpu=$cpu_now
}
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja
cmake --build build
stage "release build"
ctest --test-dir build --output-on-failure -j2
stage "release tests"
if [ "${TET_CI_SANITIZE:-1}" != 0 ]; then
  cmake --preset sanitize
  cmake --build --preset sanitize
  stage "sanitizer build"
  # The environment (ASAN_OPTIONS with halt_on_error, UBSAN_OPTIONS, the adversarial ray
  # count) is the test preset's; ctest -j2 uses both cores.
  ctest --preset sanitize -j2
  stage "sanitizer tests"
fi
cpu
echo "ci: all passed in $((SECONDS - start)) s, CPU ${cpu_now} s"
