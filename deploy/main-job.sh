#!/usr/bin/env bash
# The main job on built-in defaults: the seed paper's standard chute
# (A = 20 x 10, N = 6000, slab base) flowing at 24 degrees for 20 tau.
# Extra arguments go to chute-run (see `build/apps/chute-run --help`).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
exec "${BUILD_DIR:-build}/apps/chute-run" "$@"
