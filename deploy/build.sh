#!/usr/bin/env bash
# Installs the dependencies and builds everything (Release) in build/, or in
# $BUILD_DIR. Incremental: a second run rebuilds only what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
"./deploy/install-deps.sh" "$@"
build_dir=${BUILD_DIR:-build}
generator=()
[[ -f "$build_dir/CMakeCache.txt" ]] || generator=(-G Ninja)
cmake -S . -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DCHUTE_WARNINGS_AS_ERRORS=ON >/dev/null
cmake --build "$build_dir" --parallel "$(nproc)"
