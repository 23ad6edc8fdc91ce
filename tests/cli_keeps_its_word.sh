#!/usr/bin/env bash
# The command-line promises of the README: every binary has --version;
# every bad command line exits 2 and says what is wrong; --json is pure
# JSON on stdout; main-job.sh --help prints its help and nothing else.
# Usage: cli_keeps_its_word.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$1 source=$2
failures=0
check() {  # check "what" expected_exit command...
  local what=$1 expected=$2; shift 2
  "$@" >/tmp/cli-word.$$ 2>&1
  local code=$?
  if [[ $code != "$expected" ]]; then
    echo "FAIL: $what: exit $code, expected $expected: $(head -c 300 /tmp/cli-word.$$)"
    failures=$((failures + 1))
  fi
}
for binary in apps/chute-run server/chuted client/chutectl; do
  check "$binary --version" 0 "$build/$binary" --version
  grep -q "0\.[0-9]*\.[0-9]*" /tmp/cli-word.$$ || { echo "FAIL: $binary --version prints no version"; failures=$((failures + 1)); }
  check "$binary --no-such-option" 2 "$build/$binary" --no-such-option
done
check "chute-run --theta abc" 2 "$build/apps/chute-run" --theta abc
check "chute-run --n 1.5" 2 "$build/apps/chute-run" --n 1.5
check "chute-run --accuracy sloppy" 2 "$build/apps/chute-run" --accuracy sloppy --time 0
grep -q "accuracy" /tmp/cli-word.$$ || { echo "FAIL: --accuracy sloppy does not name accuracy"; failures=$((failures + 1)); }
# A preset and an explicit value over it, as the summary reports them.
json=$("$build/apps/chute-run" --n 50 --lx 6 --ly 6 --time 0.01 --accuracy balanced --skin 0.3 --json -q 2>/dev/null)
if ! python3 -c 'import json, sys; d = json.loads(sys.argv[1]); assert d["accuracy"] == "balanced" and d["time_step"] == 1e-3 and d["skin"] == 0.3, d' "$json"; then
  echo "FAIL: chute-run --accuracy balanced --skin 0.3 reports $json"
  failures=$((failures + 1))
fi
check "chute-run --contact-law hooke" 2 "$build/apps/chute-run" --contact-law hooke --time 0
grep -q "contact-law" /tmp/cli-word.$$ || { echo "FAIL: --contact-law hooke does not name the option"; failures=$((failures + 1)); }
json=$("$build/apps/chute-run" --n 50 --lx 6 --ly 6 --time 0.01 --contact-law linear --mu 0 --json -q 2>/dev/null)
if ! python3 -c 'import json, sys; d = json.loads(sys.argv[1]); assert d["contact_law"] == "linear" and d["mu"] == 0, d' "$json"; then
  echo "FAIL: chute-run --contact-law linear --mu 0 reports $json"
  failures=$((failures + 1))
fi
check "chuted --threads x" 2 "$build/server/chuted" --threads x
check "chutectl --timeout 0 list" 2 "$build/client/chutectl" --timeout 0 list
if grep -q "1797693" /tmp/cli-word.$$; then echo "FAIL: --timeout 0 prints DBL_MAX"; failures=$((failures + 1)); fi
check "chutectl start --at-step" 2 "$build/client/chutectl" start --at-step 5
# --json: stdout parses as JSON, whatever stderr says.
json=$(CHUTE_SKIP_BUILD=1 BUILD_DIR="$build" "$source/deploy/main-job.sh" --engine-only --n 200 --time 0.01 --json 2>/dev/null)
if ! python3 -c 'import json, sys; json.loads(sys.argv[1])' "$json" 2>/dev/null; then
  echo "FAIL: main-job.sh --engine-only --json: stdout is not pure JSON: $(head -c 300 <<<"$json")"
  failures=$((failures + 1))
fi
help=$("$source/deploy/main-job.sh" --help)
if grep -q "set -euo" <<<"$help" || ! grep -q "main job" <<<"$help"; then
  echo "FAIL: main-job.sh --help: $help"
  failures=$((failures + 1))
fi
rm -f /tmp/cli-word.$$
(( failures == 0 )) && echo "every command-line promise kept"
exit $(( failures > 0 ))
