#!/usr/bin/env bash
# The unit and integration tests (ctest -LE slow, as ./test.sh) built with AddressSanitizer +
# UndefinedBehaviorSanitizer in build-asan/ (scripts/configure_asan.sh; clang by default, the
# folder the fuzzers use too): any memory error, leak or undefined behaviour fails the test
# that hit it. docs/testing.md.
#   scripts/sanitize.sh [ctest options…]      e.g. scripts/sanitize.sh -R test_services
# Tests labelled no-asan are left out (they say why in their CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${CAPSIM_JOBS:-$(nproc)}"
dir="${CAPSIM_ASAN_DIR:-build-asan}"
scripts/configure_asan.sh
cmake --build "$dir" -j "$jobs"
symbolizer=/usr/lib/llvm-14/bin/llvm-symbolizer
[ -x "$symbolizer" ] && export ASAN_SYMBOLIZER_PATH="$symbolizer"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$dir"
if [ $# -gt 0 ]; then
  exec ctest --output-on-failure "$@"
fi
exec ctest --output-on-failure -LE 'slow|no-asan' -j2
