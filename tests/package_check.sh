#!/usr/bin/env bash
# The Debian packages and the service unit: cpack makes two .debs. The
# service's, chute-flow, holds the programs, the examples, the config (a
# conffile) and the unit, and neither holds nor needs anything of Python;
# python3-chute-flow holds the Python package with its compiled schema
# where Debian's python3 finds it, and depends on Debian's science stack.
# The programs run from the unpacked package (chuted starts from the
# packaged config and answers chutectl); systemd-analyze verifies the unit
# against this machine's systemd units, with no warning.
# Installing the .debs with apt on a clean Debian 12 is
# package_install_chroot.sh (ctest -L package-install). Arguments: build dir.
set -euo pipefail
build=$(cd "$1" && pwd)
tmp=$(mktemp -d)
trap 'kill "${chuted_pid:-}" 2>/dev/null || true; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

cpack --config "$build/CPackConfig.cmake" -B "$tmp/pkg" > "$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log"; fail "cpack"; }
debs=("$tmp"/pkg/*.deb)
[[ ${#debs[@]} -eq 2 ]] || fail "cpack made ${#debs[@]} package(s), not 2: ${debs[*]##*/}"
deb=$(ls "$tmp"/pkg/chute-flow_*_amd64.deb) || fail "no chute-flow_*_amd64.deb"
python_deb=$(ls "$tmp"/pkg/python3-chute-flow_*_all.deb) || fail "no python3-chute-flow_*_all.deb"
dpkg-deb -c "$deb" | awk '{print $NF}' > "$tmp/contents"
for path in ./usr/bin/chuted ./usr/bin/chutectl ./usr/bin/chute-run ./etc/chute/chuted.conf \
            ./lib/systemd/system/chuted.service ./usr/share/chute/examples/protocols/quick.protocol; do
  grep -qx "$path" "$tmp/contents" || fail "the service package lacks $path"
done
! grep -q '\.py$' "$tmp/contents" || fail "the service package holds Python files: $(grep '\.py$' "$tmp/contents" | head -3)"
depends=$(dpkg-deb -f "$deb" Depends)
[[ $depends != *python3* ]] || fail "the service package depends on Python: $depends"
[[ $depends == *libzmq5* ]] || fail "the service package does not depend on libzmq5 (shlibdeps): $depends"
dpkg-deb -f "$deb" Suggests | grep -q "python3-chute-flow" || fail "the service package does not suggest python3-chute-flow"
dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles | grep -qx /etc/chute/chuted.conf || fail "chuted.conf is not a conffile"

dpkg-deb -c "$python_deb" | awk '{print $NF}' > "$tmp/python-contents"
for path in ./usr/lib/python3/dist-packages/chute/client.py ./usr/lib/python3/dist-packages/chute/plot.py \
            ./usr/lib/python3/dist-packages/chute/analysis/measures.py \
            ./usr/lib/python3/dist-packages/chute/v1/commands_pb2.py; do
  grep -qx "$path" "$tmp/python-contents" || fail "the Python package lacks $path"
done
programs=$(grep '^\./usr/bin/.' "$tmp/python-contents" | tr '\n' ' ')
[[ $programs == "./usr/bin/chute-web " ]] || fail "the Python package's programs are '$programs', not chute-web alone"
[[ $(dpkg-deb -f "$python_deb" Architecture) == all ]] || fail "the Python package is not Architecture: all"
for dep in python3-numpy python3-scipy python3-matplotlib python3-h5py python3-zmq python3-protobuf python3-aiohttp; do
  dpkg-deb -f "$python_deb" Depends | grep -q "$dep" || fail "the Python package does not depend on $dep"
done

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
dpkg -x "$python_deb" "$tmp/python-root"
(cd "$tmp" && env PYTHONPATH="$tmp/python-root/usr/lib/python3/dist-packages" /usr/bin/python3 -c \
  "import chute.client, chute.recording, chute.plot, chute.analysis.measures, chute.v1.commands_pb2") \
  || fail "the unpacked Python package does not import"
echo "packages: $(basename "$deb") holds what it should without Python, runs unpacked, and its unit verifies;" \
  "$(basename "$python_deb") holds the Python package and its schema, and imports unpacked"
