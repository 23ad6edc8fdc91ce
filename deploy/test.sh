#!/usr/bin/env bash
# Builds and runs the default test suite: every test but the long physics
# validation (-L physics-long), the engine's extremes (-L extremes) and the
# .deb installed on a clean Debian 12 (-L package-install) and the container
# image built and run (-L container), run on purpose.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)" -LE "physics-long|extremes|package-install|container"
