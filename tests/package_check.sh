#!/usr/bin/env bash
# The Debian package and the service unit: cpack makes the .deb; it holds
# the programs, the Python package with its compiled schema, the config and
# the unit; the programs run from the unpacked package (chuted starts from
# the packaged config and answers chutectl); systemd-analyze verifies the
# unit against this machine's systemd units, with no warning.
# Installing the .deb with apt on a clean Debian 12 is
# package_install_chroot.sh (ctest -L package-install). Arguments: build dir.
set -euo pipefail
build=$(cd "$1" && pwd)
tmp=$(mktemp -d)
trap 'kill "${chuted_pid:-}" 2>/dev/null || true; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

cpack --config "$build/CPackConfig.cmake" -B "$tmp/pkg" > "$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log"; fail "cpack"; }
deb=$(ls "$tmp"/pkg/*.deb)
dpkg-deb -c "$deb" | awk '{print $NF}' > "$tmp/contents"
for path in ./usr/bin/chuted ./usr/bin/chutectl ./usr/bin/chute-run ./etc/chute/chuted.conf \
            ./lib/systemd/system/chuted.service ./usr/share/chute/python/chute/client.py \
            ./usr/share/chute/python/chute/v1/commands_pb2.py ./usr/share/chute/examples/protocols/quick.protocol; do
  grep -qx "$path" "$tmp/contents" || fail "the package lacks $path"
done
dpkg-deb -f "$deb" Depends | grep -q "python3-zmq" || fail "the package does not depend on python3-zmq"
dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles | grep -qx /etc/chute/chuted.conf || fail "chuted.conf is not a conffile"

root="$tmp/root"
dpkg -x "$deb" "$root"
"$root/usr/bin/chuted" --version | grep -q "^chuted " || fail "chuted --version"
port=$((20000 + (RANDOM % 6000) * 2))  # below the ephemeral range (32768-), where "any free port" binds land
sed -e "s|127.0.0.1:5555|127.0.0.1:$port|; s|127.0.0.1:5556|127.0.0.1:$((port + 1))|; s|/var/lib/chute/runs|$tmp/runs|" \
  "$root/etc/chute/chuted.conf" > "$tmp/chuted.conf"
"$root/usr/bin/chuted" --config "$tmp/chuted.conf" 2> "$tmp/chuted.log" &
chuted_pid=$!
for _ in $(seq 50); do
  "$root/usr/bin/chutectl" --commands "tcp://127.0.0.1:$port" --timeout 1 --quiet list > /dev/null 2>&1 && break
  sleep 0.2
done
"$root/usr/bin/chutectl" --commands "tcp://127.0.0.1:$port" --timeout 2 list > /dev/null \
  || { cat "$tmp/chuted.log"; fail "chuted from the package does not answer"; }
kill -TERM "$chuted_pid"; wait "$chuted_pid"; chuted_pid=

units="$tmp/units"
mkdir -p "$units/usr/lib/systemd" "$units/usr/bin"
cp -a /lib/systemd/system "$units/usr/lib/systemd/"
cp "$root/lib/systemd/system/chuted.service" "$units/usr/lib/systemd/system/"
cp "$root/usr/bin/chuted" "$units/usr/bin/"
systemd-analyze verify --root="$units" chuted.service > "$tmp/verify" 2>&1 || { cat "$tmp/verify"; fail "systemd-analyze verify"; }
[[ ! -s "$tmp/verify" ]] || { cat "$tmp/verify"; fail "systemd-analyze verify warned"; }
echo "package: $(basename "$deb") holds what it should, runs unpacked, and its unit verifies"
