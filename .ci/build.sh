#!/usr/bin/env bash
# Installs the Debian dependencies (if missing), configures a Release build in
# ./build and builds everything. Safe to run again: it only rebuilds changes.
#
# With Ninja when it is there: it schedules the few large translation units
# best on two cores. CPATCH_UNITY_BUILD=ON makes it a unity build (each
# target's sources as one translation unit), which compiles faster. It is
# off by default: in a Release unity build, one test
# (BatchLocalization.GivenCovariancesMatchTheSensorModel) finds the fit from
# given covariances and the fit from the sensor model differing in their
# last bits, which the per-file build and the sanitizer's unity build do
# not show. Not yet understood.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/install-deps.sh
generator=()
if [ ! -f build/CMakeCache.txt ] && command -v ninja > /dev/null; then generator=(-G Ninja); fi
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD="${CPATCH_UNITY_BUILD:-OFF}" \
  ${CPATCH_CMAKE_ARGS:-} > build-configure.log 2>&1 || {
  cat build-configure.log
  exit 1
}
rm -f build-configure.log
cmake --build build -j"$(nproc)"
