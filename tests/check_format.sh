#!/usr/bin/env bash
# The C++ sources follow .clang-format: clang-format (Debian 12's, version 14,
# which deploy/install-deps.sh installs) would change none of them. Prints
# the files it would change and how to fix them.
# Usage: check_format.sh SOURCE_DIR
set -euo pipefail
cd "$1"
format=$(command -v clang-format-14 || command -v clang-format || true)
if [[ -z "$format" ]]; then
  echo "clang-format is not installed (deploy/install-deps.sh installs it)" >&2
  exit 1
fi
mapfile -t files < <(find engine io scenefile eventlog client server apps bench tests proto \
  -name build -prune -o \( -name '*.cpp' -o -name '*.hpp' \) -print | sort)
bad=()
for f in "${files[@]}"; do
  "$format" --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done
if (( ${#bad[@]} )); then
  printf '%s\n' "${bad[@]}"
  echo "${#bad[@]} of ${#files[@]} files differ from .clang-format; fix with: $format -i FILE..." >&2
  exit 1
fi
echo "${#files[@]} files follow .clang-format ($("$format" --version))"
