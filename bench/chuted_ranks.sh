#!/usr/bin/env bash
# What a chuted run on MPI ranks (Scene.processes) costs beside the same
# engine under mpirun without the service: wall time per step of a flowing
# chute (N particles at 24 deg, `fast`, T tau after its preparation) as
#   chute-run on 1 process, and under mpirun -np 2;
#   chuted, the run in its process, and on 2 ranks (processes = 2), with
#   the profile and the trace sampled at the scene's defaults (every 0.01
#   tau), as the campaigns sample (every 0.1 tau) and rarely (every 2.5
#   tau), which tells the link's cost per step from the samples'.
# Usage: bench/chuted_ranks.sh [BUILD_DIR] [N] [T]. Prints a table.
set -euo pipefail
build=${1:-build}
n=${2:-6000}
tau=${3:-10}
work=$(mktemp -d)
server=
trap '[[ -n "$server" ]] && kill "$server" 2> /dev/null; rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
ctl=("$build/client/chutectl" --commands "ipc://$work/c" --stream "ipc://$work/s")
"$build/server/chuted" --commands "ipc://$work/c" --stream "ipc://$work/s" --run-dir "$work/runs" --max-runs 2 \
  --mpirun-args "--oversubscribe --bind-to none" > "$work/chuted.log" 2>&1 &
server=$!
sleep 1
phase() { "${ctl[@]}" list | awk -v id="$1" '$1 == id { print $2 }'; }
steps=$(python3 -c "print(round($tau / 2.5e-3))")

# chuted: held at its first step once prepared, then timed from the release to its end.
chuted_ms() {  # PROCESSES EVERY (steps between profile and trace samples; 0: the defaults)
  local every=""
  [[ $2 -gt 0 ]] && every=", \"profile\": {\"every\": $2, \"window\": $((2 * $2))}, \"trace_interval\": $2"
  echo "{\"pile_count\": $n, \"tilt_deg\": 24, \"accuracy\": \"fast\", \"seed\": 1, \"processes\": $1$every}" > "$work/scene.json"
  local id
  id=$("${ctl[@]}" start --scene "$work/scene.json" --time "$tau" --hold)
  until [[ "$(phase "$id")" == RUNNING || "$(phase "$id")" == PAUSED ]]; do sleep 0.2; done
  sleep 1
  local t0 t1
  t0=$(date +%s.%N)
  "${ctl[@]}" hold "$id" > /dev/null
  until [[ "$(phase "$id")" == FINISHED ]]; do sleep 0.05; done
  t1=$(date +%s.%N)
  python3 -c "print(f'{($t1 - $t0) / $steps * 1e3:.3f}')"
}
run_ms() {  # chute-run's own steps per second, as ms per step
  python3 -c "import json, sys; print(f'{1e3 / json.loads(sys.stdin.read())[\"steps_per_second\"]:.3f}')"
}
args=(--n "$n" --theta 24 --accuracy fast --time "$tau" --json -q)
printf "N = %s at 24 deg, fast, %s tau (%s steps) after preparation; ms per step\n" "$n" "$tau" "$steps"
printf "%-52s %s\n" "chute-run, 1 process" "$("$build/apps/chute-run" "${args[@]}" | run_ms)"
printf "%-52s %s\n" "chute-run under mpirun -np 2" \
  "$(mpirun --oversubscribe --bind-to none -np 2 "$build/apps/chute-run" "${args[@]}" | run_ms)"
printf "%-52s %s\n" "chuted, in its process (samples every 4 steps)" "$(chuted_ms 1 0)"
printf "%-52s %s\n" "chuted, on 2 ranks (samples every 4 steps)" "$(chuted_ms 2 0)"
printf "%-52s %s\n" "chuted, in its process (samples every 40 steps)" "$(chuted_ms 1 40)"
printf "%-52s %s\n" "chuted, on 2 ranks (samples every 40 steps)" "$(chuted_ms 2 40)"
printf "%-52s %s\n" "chuted, in its process (samples every 1000 steps)" "$(chuted_ms 1 1000)"
printf "%-52s %s\n" "chuted, on 2 ranks (samples every 1000 steps)" "$(chuted_ms 2 1000)"
