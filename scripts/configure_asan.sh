#!/usr/bin/env bash
# Configure the instrumented build folder shared by scripts/fuzz.sh and scripts/sanitize.sh
# (default build-asan/, or $CAPSIM_ASAN_DIR) unless it is configured already: RelWithDebInfo,
# AddressSanitizer + UBSan on every target, no benchmarks. With clang (the default) also
# CAPSIM_FUZZ: libFuzzer targets and coverage instrumentation, so both scripts compile the
# libraries once; CXX=g++ gives a sanitizer-only GCC build (no fuzzers). docs/testing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${CAPSIM_ASAN_DIR:-build-asan}"
[ -f "$dir/CMakeCache.txt" ] && exit 0
cxx="${CXX:-$(command -v clang++ || echo g++)}"
opts=(-DCAPSIM_SANITIZE=ON)
case "$("$cxx" --version | head -n 1)" in
  *clang*) opts+=(-DCAPSIM_FUZZ=ON) ;;
esac
if command -v ccache >/dev/null; then opts+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" -DCAPSIM_BUILD_BENCH=OFF "${opts[@]}"
