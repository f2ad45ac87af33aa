#!/usr/bin/env bash
# Installs what springtune needs from Debian 12 (only what is missing, so it is cheap to run
# again) and builds it in ./build. Run as root on a fresh Debian 12 machine.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config ca-certificates
  libeigen3-dev coinor-libipopt-dev libboost-dev nlohmann-json3-dev libspdlog-dev
  libsqlite3-dev libgtest-dev clang-tidy clang-format git python3 python3-scipy curl wrk
  postgresql libpq-dev
  chromium
  podman runc debootstrap systemd python3-yaml
)
# Node.js and npm build the dashboard's assets; Debian's packages unless a Node.js is already
# there (NodeSource's bundles npm, and Debian's npm would conflict with it).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi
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

# The dashboard's npm packages (server/dashboard/package-lock.json: uPlot, and playwright-core
# for the browser tests), installed again only when the lock file changed.
dashboard=server/dashboard
lock_hash="$(sha256sum "$dashboard/package-lock.json" | cut -d' ' -f1)"
if [ "$(cat "$dashboard/node_modules/.springtune-lock" 2>/dev/null)" != "$lock_hash" ]; then
  echo "setup: npm ci in $dashboard"
  (cd "$dashboard" && npm ci --no-audit --no-fund)
  echo "$lock_hash" > "$dashboard/node_modules/.springtune-lock"
fi

build_type="${SPRINGTUNE_BUILD_TYPE:-Release}"
cmake -S . -B build -DCMAKE_BUILD_TYPE="$build_type" -DSPRINGTUNE_WERROR=ON
cmake --build build -j "$(nproc)"
