#!/usr/bin/env bash
# Installs the Debian dependencies (if missing), configures a Release build in
# ./build and builds everything. Safe to run again: it only rebuilds changes.
#
# A unity build (CMAKE_UNITY_BUILD; CPATCH_UNITY_BUILD=OFF turns it off): each
# target's sources compile as one translation unit, so a test program that
# instantiates the fitter in six files instantiates it once. With Ninja, which
# schedules the few large translation units best on two cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/install-deps.sh
generator=()
if [ ! -f build/CMakeCache.txt ] && command -v ninja > /dev/null; then generator=(-G Ninja); fi
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD="${CPATCH_UNITY_BUILD:-ON}" \
  ${CPATCH_CMAKE_ARGS:-} > build-configure.log 2>&1 || {
  cat build-configure.log
  exit 1
}
rm -f build-configure.log
cmake --build build -j"$(nproc)"
