#!/usr/bin/env bash
# Installs the Debian packages cpatch needs to build, test and benchmark.
# Idempotent; run as root (or through sudo) on Debian 12.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  ninja-build  # .ci/sanitize.sh builds with Ninja
  libeigen3-dev libpcl-dev libceres-dev liburdfdom-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libpng-dev
  doxygen
  clang libclang-rt-14-dev  # .ci/sanitize.sh: libFuzzer (-fsanitize=fuzzer) and clang's ASan/UBSan runtimes
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
