#!/usr/bin/env bash
# Makes the Debian 12 base image the Containerfile builds on, without a registry:
# `debootstrap --variant=minbase bookworm` from this machine's own Debian mirror, then
# `podman import`. The image is tagged by a hash of everything that goes into it (this script,
# the suite, the mirrors, the architecture), so an unchanged base is made once and reused.
#
#   deploy/base-image.sh [--force]        prints the image's name (localhost/springtune-base:...)
#
# The mirror is read from /etc/apt/sources.list.d/*.sources and /etc/apt/sources.list (the
# first `deb` source of the suite with component main); SPRINGTUNE_DEBIAN_MIRROR and
# SPRINGTUNE_DEBIAN_SECURITY_MIRROR override it. PODMAN may name a podman command with its
# global flags (the tests pass one with --runtime runc and overlay storage). Needs root,
# debootstrap and podman. Everything but the image name goes to standard error.
set -euo pipefail

suite=bookworm
force=0
[ "${1:-}" = "--force" ] && force=1
read -r -a podman <<< "${PODMAN:-podman}"
say() { echo "base-image: $*" >&2; }
die() { say "$*"; exit 1; }

for tool in debootstrap "${podman[0]}"; do
  command -v "$tool" >/dev/null || die "$tool is missing: apt-get install debootstrap podman runc"
done
[ "$(id -u)" = 0 ] || die "debootstrap needs root"

# Every `deb` URI of the apt sources serving SUITE main, first match first.
apt_uris() {
  local want="$1"
  {
    for f in /etc/apt/sources.list.d/*.sources; do
      [ -e "$f" ] || continue
      # deb822: paragraphs of Key: value; print URIs of paragraphs whose Suites has WANT.
      awk -v want="$want" '
        function flush() {
          if (types ~ /(^| )deb( |$)/ && (" " suites " ") ~ (" " want " ") && comps ~ /(^| )main( |$)/)
            print uris
          types = ""; uris = ""; suites = ""; comps = ""
        }
        /^[ \t]*#/ { next }
        /^[ \t]*$/ { flush(); next }
        { key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^ +/, "")
          if (key == "types") types = $0; else if (key == "uris") uris = $0
          else if (key == "suites") suites = $0; else if (key == "components") comps = $0 }
        END { flush() }' "$f"
    done
    for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
      [ -e "$f" ] || continue
      # one-line form: deb [opts] URI SUITE COMPONENTS...
      sed -e 's/#.*//' -e 's/\[[^]]*\]//' "$f" |
        awk -v want="$want" '$1 == "deb" && $3 == want { for (i = 4; i <= NF; i++) if ($i == "main") { print $2; break } }'
    done
  } | awk '{ print $1 }' | sed 's:/*$::'
}

mirror="${SPRINGTUNE_DEBIAN_MIRROR:-$(apt_uris "$suite" | head -n1)}"
security="${SPRINGTUNE_DEBIAN_SECURITY_MIRROR:-$(apt_uris "$suite-security" | head -n1)}"
[ -n "$mirror" ] || die "no Debian mirror for $suite main in /etc/apt (set SPRINGTUNE_DEBIAN_MIRROR)"
arch="$(dpkg --print-architecture)"

# The apt sources of the image: the suite, its updates, and security when the host has it.
sources="deb $mirror $suite main
deb $mirror $suite-updates main"
[ -n "$security" ] && sources+="
deb $security $suite-security main"

inputs="$(cat "$0"; echo "$suite $arch"; echo "$sources")"
hash="$(printf '%s' "$inputs" | sha256sum | cut -c1-16)"
image="localhost/springtune-base:$suite-$hash"

if [ "$force" = 0 ] && "${podman[@]}" image exists "$image"; then
  say "$image exists (same inputs): reused"
  echo "$image"
  exit 0
fi

work="$(mktemp -d "${TMPDIR:-/var/tmp}/springtune-base.XXXXXX")"
trap 'rm -rf "$work"' EXIT
root="$work/rootfs"
say "debootstrap --variant=minbase $suite from $mirror ($arch)"
start=$SECONDS
debootstrap --variant=minbase --arch="$arch" "$suite" "$root" "$mirror" > "$work/debootstrap.log" 2>&1 || {
  tail -n 30 "$work/debootstrap.log" >&2
  die "debootstrap failed (log above)"
}
say "debootstrap took $((SECONDS - start)) s"

printf '%s\n' "$sources" > "$root/etc/apt/sources.list"
# As Debian's own container images: no recommends, no docs or man pages, no apt caches.
cat > "$root/etc/apt/apt.conf.d/90springtune" <<'CONF'
APT::Install-Recommends "false";
APT::Install-Suggests "false";
Acquire::Languages "none";
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/*.bin || true"; };
CONF
# An image build has nothing to lose to a crash mid-install: no fsync for every file unpacked.
echo force-unsafe-io > "$root/etc/dpkg/dpkg.cfg.d/90springtune-unsafe-io"
cat > "$root/etc/dpkg/dpkg.cfg.d/90springtune-nodoc" <<'CONF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
CONF
rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/lib/apt/lists/* "$root"/usr/share/doc/*/changelog* \
  "$root"/usr/share/man/* "$root"/var/log/*.log
: > "$root/etc/resolv.conf"
: > "$root/etc/hostname"

start=$SECONDS
tar --numeric-owner --xattrs -C "$root" -c . |
  "${podman[@]}" import \
    --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change 'ENV LANG=C.UTF-8' \
    --change 'CMD ["/bin/bash"]' \
    --message "debootstrap --variant=minbase $suite $mirror" - "$image" >/dev/null
say "podman import took $((SECONDS - start)) s: $image"
echo "$image"
