#!/usr/bin/env bash
# Installs the Debian dependencies (if missing), configures a Release build in
# ./build and builds everything. Safe to run again: it only rebuilds changes.
#
# With Ninja when it is there: it schedules the few large translation units
# best on two cores. A unity build (each target's sources as one
# translation unit), which compiles faster; CPATCH_UNITY_BUILD=OFF builds
# file by file. (Stop 18 turned it off because one test,
# BatchLocalization.GivenCovariancesMatchTheSensorModel, saw the fit from
# given covariances and the fit from the sensor model differ in their last
# bits in the unity build, most likely because two inlined copies of the
# sensor model's covariance product rounded differently. Since its entries
# are written out one scalar expression each (025bdd3, which also changed
# how gathering calls the model), the test passes in both builds.)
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
