#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Installs every Debian 12 package that tetrender's build, tests, fuzzers and apps need.
# Idempotent: running it again installs nothing new.
set -euo pipefail
packages=(
  g++ cmake ninja-build pkg-config git ca-certificates ccache
  # OpenImageIO's CMake export names files from openimageio-tools and python3-imath.
  libtet1.5-dev libcgal-dev libembree-dev libglm-dev libopenimageio-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev libpugixml-dev zlib1g-dev
  openimageio-tools python3-imath clang-14 libclang-rt-14-dev
  # tests/exact_against_mpmath.py: the exact integrator against 50-digit arithmetic.
  python3-mpmath
  # Movies of animations (render --orbit N --out movie.mp4) and their test's ffprobe.
  ffmpeg
  # VTK itself, for tests/vtk_crosscheck_test: files written by real VTK.
  python3-vtk9
  # bench/perf_suite.py renders with VTK offscreen under xvfb-run.
  xvfb xauth
  # The Python module (python/) and its tests; meshio for mesh conversion, matplotlib for
  # the README example.
  pybind11-dev python3-dev python3-numpy python3-pytest python3-meshio python3-matplotlib
  # Gmsh's library for .msh and Medit .mesh files, and the gmsh program for cross-checks.
  libgmsh-dev gmsh
  # The font of the colour legend's text (--legend), drawn by OpenImageIO's text renderer.
  fonts-dejavu-core
  # Command-line parsing and the viewer's HTTP server (header-only).
  libcli11-dev libcpp-httplib-dev
  # The viewer's browser test: Debian's Chromium, driven by playwright-core from npm.
  chromium nodejs
  # Rendering over MPI (tetrender-mpi) and its tests.
  libopenmpi-dev openmpi-bin
)
# Debian's nodejs 18 comes without npm (package npm); a Node.js from elsewhere that brings
# its own npm conflicts with Debian's npm package, so npm is asked for only when absent.
command -v npm >/dev/null 2>&1 || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  export DEBIAN_FRONTEND=noninteractive
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# The viewer's browser test (tests/browser/): playwright-core from npm, the version pinned
# by the committed package-lock.json, into tests/browser/node_modules (git-ignored). It
# drives Debian's Chromium: no browser is downloaded. Skipped when already installed.
browser_dir="$(cd "$(dirname "$0")/.." && pwd)/tests/browser"
if [ -f "$browser_dir/node_modules/playwright-core/package.json" ] &&
  [ "$browser_dir/node_modules/.package-lock.json" -nt "$browser_dir/package-lock.json" ]; then
  echo "install-deps: npm packages of tests/browser already installed"
else
  (cd "$browser_dir" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
fi
