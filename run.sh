#!/usr/bin/env bash
# Quick start, step 1: install what is missing, build the three executables (not the tests or
# benchmarks: ./test.sh builds those), run a scene (default: scenes/default.toml).
#   ./run.sh [SCENE.toml] [capsim run options…]     e.g. ./run.sh scenes/default.toml --set flow.capillary=0.3
set -euo pipefail
cd "$(dirname "$0")"
scripts/setup.sh
scripts/build.sh capsim capsim-fluid capsim-shell
scene="${1:-scenes/default.toml}"
[ $# -gt 0 ] && shift
name="$(basename "$scene" .toml)"
# --force: a rerun replaces its own run folder (only the files capsim listed in runs/NAME/.capsim-run)
rc=0
build/bin/capsim run "$scene" --out "runs/$name" --force "$@" || rc=$?
# the figures of the run (capsim plot: PNG + the CSV each draws, docs/sweeps.md)
if [ -f "runs/$name/timeseries.csv" ] && build/bin/capsim plot "runs/$name" >/dev/null; then
  echo "plots: runs/$name/plots/ ($(cd "runs/$name/plots" && ls -- *.png | tr '\n' ' ' | sed 's/ $//'))"
fi
exit "$rc"
