#!/usr/bin/env bash
# A minimal Debian 12 root file system as a tarball, made once with
# debootstrap from the mirror of this machine's own apt sources (so that
# nothing here names a host) and cached. Prints the tarball's path.
# Used by the package and container checks (tests/package_install_chroot.sh,
# tests/container_check.sh). Needs root and debootstrap.
# Cache folder: $CHUTE_CHROOT_CACHE (default /var/cache/chute-flow).
set -euo pipefail
fail() { echo "debian12-rootfs: $*" >&2; exit 1; }
cache=${CHUTE_CHROOT_CACHE:-/var/cache/chute-flow}
tarball="$cache/bookworm-minbase.tar"
if [[ ! -f "$tarball" ]]; then
  [[ $(id -u) -eq 0 ]] || fail "needs root (debootstrap)"
  command -v debootstrap > /dev/null || fail "debootstrap is not installed (apt-get install debootstrap)"
  mirror=$(awk '/^URIs:/ && !/security/ {print $2; exit}' /etc/apt/sources.list.d/*.sources 2> /dev/null || true)
  [[ -n "$mirror" ]] || mirror=$(awk '/^deb / && !/security/ {print $2; exit}' /etc/apt/sources.list 2> /dev/null || true)
  [[ -n "$mirror" ]] || fail "no Debian mirror in this machine's apt sources"
  mkdir -p "$cache"
  root=$(mktemp -d /var/tmp/chute-rootfs.XXXXXX)
  trap 'rm -rf "$root"' EXIT
  echo "debootstrap bookworm from $mirror (once; cached in $tarball)" >&2
  debootstrap --variant=minbase bookworm "$root" "$mirror" > "$root.log" 2>&1 \
    || { tail -20 "$root.log" >&2; fail "debootstrap failed"; }
  rm -f "$root.log"
  tar -cf "$tarball.part" -C "$root" . && mv "$tarball.part" "$tarball"
fi
echo "$tarball"
