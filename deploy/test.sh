#!/usr/bin/env bash
# Builds and runs the default test suite: every test but the long physics
# validation (-L physics-long), the engine's extremes (-L extremes), the
# .deb installed on a clean Debian 12 (-L package-install), the container
# image built and run (-L container), the hour-long campaign soak (-L soak)
# and the campaign behind a faulty network (-L netfault), run on purpose.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)" -LE "physics-long|extremes|package-install|container|soak|netfault"
