#!/usr/bin/env bash
# README command 1: set up, build, and run the main job on the built-in default scene (paper-1).
# Results go to out/ (override with FRUITCOVER_OUT=DIR).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh" "$here/build"
out="${FRUITCOVER_OUT:-$here/out}"
exe="$here/build/cli/fruitcover"

# Main job (until the planner lands): describe the default scene and render its RGB-D camera and
# camera array from a view onto the two fruit plants.
"$exe" scene-info --scenario paper-1
"$exe" render --scenario paper-1 --look-at "0.0 -0.1 0.8 0.05 0.56 0.4" --array --out "$out/paper-1"
echo "fruitcover: images of the default scene are in $out/paper-1"
