#!/usr/bin/env bash
# Installs what springtune needs from Debian 12 (only what is missing, so it is cheap to run
# again) and builds it in ./build. Run as root on a fresh Debian 12 machine.
#
#   bash scripts/setup.sh main   what the main job needs (scripts/main.sh): the build's tools and
#                                libraries, Node.js and npm with the dashboard's runtime package
#                                (uPlot), and a build of the daemon, client, worker and drivers
#   bash scripts/setup.sh test   (the default) all that, plus what the tests need (scripts/test.sh):
#                                GoogleTest, clang-tidy, clang with libFuzzer (tests/fuzz),
#                                Chromium and playwright-core, PostgreSQL,
#                                podman, ..., Debian's own Node.js 18 for the browser tests' run
#                                on it, and a build with the tests and benchmarks
#
# Each step prints how long it took.
set -euo pipefail
cd "$(dirname "$0")/.."

profile="${1:-test}"
case "$profile" in
  main | test) ;;
  *)
    echo "usage: bash scripts/setup.sh [main|test]" >&2
    exit 2
    ;;
esac

echo "setup: the $profile profile"
# step NAME COMMAND...: runs COMMAND, then prints how long it took.
step() {
  local name="$1" start=$SECONDS
  shift
  echo "setup: $name ..."
  "$@"
  echo "setup: $name: $((SECONDS - start)) s"
}

# The main job: build the daemon, the client, the worker and the drivers; run them. (Ipopt links
# -llapack -lblas, whose libraries liblapack-dev and libblas-dev hold.)
packages=(
  build-essential cmake pkg-config ca-certificates
  libeigen3-dev coinor-libipopt-dev libboost-dev nlohmann-json3-dev libspdlog-dev
  libsqlite3-dev libpq-dev liburdfdom-dev zlib1g-dev liblapack-dev libblas-dev ccache
  python3 curl
)
if [ "$profile" = test ]; then
  packages+=(
    libgtest-dev clang-tidy clang-format git
    clang-14 libclang-rt-14-dev
    python3-scipy python3-yaml python3-venv python3-pip python3-setuptools python3-pytest
    python3-numpy python3-matplotlib python3-tqdm python3-sympy
    wrk nginx-light
    postgresql
    chromium
    podman runc debootstrap systemd
  )
fi
# Node.js and npm fetch the dashboard's npm packages: Debian's unless a Node.js is already there
# (NodeSource's bundles npm, and Debian's npm would conflict with it). Debian 12's is Node.js 18,
# which the pinned playwright-core (server/dashboard/package.json) supports.
have_node=0
if command -v node >/dev/null && command -v npm >/dev/null; then
  have_node=1
else
  packages+=(nodejs npm)
fi

# The browser tests also run on Debian's Node.js 18 (tests/dashboard/debian-node.sh). When the
# machine's node is another one, Debian's packages are fetched (not installed: they would
# conflict with it) into build/debian-node, and the libraries it links against are installed.
debian_node_dir=build/debian-node
debian_node_debs=(nodejs libnode108 node-acorn node-cjs-module-lexer node-undici node-busboy
                  node-xtend)
need_debian_node=0
if [ "$profile" = test ] && [ $have_node = 1 ] && ! bash tests/dashboard/debian-node.sh --is-system; then
  need_debian_node=1
  packages+=(libbrotli1 libc-ares2 libicu72 libnghttp2-14 libuv1)
fi

installed="$(dpkg-query -W -f='${Package} ${Status}\n' "${packages[@]}" 2>/dev/null || true)"
missing=()
for p in "${packages[@]}"; do
  grep -qx "$p install ok installed" <<<"$installed" || missing+=("$p")
done
apt_install() {
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
}
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: missing Debian packages: ${missing[*]}"
  step "apt-get install (${#missing[@]} packages)" apt_install
else
  echo "setup: all ${#packages[@]} Debian packages of the $profile profile are installed"
fi

# Debian's Node.js 18 for the browser tests: the Debian version (not NodeSource's), downloaded by
# apt-get and unpacked with dpkg -x, again only when that version changes.
fetch_debian_node() {
  local version
  # Unchanged since apt's package lists were last updated: nothing to look up.
  if [ -x "$debian_node_dir/root/usr/bin/node" ] && [ -f "$debian_node_dir/version" ] &&
    [ -z "$(find /var/lib/apt/lists -maxdepth 1 -name '*Packages*' -newer "$debian_node_dir/version" -print -quit)" ]; then
    echo "setup: Debian's nodejs $(cat "$debian_node_dir/version") is in $debian_node_dir"
    return 0
  fi
  version="$(apt-cache madison nodejs | awk -F' *[|] *' '$3 !~ /nodesource/ { print $2; exit }')"
  if [ -z "$version" ]; then
    apt-get update -q
    version="$(apt-cache madison nodejs | awk -F' *[|] *' '$3 !~ /nodesource/ { print $2; exit }')"
  fi
  [ -n "$version" ] || { echo "setup: apt knows no Debian nodejs package" >&2; return 1; }
  if [ "$(cat "$debian_node_dir/version" 2>/dev/null)" = "$version" ]; then
    echo "setup: Debian's nodejs $version is in $debian_node_dir"
    touch "$debian_node_dir/version"
    return 0
  fi
  rm -rf "$debian_node_dir"
  mkdir -p "$debian_node_dir/debs" "$debian_node_dir/root"
  chmod 777 "$debian_node_dir/debs"  # apt-get download runs as _apt where it can
  local list=()
  for p in "${debian_node_debs[@]}"; do
    case "$p" in
      nodejs | libnode108) list+=("$p=$version") ;;
      *) list+=("$p") ;;
    esac
  done
  (cd "$debian_node_dir/debs" && apt-get download -q "${list[@]}")
  for deb in "$debian_node_dir"/debs/*.deb; do dpkg -x "$deb" "$debian_node_dir/root"; done
  echo "$version" > "$debian_node_dir/version"
}
if [ $need_debian_node = 1 ]; then
  step "fetch Debian's Node.js into $debian_node_dir" fetch_debian_node
fi

# The dashboard's npm packages (server/dashboard/package-lock.json): the main job needs uPlot
# only (npm ci --omit=dev), the tests also playwright-core. Installed again only when the lock
# file changed, or when the tests need the devDependencies a main install left out.
dashboard=server/dashboard
lock_hash="$(sha256sum "$dashboard/package-lock.json" | cut -d' ' -f1)"
marker="$dashboard/node_modules/.springtune-lock"
npm_installed="$(cat "$marker" 2>/dev/null || true)"
npm_ci() {
  if [ "$profile" = main ]; then
    (cd "$dashboard" && npm ci --omit=dev --no-audit --no-fund)
    echo "$lock_hash main" > "$marker"
  else
    (cd "$dashboard" && npm ci --no-audit --no-fund)
    echo "$lock_hash test" > "$marker"
  fi
}
if [ "$npm_installed" = "$lock_hash test" ] || { [ "$profile" = main ] && [ "$npm_installed" = "$lock_hash main" ]; }; then
  echo "setup: the npm packages of $dashboard are installed"
else
  step "npm ci in $dashboard ($profile)" npm_ci
fi

# One build folder for both: the tests configure it with the tests and benchmarks; the main job
# configures a new one without them and otherwise keeps what it finds.
build_type="${SPRINGTUNE_BUILD_TYPE:-Release}"
options=(-DCMAKE_BUILD_TYPE="$build_type" -DSPRINGTUNE_WERROR=ON)
if [ "$profile" = test ]; then
  options+=(-DSPRINGTUNE_BUILD_TESTS=ON -DSPRINGTUNE_BUILD_BENCH=ON)
elif [ ! -f build/CMakeCache.txt ]; then
  options+=(-DSPRINGTUNE_BUILD_TESTS=OFF -DSPRINGTUNE_BUILD_BENCH=OFF)
fi
# ccache keeps the compiler's output: a second build of the same sources, in this folder or in
# another clone (CCACHE_BASEDIR makes its paths relative), only links. A launcher given in the
# environment (CMAKE_CXX_COMPILER_LAUNCHER, which CMake reads itself) is kept.
if [ -z "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] && command -v ccache >/dev/null; then
  options+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
export CCACHE_BASEDIR="$PWD"
step "configure build/" cmake -S . -B build "${options[@]}"
step "build ($(nproc) jobs)" cmake --build build -j "$(nproc)"
echo "setup: the $profile profile is set up and built ($SECONDS s in all)"
