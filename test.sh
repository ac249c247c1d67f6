#!/usr/bin/env bash
# Quick start, step 2: install what is missing, build everything (tests and benchmarks too), run
# the test suite (CI subset: every test except those labelled "slow"). Extra arguments go to
# ctest, e.g. ./test.sh -L unit.
set -euo pipefail
cd "$(dirname "$0")"
scripts/setup.sh --test
scripts/build.sh
cd build
if [ $# -gt 0 ]; then
  exec ctest --output-on-failure "$@"
fi
exec ctest --output-on-failure -LE slow -j2
