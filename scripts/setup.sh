#!/usr/bin/env bash
# Installs what springtune needs from Debian 12 (only what is missing, so it is cheap to run
# again) and builds it in ./build. Run as root on a fresh Debian 12 machine.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config ca-certificates
  libeigen3-dev coinor-libipopt-dev libboost-dev nlohmann-json3-dev libspdlog-dev
  libsqlite3-dev libgtest-dev clang-tidy clang-format git python3 python3-scipy curl wrk
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

build_type="${SPRINGTUNE_BUILD_TYPE:-Release}"
cmake -S . -B build -DCMAKE_BUILD_TYPE="$build_type" -DSPRINGTUNE_WERROR=ON
cmake --build build -j "$(nproc)"
