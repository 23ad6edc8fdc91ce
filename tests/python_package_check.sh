#!/usr/bin/env bash
# The Python package as an installable wheel (python/pyproject.toml): built
# by deploy/build-wheel.sh, installed with pip into a fresh virtual
# environment that sees Debian's numpy, scipy, matplotlib, h5py, zmq and
# protobuf, then imported from outside the checkout: the client, the
# analysis and the compiled schema come from the installed wheel; its
# dependencies are met (pip check) and its version is the CMake project's.
# Arguments: build dir, the project's version.
set -euo pipefail
build=$(cd "$1" && pwd)
version=$2
source_dir=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

wheel=$("$source_dir/deploy/build-wheel.sh" "$build" "$tmp/dist") || fail "the wheel does not build"
[[ $(basename "$wheel") == "chute_flow-$version-py3-none-any.whl" ]] \
  || fail "the wheel is $(basename "$wheel"), not version $version of chute_flow (python/pyproject.toml against CMake's)"
/usr/bin/python3 -m venv --system-site-packages "$tmp/venv"
"$tmp/venv/bin/pip" install --quiet --no-index --no-deps "$wheel" || fail "pip install of the wheel"
# Debian's python3-h5py names its distribution h5py.-debian-h5py-serial, so
# pip check cannot see that h5py is there: that one line is let through,
# and the import below shows that h5py is there. Lines about other
# distributions (Debian's own, such as pygobject without pycairo where a
# package pulled in python3-gi alone) say nothing of this wheel.
"$tmp/venv/bin/pip" check > "$tmp/check" 2>&1 || true
if grep "^chute-flow " "$tmp/check" | grep -qv "^chute-flow [0-9.]* requires h5py, which is not installed.$"; then
  cat "$tmp/check"
  fail "the wheel's dependencies are not met"
fi
requires=$("$tmp/venv/bin/pip" show chute-flow | sed -n 's/^Requires: //p')
for dep in numpy scipy matplotlib h5py pyzmq protobuf aiohttp; do
  [[ ", $requires," == *", $dep,"* ]] || fail "the wheel does not require $dep (Requires: $requires)"
done
cd "$tmp"
env -u PYTHONPATH "$tmp/venv/bin/python" - "$tmp/venv" << 'PY' || fail "the installed package does not import from the venv"
import pathlib
import sys

import chute
import chute.analysis.measures
import chute.client
import chute.recording
import chute.v1.commands_pb2
import chute.web.app
import aiohttp
import google.protobuf  # the wheel's dependencies, as Debian installs them
import h5py
import matplotlib
import numpy
import scipy
import zmq

venv = pathlib.Path(sys.argv[1]).resolve()
for module in (chute.client, chute.analysis.measures, chute.v1.commands_pb2):
    where = pathlib.Path(module.__file__).resolve()
    assert venv in where.parents, f"{module.__name__} from {where}, not from the venv"
assert chute.analysis.measures.DEFINITIONS >= 1
print("imports from", pathlib.Path(chute.client.__file__).parent)
PY
# The dashboard: its command, and its page where the build bundled one.
env -u PYTHONPATH "$tmp/venv/bin/chute-web" --help > /dev/null || fail "chute-web --help from the venv"
if [[ -f "$build/python/chute/web/static/index.html" ]]; then
  ls "$tmp"/venv/lib/python3*/site-packages/chute/web/static/index.html > /dev/null 2>&1 \
    || fail "the wheel lacks the dashboard's page (chute/web/static)"
fi
echo "wheel: $(basename "$wheel") installs with pip, meets its dependencies and imports from outside the checkout"
