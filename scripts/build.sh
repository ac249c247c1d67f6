#!/usr/bin/env bash
# Configure (Release) and build capsim into build/. Idempotent; incremental after the first run.
#   scripts/build.sh                 everything (executables, tests, benchmarks): ./test.sh
#   scripts/build.sh TARGET...       only those CMake targets and what they need: ./run.sh
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${CAPSIM_JOBS:-$(nproc)}"
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
fi
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j "$jobs" "${targets[@]}"
