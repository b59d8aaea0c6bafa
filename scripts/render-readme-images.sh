#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Renders every picture of the README from its committed scene file: docs/scenes/NAME.json
# becomes docs/NAME.png. Run from anywhere after a build (build/apps/tetrender).
#   scripts/render-readme-images.sh [NAME ...]     (default: every scene)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/apps/tetrender
[ -x "$bin" ] || { echo "render-readme-images: build first ($bin is missing)" >&2; exit 1; }
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in docs/scenes/*.json; do names+=("$(basename "$f" .json)"); done
fi
for name in "${names[@]}"; do
  scene="docs/scenes/$name.json"
  [ -f "$scene" ] || { echo "render-readme-images: no scene file $scene" >&2; exit 1; }
  "$bin" render --scene "$scene" --out "docs/$name.png" --quiet
  echo "docs/$name.png from $scene"
done
