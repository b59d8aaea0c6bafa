#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Installs every Debian 12 package that tetrender's build, tests, fuzzers and apps need.
# Idempotent: running it again installs nothing new.
set -euo pipefail
packages=(
  g++ cmake ninja-build pkg-config git ca-certificates
  # OpenImageIO's CMake export names files from openimageio-tools and python3-imath.
  libtet1.5-dev libcgal-dev libembree-dev libglm-dev libopenimageio-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev libpugixml-dev zlib1g-dev
  openimageio-tools python3-imath clang-14 libclang-rt-14-dev
  # VTK itself, for tests/vtk_crosscheck_test: files written by real VTK.
  python3-vtk9
  # bench/perf_suite.py renders with VTK offscreen under xvfb-run.
  xvfb xauth
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
