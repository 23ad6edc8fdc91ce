#!/usr/bin/env bash
# Builds the dashboard's page: npm ci of package-lock.json into WORK_DIR
# (node_modules stays out of the source tree), then esbuild bundles src/
# into OUT_DIR (index.html, main.js, main.css), the folder chute-web serves.
# CMake's target chute_web_page runs this; exit 77 (skipped) without node/npm.
#   build.sh WORK_DIR OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=${1:?usage: build.sh WORK_DIR OUT_DIR}
out=${2:?usage: build.sh WORK_DIR OUT_DIR}

for tool in node npm; do
  if ! command -v "$tool" >/dev/null; then
    echo "chute-web page: $tool not found, the dashboard's page is not built (deploy/install-deps.sh installs it)" >&2
    exit 77
  fi
done

mkdir -p "$work" "$out"
# npm ci again only when the lockfile changed (it empties node_modules first).
if ! cmp -s "$here/package-lock.json" "$work/node_modules/.chute-lock" 2>/dev/null; then
  cp "$here/package.json" "$here/package-lock.json" "$here/.npmrc" "$work/"
  # No install scripts: esbuild's only checks its binary, which its
  # platform package (in the lockfile) already holds.
  (cd "$work" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
  cp "$here/package-lock.json" "$work/node_modules/.chute-lock"
fi

# esbuild resolves the page's imports (uplot) in WORK_DIR's node_modules.
NODE_PATH="$work/node_modules" "$work/node_modules/.bin/esbuild" "$here/src/main.js" \
  --bundle --format=esm --target=es2022 --minify --sourcemap --log-level=warning \
  --outfile="$out/main.js"
cp "$here/src/index.html" "$out/index.html"
echo "chute-web page: built into $out"
