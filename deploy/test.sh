#!/usr/bin/env bash
# Builds and runs the default test suite (every test but the long physics
# validation, which runs with `ctest --test-dir build -L physics-long`).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)" -LE "physics-long|extremes"
