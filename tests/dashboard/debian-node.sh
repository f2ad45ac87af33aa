#!/usr/bin/env bash
# Runs `node ARGS...` on Debian 12's own Node.js 18 (the nodejs package scripts/setup.sh installs
# on a fresh machine), even on a machine whose node is another one (NodeSource's Node.js 20, say):
#
#   debian-node.sh ARGS...      node ARGS... on Debian's Node.js
#   debian-node.sh --is-system  exit 0 when the machine's node is Debian's nodejs package
#
# When the machine's node is Debian's, it is run. Otherwise Debian's packages (nodejs,
# libnode108 and the Node.js modules libnode108 loads from /usr/share/nodejs) must have been
# unpacked into $SPRINGTUNE_DEBIAN_NODE_DIR/root by `scripts/setup.sh test`; that node runs with
# its libnode.so.108 on LD_LIBRARY_PATH and, in a private mount namespace (root), with the
# unpacked /usr/share/nodejs laid over the machine's /usr/share (libnode108 has those paths
# built in). It never falls back on another node: when Debian's cannot run, it fails saying why.
set -euo pipefail

fail() {
  echo "debian-node.sh: $*" >&2
  exit 1
}

is_system() {
  local node
  node="$(command -v node)" || return 1
  node="$(readlink -f "$node")"
  [ "$(dpkg-query -S "$node" 2>/dev/null | cut -d: -f1)" = nodejs ] || return 1
  dpkg-query -W -f='${Maintainer}' nodejs 2>/dev/null | grep -q "Debian Javascript Maintainers"
}

if [ "${1:-}" = --is-system ]; then
  is_system
  exit
fi

if [ "${1:-}" != --inside ]; then
  if is_system; then
    echo "debian-node.sh: the machine's node is Debian's nodejs" \
      "$(dpkg-query -W -f='${Version}' nodejs)" >&2
    exec node "$@"
  fi
  dir="${SPRINGTUNE_DEBIAN_NODE_DIR:-}"
  [ -n "$dir" ] || fail "SPRINGTUNE_DEBIAN_NODE_DIR is not set (the build's debian-node folder)"
  { [ -x "$dir/root/usr/bin/node" ] && [ -f "$dir/version" ]; } ||
    fail "Debian's Node.js is not unpacked in $dir/root and the machine's node is not" \
      "Debian's: run \`bash scripts/setup.sh test\` (it runs apt-get download nodejs libnode108" \
      "... and dpkg -x into $dir)"
  unshare --mount --propagation private true 2>/dev/null ||
    fail "cannot make a private mount namespace (unshare --mount; needs root) to show" \
      "Debian's /usr/share/nodejs from $dir/root to its node"
  exec unshare --mount --propagation private -- "$0" --inside "$dir" "$@"
fi

# In the private mount namespace.
shift
dir="$1"
shift
root="$dir/root"
if ! mount -t overlay overlay -o "lowerdir=$root/usr/share:/usr/share" /usr/share 2>/dev/null; then
  { [ -d /usr/share/nodejs ] && mount --bind "$root/usr/share/nodejs" /usr/share/nodejs; } ||
    fail "cannot lay $root/usr/share over /usr/share (overlay) nor bind /usr/share/nodejs"
fi
libnode="$(echo "$root"/usr/lib/*/libnode.so.108)"
[ -f "$libnode" ] || fail "no libnode.so.108 in $root/usr/lib"
LD_LIBRARY_PATH="$(dirname "$libnode")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export LD_LIBRARY_PATH
echo "debian-node.sh: Debian's nodejs $(cat "$dir/version"), unpacked in $root" >&2
exec "$root/usr/bin/node" "$@"
