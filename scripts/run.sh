#!/usr/bin/env bash
# README command 1: set up, build, and run the main job on the built-in default scene (paper-1).
# Results go to out/ (override with FRUITCOVER_OUT=DIR).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh" "$here/build"
out="${FRUITCOVER_OUT:-$here/out}"
exe="$here/build/cli/fruitcover"

# Main job: one 120 s trial of the combined planner (3D Move to See + global planner) on the
# built-in scenario paper-1, the README's default; under a minute of wall time on 2 cores.
"$exe" run --out "$out/paper-1"
echo "fruitcover: metrics.csv, summary.json, trajectory.csv, timing.csv, map.ot, map.ply and overview.png are in $out/paper-1"
