#!/usr/bin/env bash
# The Python package as a wheel: python/ staged together with the schema
# CMake compiled into <build>/python/chute/v1 and the dashboard's page
# bundled into <build>/python/chute/web/static, then built with Debian's
# python3-build without build isolation (offline: setuptools from Debian).
# Usage: deploy/build-wheel.sh [BUILD_DIR] [OUT_DIR]; the wheel lands in
# OUT_DIR (default BUILD_DIR/dist) and its path is printed.
set -euo pipefail
source_dir=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$source_dir/build}" && pwd)
out=${2:-$build/dist}
schema="$build/python/chute/v1"
[[ -f "$schema/commands_pb2.py" ]] || {
  echo "build-wheel.sh: no compiled schema in $schema (build the tree first: deploy/build.sh)" >&2
  exit 1
}
stage="$build/python-wheel-stage"
rm -rf "$stage"
mkdir -p "$stage" "$out"
cp "$source_dir/python/pyproject.toml" "$source_dir/python/README.md" "$stage/"
cp -r "$source_dir/python/chute" "$stage/chute"
mkdir -p "$stage/chute/v1"
cp "$schema"/*_pb2.py "$stage/chute/v1/"
rm -rf "$stage/chute/web/page"  # the page's sources; the wheel takes its bundle
if [[ -d "$build/python/chute/web/static" ]]; then
  mkdir -p "$stage/chute/web/static"
  find "$build/python/chute/web/static" -maxdepth 1 -type f ! -name '*.map' -exec cp {} "$stage/chute/web/static/" \;
else
  echo "build-wheel.sh: no dashboard page in $build/python/chute/web/static (needs node and npm); the wheel has none" >&2
fi
find "$stage" -name __pycache__ -prune -exec rm -rf {} +
/usr/bin/python3 -m build --wheel --no-isolation --outdir "$out" "$stage" > "$build/python-wheel.log" 2>&1 \
  || { cat "$build/python-wheel.log" >&2; exit 1; }
rm -rf "$stage"
ls -t "$out"/chute_flow-*.whl | head -1
