#!/usr/bin/env bash
# campaigns/run.py end to end on tests/campaigns/smoke.toml: two piles
# lowered from 26 to 14 deg; each point's summary is written with its
# bracket, and a second run finds every point summarised and runs nothing.
# Arguments: build dir, source dir.
set -euo pipefail
build=$1 source=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A port pair below the kernel's ephemeral range (from 32768): the suites
# that bind "any free port" run beside this one and never land there. A
# pair that another test holds all the same is tried again on another one
# (a clean CI run once lost this test to such a collision: "chuted exited").
pick_port() { port=$((20000 + (RANDOM % 6000) * 2)); }
pick_port
run() {
  /usr/bin/python3 "$source/campaigns/run.py" "$source/tests/campaigns/smoke.toml" --build-dir "$build" \
    --results "$tmp/results" --work "$tmp/work" --port "$port" 2>&1
}
for attempt in 1 2 3; do
  run > "$tmp/first.log" && break
  if (( attempt < 3 )) && grep -qi "address already in use" "$tmp/work/chuted.log" 2>/dev/null; then
    echo "port $port is taken; trying another" >&2
    pick_port
    continue
  fi
  cat "$tmp/first.log"
  [[ -f "$tmp/work/chuted.log" ]] && tail -5 "$tmp/work/chuted.log"
  exit 1
done
for point in n200 n300; do
  /usr/bin/python3 - "$tmp/results/$point.json" <<'PY' || { cat "$tmp/first.log"; exit 1; }
import json, sys
s = json.load(open(sys.argv[1]))
b = s["bracket"]
assert (b["stopped"], b["flowing"], b["middle"]) == (14.0, 26.0, 20.0) and abs(b["error"] - 12 / 12 ** 0.5) < 1e-12, b
assert [seg["tilt"] for seg in s["segments"]] == [30.0, 26.0, 14.0], s["segments"]
assert s["settings"]["accuracy"] == "fast" and s["settings"]["pile_count"] in (200, 300), s["settings"]
assert s["height_at_rest"] > 2.0, s["height_at_rest"]
PY
done
run > "$tmp/second.log"
grep -q "2 of 2 points summarised" "$tmp/second.log" || { echo "FAIL: the second run did not skip: $(cat "$tmp/second.log")"; exit 1; }
if [[ -e "$tmp/work/plan.toml" && "$tmp/work/plan.toml" -nt "$tmp/results/n300.json" ]]; then
  echo "FAIL: the second run planned points again"; exit 1
fi
echo "campaign driver: both points summarised, the second run ran nothing"
