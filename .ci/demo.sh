#!/usr/bin/env bash
# The main job: dependencies, Release build, then the demo on the built-in
# scene (or on the PCD file given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/build.sh > /dev/null
exec ./build/cpatch demo "$@"
