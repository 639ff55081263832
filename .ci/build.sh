#!/usr/bin/env bash
# Installs the Debian dependencies (if missing), configures a Release build in
# ./build and builds everything. Safe to run again: it only rebuilds changes.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${CPATCH_CMAKE_ARGS:-} > build-configure.log 2>&1 || {
  cat build-configure.log
  exit 1
}
rm -f build-configure.log
cmake --build build -j"$(nproc)"
