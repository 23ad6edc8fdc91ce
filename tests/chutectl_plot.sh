#!/usr/bin/env bash
# chutectl plot: PNGs of a recording, their paths on stdout; exit 2 for a
# file it cannot read, 3 when Python cannot be run. The recording is the
# synthetic one of python/tests/test_plot.py. Arguments: build dir, source dir.
set -euo pipefail
build=$1 source=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
PYTHONPATH="$source/python:$source/python/tests" /usr/bin/python3 -c \
  "import test_plot, sys; test_plot.write(sys.argv[1])" "$tmp/run.h5"
"$build/client/chutectl" plot "$tmp/run.h5" -o "$tmp/pics" > "$tmp/paths"
[[ "$(cat "$tmp/paths")" == "$tmp/pics/run-profiles.png"$'\n'"$tmp/pics/run-energy.png" ]] \
  || { echo "FAIL: printed $(cat "$tmp/paths")"; exit 1; }
for p in $(cat "$tmp/paths"); do
  [[ "$(head -c 4 "$p" | od -An -c | tr -d ' ')" == "211PNG" ]] || { echo "FAIL: $p is not a PNG"; exit 1; }
done
set +e
"$build/client/chutectl" plot "$tmp/missing.h5" 2> "$tmp/err"; code=$?
set -e
[[ $code == 2 ]] && grep -q "missing.h5" "$tmp/err" || { echo "FAIL: missing file gave $code: $(cat "$tmp/err")"; exit 1; }
set +e
CHUTE_PYTHON=/nonexistent/python3 "$build/client/chutectl" plot "$tmp/run.h5" 2> "$tmp/err"; code=$?
set -e
[[ $code == 3 ]] && grep -q "python3-matplotlib" "$tmp/err" || { echo "FAIL: no python gave $code: $(cat "$tmp/err")"; exit 1; }
echo "chutectl plot: two PNGs, exit 2 for a missing file, 3 without Python"
