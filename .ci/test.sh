#!/usr/bin/env bash
# The test command: dependencies, Release build, then every ctest test except
# the long fuzzing runs (label fuzz-long; run those with ctest -L fuzz-long).
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" -LE fuzz-long
