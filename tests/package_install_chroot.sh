#!/usr/bin/env bash
# The .debs on a clean Debian 12: a minimal Debian 12 made with debootstrap
# (from the mirror this machine's own apt uses); the service's package
# installed in it with apt-get (which fetches its dependencies from that
# mirror), and shown to pull no Python; then, in the chroot: every
# program's --version, chuted started from the packaged config, a run
# started, listed and stopped with chutectl. Then the Python package
# installed beside it, and imported by Debian's python3 with no PYTHONPATH.
#
# Needs root, debootstrap and the network path to the Debian archive;
# minutes, so it is not in the default suite: ctest -L package-install.
# The pristine chroot comes from deploy/debian12-rootfs.sh (made once with
# debootstrap and cached), so that a second run skips debootstrap.
# Arguments: build dir.
set -euo pipefail
build=$(cd "$1" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || fail "needs root (debootstrap, chroot, mount)"

pristine=$("$(dirname "$0")/../deploy/debian12-rootfs.sh") || fail "no Debian 12 root file system"
tmp=$(mktemp -d /var/tmp/chute-chroot.XXXXXX)
root="$tmp/root"
cleanup() {
  [[ -n "${chuted_pid:-}" ]] && kill "$chuted_pid" 2> /dev/null
  for m in dev/pts dev proc; do mountpoint -q "$root/$m" 2> /dev/null && umount -l "$root/$m"; done
  rm -rf "$tmp"
}
trap cleanup EXIT

mkdir -p "$root"
tar -xf "$pristine" -C "$root"

cpack --config "$build/CPackConfig.cmake" -B "$tmp/pkg" > "$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log"; fail "cpack"; }
deb=$(basename "$(ls "$tmp"/pkg/chute-flow_*_amd64.deb)")
python_deb=$(basename "$(ls "$tmp"/pkg/python3-chute-flow_*_all.deb)")
cp "$tmp/pkg/$deb" "$tmp/pkg/$python_deb" "$root/tmp/"

mount -t proc proc "$root/proc"
mount --bind /dev "$root/dev"
mount --bind /dev/pts "$root/dev/pts"
cp /etc/resolv.conf "$root/etc/resolv.conf" 2> /dev/null || true
# No service starts inside a chroot (there is no systemd running there).
printf '#!/bin/sh\nexit 101\n' > "$root/usr/sbin/policy-rc.d"
chmod +x "$root/usr/sbin/policy-rc.d"
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 "$@"; }

echo "apt-get install ./$deb in a clean Debian 12"
in_root apt-get update -q > "$tmp/apt.log" 2>&1 || { tail -20 "$tmp/apt.log"; fail "apt-get update"; }
chroot_mb() { du -sm --exclude=proc --exclude=dev "$root" | cut -f1; }
bare=$(chroot_mb)
start=$(date +%s)
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "/tmp/$deb" \
  >> "$tmp/apt.log" 2>&1 || { tail -30 "$tmp/apt.log"; fail "apt-get install of the .deb"; }
installed=$(($(date +%s) - start))
size=$(chroot_mb)
for python_package in python3 python3-numpy python3-scipy python3-matplotlib; do
  ! in_root dpkg -s "$python_package" > /dev/null 2>&1 || fail "the service's package pulled $python_package"
done

for program in chuted chutectl chute-run; do
  in_root "$program" --version > /dev/null || fail "$program --version in the chroot"
done
[[ -f "$root/etc/chute/chuted.conf" ]] || fail "no /etc/chute/chuted.conf"
[[ -f "$root/lib/systemd/system/chuted.service" ]] || fail "no chuted.service"

# The chroot shares this machine's loopback: ports of its own.
port=$((20000 + (RANDOM % 6000) * 2))  # below the ephemeral range (32768-), where "any free port" binds land
mkdir -p "$root/var/lib/chute"
sed -e "s|127.0.0.1:5555|127.0.0.1:$port|; s|127.0.0.1:5556|127.0.0.1:$((port + 1))|" \
  "$root/etc/chute/chuted.conf" > "$root/tmp/chuted.conf"
# chroot and env exec, so that $! is chuted itself and gets the SIGTERM.
chroot "$root" /usr/bin/env -i PATH=/usr/bin:/bin LANG=C.UTF-8 chuted --config /tmp/chuted.conf 2> "$tmp/chuted.log" &
chuted_pid=$!
ctl() { in_root chutectl --commands "tcp://127.0.0.1:$port" --stream "tcp://127.0.0.1:$((port + 1))" "$@"; }
for _ in $(seq 50); do
  ctl --timeout 1 --quiet list > /dev/null 2>&1 && break
  sleep 0.2
done
ctl --timeout 2 list > /dev/null || { cat "$tmp/chuted.log"; fail "the installed chuted does not answer"; }
echo '{"pile_count": 200, "length_x": 6, "length_y": 6}' > "$root/tmp/small.json"
run=$(ctl start --scene /tmp/small.json) || { cat "$tmp/chuted.log"; fail "chutectl start"; }
ctl list | grep -q "$run" || fail "the run $run is not listed"
ctl stop "$run" > /dev/null || fail "chutectl stop $run"
kill -TERM "$chuted_pid"
wait "$chuted_pid" || fail "chuted did not exit cleanly on SIGTERM: $(cat "$tmp/chuted.log")"
chuted_pid=

echo "apt-get install ./$python_deb beside it"
start=$(date +%s)
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "/tmp/$python_deb" \
  >> "$tmp/apt.log" 2>&1 || { tail -30 "$tmp/apt.log"; fail "apt-get install of the Python .deb"; }
python_installed=$(($(date +%s) - start))
python_size=$(chroot_mb)
in_root python3 -c "import chute.client, chute.recording, chute.plot, chute.analysis.measures, chute.v1.commands_pb2" \
  || fail "the Python package does not import in the chroot"
echo "installed on a clean Debian 12 (a bare chroot of ${bare} MB):" \
  "$deb with apt-get in ${installed} s, +$((size - bare)) MB and no Python;" \
  "chuted, chutectl and chute-run run; a run started, listed and stopped;" \
  "$python_deb in ${python_installed} s, +$((python_size - size)) MB; the Python package imports with no PYTHONPATH"
